// geometric_tracking_figure8 — the geometric SE(3) controller tracking a figure-eight.
//
//   s_d(t) = c + (a sin wt, (a/2) sin 2wt, 0)            lemniscate of Gerono (scenarios.hpp)
//   F = -k_x e_x - k_v e_v + m |g| e3 + m a_d, c_Sigma = F . R e3     Lee, Leok & McClamroch
//   b3d = F/|F|, b2d = b3d x b1c/|.|, b1d = b2d x b3d                 (2010) eqs (15)-(18)
//   e_R = vee(R_d^T R - R^T R_d)/2                                    (10), vee: seed 001 eq (22)
//   n = -k_R e_R - k_Omega Omega + Omega x J Omega                    (16), Omega_d = 0
//   the vehicle: seed 000 eqs (5.12), (5.15a-d) on SO(3) x R^3, flown with RKMK4
//
// The Hummingbird starts at rest at the centre, 1 m up, while the reference
// already moves (0.5 m/s): the first seconds are a transient. The controller
// leaves out the feed-forward of the reference's angular velocity (Omega_d =
// 0, controllers.hpp), so the error that remains grows with the speed.
// Measured: RMS position error after the transient (t >= 5 s) 7.0 mm at
// w = 0.5 rad/s (max 10.1 mm), 41.6 mm at w = 1 rad/s (5.9x).
// Exit code non-zero unless the RMS error after 5 s is below 1 cm at
// w = 0.5 rad/s and more than twice that at 2 w.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <liedyn/integrate/rkmk.hpp>
#include <liedyn/quad/controllers.hpp>
#include <liedyn/quad/scenarios.hpp>
#include <liedyn/quad/simulator.hpp>

using namespace liedyn;
using namespace liedyn::quad;

namespace {
constexpr double kSize = 1.0;        ///< a [m]
constexpr double kTransient = 5.0;   ///< [s], ~10 time constants of the 2 rad/s position loop
constexpr double kRmsBound = 1e-2;   ///< [m]
constexpr double kSpeedRatio = 2.0;  ///< RMS(2 w) / RMS(w) at least this (measured 5.9)

struct Result {
  double rms, max_error;
  long saturated;
};

Result fly(const VehicleParams& p, double w, bool print) {
  const Eigen::Vector3d center(0, 0, 1);
  const Trajectory eight = scenarios::figureEight(center, kSize, w);
  const State<SO3xR3d, 6> start{SO3xR3d(SO3d(), center), Vector6::Zero()};
  const double T = 2 * (2 * std::numbers::pi / w);  // two laps
  const FlightLog log = simulate<Rkmk4>(p, GeometricController(p), eight, start, T, 2e-3, 0.01);
  Result r{log.rmsPositionError(kTransient), 0, 0};
  for (const LogRow& row : log.rows) {
    if (row.t >= kTransient) r.max_error = std::max(r.max_error, (row.s_E - row.s_ref_E).norm());
    r.saturated += row.saturated ? 1 : 0;
    if (print && std::fmod(row.t + 1e-9, 2.0) < 1e-6) {
      std::printf("  t = %4.1f s: s = (%+.3f, %+.3f, %.3f), reference (%+.3f, %+.3f), error %.2e m\n", row.t,
                  row.s_E.x(), row.s_E.y(), row.s_E.z(), row.s_ref_E.x(), row.s_ref_E.y(),
                  (row.s_E - row.s_ref_E).norm());
    }
  }
  std::printf("  w = %.1f rad/s (%.1f s laps): RMS error after %.0f s %.2f mm, max %.2f mm, %ld rows saturated\n", w,
              2 * std::numbers::pi / w, kTransient, 1e3 * r.rms, 1e3 * r.max_error, r.saturated);
  return r;
}
}  // namespace

int main() {
  const VehicleParams p = presets::hummingbird();
  std::printf("%s, geometric controller, figure-eight of %.0f m at 1 m, RKMK4, h = 2 ms:\n", p.name.c_str(), kSize);
  const Result slow = fly(p, 0.5, true);
  const Result fast = fly(p, 1.0, false);
  const bool ok = slow.rms < kRmsBound && fast.rms > kSpeedRatio * slow.rms;
  std::printf("%s: RMS error below %.0f mm at 0.5 rad/s, %.1fx that at 1 rad/s (bound %.0fx)\n",
              ok ? "ok" : "FAILED", 1e3 * kRmsBound, fast.rms / slow.rms, kSpeedRatio);
  return ok ? 0 : 1;
}
