// heavy_top_lgvi — the heavy top with the LGVI: bounded energy error, exact Casimir.
//
//   dR/dt = R hat(omega), omega = J^-1 Pi               seed 001 eq (63)
//   dPi/dt = Pi x omega + m g Gamma x chi, Gamma = R^T e3   Euler, seed 000 eq (5.5a)
//   E = Pi . omega / 2 + m g e3 . R chi                 energy
//   C = Pi . Gamma                                      Casimir: the vertical angular momentum
// LGVI (Lee, Leok & McClamroch 2007, eqs 29-31), M_k = m g Gamma_k x chi:
//   h hat(Pi_k + h/2 M_k) = F_k J_d - J_d F_k^T,  R_{k+1} = R_k F_k,
//   Pi_{k+1} = F_k^T (Pi_k + h/2 M_k) + h/2 M_{k+1}.
// Since e3 . R M = Gamma . (Gamma x chi) = 0, the spatial vertical momentum
// e3 . R Pi = C changes by nothing in either half-kick: C is conserved to
// round-off (discrete Noether). The energy is not conserved exactly (the
// potential makes its error O(h^2)), but the error oscillates without trend,
// where RKMK4's grows.
//
// Top J = diag(1, 1, 0.4) kg m^2, m = 1 kg, chi = 0.5 e3 m, tilted 0.3 rad,
// Pi0 = (0, 0.5, 3) (problems::referenceHeavyTop), h = 0.05, 10^5 steps (T = 5000 s).
// Measured (this build): LGVI max |E - E0| 8.1e-2 (0.5% of E0), last/first
// tenth 1.00, max |C - C0| 3.6e-13; RKMK4 2.8 (17%), ratio 27.7, |C - C0| 1.5.
// Exit code non-zero unless: the LGVI's |C - C0| <= 5e-12; its energy error
// last/first tenth of the run < 1.5 and max |E - E0| <= 0.2; RKMK4's energy
// error last/first tenth > 5 (a linear drift gives ~19 and more).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <liedyn/integrate/rkmk.hpp>
#include <liedyn/integrate/variational.hpp>
#include <liedyn/problems/rigid_body.hpp>

using namespace liedyn;

namespace {

constexpr double kStep = 0.05;
constexpr long long kSteps = 100'000;
constexpr double kCasimirBound = 5e-12;      ///< round-off of 10^5 steps, measured 3.6e-13
constexpr double kBoundedRatio = 1.5;        ///< no trend: last/first tenth ~ 1
constexpr double kDriftRatio = 5.0;          ///< linear drift: ~19
constexpr double kLgviEnergyBound = 0.2;     ///< 2.5x the measured O(h^2) oscillation, 8.1e-2

struct Record {
  double max_energy = 0, max_casimir = 0, first = 0, last = 0;
  double ratio() const { return last / first; }
};

template <typename Method>
Record run(const char* name, const problems::HeavyTop<>& top, const State<SO3d, 3>& y0) {
  const double E0 = top.energy(y0.X, y0.x), C0 = top.casimir(y0.X, y0.x);
  Record r;
  long long k = 0;
  Method method;
  method.integrate(top, y0, 0.0, kSteps * kStep, kStep, [&](double t, const State<SO3d, 3>& y) {
    const double e = std::abs(top.energy(y.X, y.x) - E0), c = std::abs(top.casimir(y.X, y.x) - C0);
    r.max_energy = std::max(r.max_energy, e);
    r.max_casimir = std::max(r.max_casimir, c);
    if (k < kSteps / 10) r.first += e;
    if (k >= kSteps - kSteps / 10) r.last += e;
    if (k % (kSteps / 5) == 0) {
      const Eigen::Vector3d axis = y.X.act(Eigen::Vector3d::UnitZ());
      std::printf("  %-6s t = %5.0f  tilt %.4f rad  |E - E0| = %.2e  |C - C0| = %.2e\n", name, t,
                  std::acos(std::clamp(axis.z(), -1.0, 1.0)), e, c);
    }
    ++k;
  });
  return r;
}

}  // namespace

int main() {
  const auto top = problems::referenceHeavyTop();
  const auto y0 = problems::referenceHeavyTopState();
  std::printf("heavy top, E0 = %.6f J, C0 = %.6f, h = %g, %lld steps\n", top.energy(y0.X, y0.x),
              top.casimir(y0.X, y0.x), kStep, kSteps);
  const Record vi = run<Lgvi>("LGVI", top, y0);
  const Record rk = run<Rkmk4>("RKMK4", top, y0);
  std::printf("LGVI:  max |E - E0| %.2e, energy error last/first tenth %.2f, max |C - C0| %.2e\n",
              vi.max_energy, vi.ratio(), vi.max_casimir);
  std::printf("RKMK4: max |E - E0| %.2e, energy error last/first tenth %.2f, max |C - C0| %.2e\n",
              rk.max_energy, rk.ratio(), rk.max_casimir);
  const bool ok = vi.max_casimir <= kCasimirBound && vi.ratio() < kBoundedRatio &&
                  vi.max_energy <= kLgviEnergyBound && rk.ratio() > kDriftRatio;
  std::printf("%s: LGVI Casimir below %.0e and energy error bounded (ratio < %.1f), RKMK4 drifts (ratio > %.0f)\n",
              ok ? "ok" : "FAILED", kCasimirBound, kBoundedRatio, kDriftRatio);
  return ok ? 0 : 1;
}
