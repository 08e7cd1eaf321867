// quadcopter_square — seed 001's open-loop square, flown on the full model.
//
//   c_i = spin_i k2 |phi_dot_i| phi_dot_i                  seed 001 eqs (2)-(6), erratum: |.| .
//   reaction torque -k1 |phi_dot_i| phi_dot_i 3^B          001 eqs (1), (7)-(10)
//   (c_Sigma, n) = M c, + layout (arms along 1^B, 2^B)     001 eqs (11)-(14); 000 eq (5.12)
//   m dv/dt = c_Sigma R e3 - m |g| e3                      001 eqs (47)-(49), 000 (5.15b)
//   J domega/dt = n - omega x J omega                      001 eqs (50)-(52) + the gyroscopic
//                                                          term they drop (docs/seed-errata.md)
//   R_{t+h} = R_t exp(hat(omega) h)                        001 eq (63); flown with RKMK4
// The input is only a rotor-speed function of time, as in the seed: the
// schedule (quad/open_loop.hpp, squarePattern) tilts by 0.1 rad with torque
// doublets, holds, levels, coasts and brakes, for legs +x, +y, -x, -y of 2 m;
// flySchedule restarts the step grid at every speed jump.
//
// Prints the rotor speeds of the first leg and the position at every corner.
// Measured: each leg overshoots by 5.6 mm (the coast is designed on the
// linear model 000 eq (5.22), acceleration |g| alpha, but the vehicle gets
// |g| tan(alpha), 0.34% more); the legs back cancel it, and the flight ends
// 3.6e-9 m from its start; height within 9.2e-5 m; largest tilt 0.1000 rad.
// Exit code non-zero unless every corner is within 1.5 cm of the square's,
// the height stays within 1 cm, the largest tilt is 0.1 rad within 5%, and
// the flight ends within 1e-8 m of its start.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <liedyn/integrate/rkmk.hpp>
#include <liedyn/quad/open_loop.hpp>
#include <liedyn/quad/params.hpp>
#include <liedyn/quad/simulator.hpp>

using namespace liedyn;
using namespace liedyn::quad;
using Eigen::Vector3d;

namespace {
constexpr double kSide = 2.0;        ///< [m]
constexpr double kTilt = 0.1;        ///< [rad], squarePattern's default
constexpr double kStep = 1e-3;       ///< [s]
constexpr double kCornerBound = 1.5e-2, kHeightBound = 1e-2, kTiltSlack = 0.05, kClosureBound = 1e-8;
}  // namespace

int main() {
  const VehicleParams p = presets::hummingbird();
  const RotorSpeedSchedule square = squarePattern(p, kSide, kTilt);
  const std::vector<ScheduleSegment>& seg = square.segments();
  std::printf("%s, seed 001's square: %zu constant-speed segments, %.2f s\n", p.name.c_str(), seg.size(),
              square.duration());
  std::printf("rotor speeds [rad/s] of the opening hover and the first leg (+ counter-clockwise):\n");
  for (std::size_t i = 0; i < 13 && i < seg.size(); ++i) {
    const Eigen::Vector4d& w = seg[i].rotor_speed;
    std::printf("  t = %6.3f for %5.3f s: %8.2f %8.2f %8.2f %8.2f\n", seg[i].t_begin, seg[i].duration, w(0), w(1),
                w(2), w(3));
  }

  // The four legs are built alike after the opening hover (open_loop.cpp):
  // each takes a quarter of the rest of the schedule.
  const double t_pause = seg.front().duration, t_leg = (square.duration() - t_pause) / 4;
  const Vector3d start(0, 0, 1);
  const Vector3d corners[4] = {start + kSide * Vector3d(1, 0, 0), start + kSide * Vector3d(1, 1, 0),
                               start + kSide * Vector3d(0, 1, 0), start};
  std::vector<double> times;  // every 10 ms, and every corner
  for (double t = 0; t < square.duration(); t += 0.01) times.push_back(t);
  for (int k = 1; k <= 4; ++k) times.push_back(t_pause + k * t_leg);
  std::sort(times.begin(), times.end());

  const State<SO3xR3d, 6> hover{SO3xR3d(SO3d(), start), Vector6::Zero()};
  double max_tilt = 0, max_height_error = 0, worst_corner = 0;
  int corner = 0;
  Rkmk4 method;
  const State<SO3xR3d, 6> end = flySchedule(method, square, hover, times, kStep, [&](std::size_t, double t, const State<SO3xR3d, 6>& y) {
    const Vector3d s = y.X.translation(), b3 = y.X.rotation().act(Vector3d::UnitZ());
    max_tilt = std::max(max_tilt, std::acos(std::clamp(b3.z(), -1.0, 1.0)));
    max_height_error = std::max(max_height_error, std::abs(s.z() - start.z()));
    if (corner < 4 && t == t_pause + (corner + 1) * t_leg) {
      const double miss = (s - corners[corner]).norm();
      worst_corner = std::max(worst_corner, miss);
      std::printf("  corner %d at t = %6.2f s: s = (%+.4f, %+.4f, %+.4f) m, |v| = %.1e m/s, %.1e m from (%g, %g)\n",
                  corner + 1, t, s.x(), s.y(), s.z(), y.x.head<3>().norm(), miss, corners[corner].x(),
                  corners[corner].y());
      ++corner;
    }
  });
  const double closure = (end.X.translation() - start).norm();
  std::printf("largest tilt %.4f rad, largest height error %.2e m, back at the start to %.2e m\n", max_tilt,
              max_height_error, closure);
  const bool ok = corner == 4 && worst_corner <= kCornerBound && max_height_error <= kHeightBound &&
                  std::abs(max_tilt - kTilt) <= kTiltSlack * kTilt && closure <= kClosureBound;
  std::printf("%s: corners within %g m, height within %g m, tilt %.2f rad +- %.0f%%, closure below %g m\n",
              ok ? "ok" : "FAILED", kCornerBound, kHeightBound, kTilt, 100 * kTiltSlack, kClosureBound);
  return ok ? 0 : 1;
}
