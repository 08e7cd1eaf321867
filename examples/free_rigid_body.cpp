// free_rigid_body — RKMK4 against the LGVI on the torque-free rigid body
// over a long run at a large step.
//
//   dR/dt = R hat(omega), omega = J^-1 Pi               seed 001 eqs (20), (63)
//   dPi/dt = Pi x omega                                 Euler, seed 000 eq (5.5a), n = 0
//   E = Pi . J^-1 Pi / 2,  C = |Pi|                     the energy and the Casimir
// RKMK4 (Munthe-Kaas 1999): Y1 = Y0 exp(h sum b_i k_i) on the classical RK4
// tableau; it stays on SO(3) but is not symplectic, so at a large step its
// energy error grows with time. LGVI (Lee, Leok & McClamroch 2007, eqs 29-31):
//   h hat(Pi_k) = F_k J_d - J_d F_k^T,  R_{k+1} = R_k F_k,  Pi_{k+1} = F_k^T Pi_k,
// which for the free body is the Moser-Veselov scheme: E and |Pi| are
// conserved up to round-off, whatever the step (up to its fold, h ~ 0.76 here).
//
// Body J = diag(2, 1, 2/3), Pi0 = (cos 1.1, 0, sin 1.1), R0 = I
// (problems::referenceFreeBody), h = 0.2, 10^5 steps (T = 20000 s).
// Measured (this build): LGVI max |E - E0| 2.7e-14, ||Pi| - 1| 2.1e-14;
// RKMK4 |E - E0| 5.7e-4 at the end, growing linearly (last/first tenth 18.7).
// Exit code non-zero if the LGVI's energy or |Pi| error exceeds 1e-12 or
// RKMK4's energy error does not drift (mean of the last tenth of the run
// over the first tenth below 5, a linear drift giving about 19, or that mean
// less than 1e3 times the LGVI's largest error).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <liedyn/integrate/rkmk.hpp>
#include <liedyn/integrate/variational.hpp>
#include <liedyn/problems/rigid_body.hpp>

using namespace liedyn;

namespace {

constexpr double kStep = 0.2;
constexpr long long kSteps = 100'000;
/// 10^5 steps of round-off, a random walk of ~1e-16 per step: ~3e-14.
constexpr double kLgviBound = 1e-12;
/// Mean |E - E0| of the last tenth over the first: ~1 bounded, ~19 linear drift.
constexpr double kDriftRatio = 5.0;
/// RKMK4's mean error over the last tenth must exceed the LGVI's largest by this.
constexpr double kAboveRoundOff = 1e3;

struct Record {
  double max_energy = 0, max_casimir = 0, first = 0, last = 0;
  void add(long long k, double e, double c) {
    max_energy = std::max(max_energy, e);
    max_casimir = std::max(max_casimir, c);
    if (k < kSteps / 10) first += e;
    if (k >= kSteps - kSteps / 10) last += e;
  }
  double ratio() const { return last / first; }
};

template <typename Method>
Record run(const char* name, const problems::FreeRigidBody<>& body, const State<SO3d, 3>& y0) {
  const double E0 = body.energy(y0.x), C0 = body.casimir(y0.x);
  Record r;
  long long k = 0;
  Method method;
  method.integrate(body, y0, 0.0, kSteps * kStep, kStep, [&](double t, const State<SO3d, 3>& y) {
    const double e = std::abs(body.energy(y.x) - E0);
    r.add(k, e, std::abs(body.casimir(y.x) - C0));
    if (k % (kSteps / 5) == 0) std::printf("  %-6s t = %6.0f  |E - E0| = %.2e\n", name, t, e);
    ++k;
  });
  return r;
}

}  // namespace

int main() {
  const auto body = problems::referenceFreeBody();
  const auto y0 = problems::referenceFreeBodyState();
  std::printf("free rigid body, J = diag(2, 1, 2/3), E0 = %.6f, |Pi0| = 1, h = %g, %lld steps\n",
              body.energy(y0.x), kStep, kSteps);
  const Record rk = run<Rkmk4>("RKMK4", body, y0);
  const Record vi = run<Lgvi>("LGVI", body, y0);
  std::printf("RKMK4: max |E - E0| %.2e, max ||Pi| - 1| %.2e, energy error last/first tenth %.1f\n",
              rk.max_energy, rk.max_casimir, rk.ratio());
  std::printf("LGVI:  max |E - E0| %.2e, max ||Pi| - 1| %.2e (round-off; its ratio %.1f is noise)\n",
              vi.max_energy, vi.max_casimir, vi.ratio());
  // the drift must also be far above round-off (whose own ratio is noise, ~5 here)
  const double rk_last_mean = rk.last / (kSteps / 10);
  const bool ok = vi.max_energy < kLgviBound && vi.max_casimir < kLgviBound && rk.ratio() > kDriftRatio &&
                  rk_last_mean > kAboveRoundOff * vi.max_energy;
  std::printf("%s: LGVI conserves E and |Pi| below %.0e, RKMK4's energy error drifts (ratio > %.0f)\n",
              ok ? "ok" : "FAILED", kLgviBound, kDriftRatio);
  return ok ? 0 : 1;
}
