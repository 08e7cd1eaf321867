// liedyn/design/schedule.hpp — rotor-speed schedules as data, and flying
// them open loop (docs/open-loop-design.md, "Schedule files").
//
// A schedule is a list of knots t_0 = 0 < t_1 < ... < t_N = T with the four
// signed rotor speeds phi_dot_i(t_k) [rad/s, + counter-clockwise about 3^B]
// at each, and an interpolation between them:
//  * "linear": phi_dot(t) linear on each [t_k, t_k+1] (continuous, with a
//    kink at every knot);
//  * "zoh": phi_dot(t) = phi_dot(t_k) on [t_k, t_k+1) (the speeds of the
//    last knot are not used), seed 001's piecewise-constant patterns;
//  * "bspline": the uniform cubic B-spline (de Boor, A Practical Guide to
//    Splines, 1978, ch. IX; the uniform basis of Qin 2000, "General matrix
//    representations for B-splines", Visual Computer 16, eq (4)) with the
//    knots t_k (equally spaced, dt = T/N) and N + 3 control points P_j (the
//    rows of rotor_speeds — control points, not values): on [t_k, t_k+1],
//    s = (t - t_k)/dt,
//      phi_dot(t) = B_0(s) P_k + B_1(s) P_k+1 + B_2(s) P_k+2 + B_3(s) P_k+3,
//      B_0 = (1 - s)^3/6, B_1 = (3s^3 - 6s^2 + 4)/6,
//      B_2 = (-3s^3 + 3s^2 + 3s + 1)/6, B_3 = s^3/6,
//    twice continuously differentiable (no kink at the knots); the B_j are
//    >= 0 and sum to 1, so phi_dot(t) stays inside the convex hull of the
//    four control points (a bound on the P_j bounds the schedule).
// Before t_0 and from t_N on, the rotors turn at the speeds of the last
// knot used (phi_dot(t_0) before, phi_dot(t_N) — linear, bspline — or
// phi_dot(t_N-1) — zoh — after). The thrusts are seed 001 eqs (3)-(6)
// (quad/rotor.hpp) of those speeds.
//
// The file (JSON; every key required unless marked optional, no other keys):
//
//   {
//     "format": "liedyn-rotor-schedule",
//     "version": 1,
//     "vehicle": "seed generic",            (optional: the vehicle it was designed for)
//     "interpolation": "linear",            ("linear", "zoh" or "bspline")
//     "units": "rad/s",                     (optional; if present must be "rad/s")
//     "knots": [0.0, 0.5, 1.0],             (seconds, strictly increasing, t_0 = 0)
//     "rotor_speeds": [[495.2, -495.2, 495.2, -495.2], ...]   (one row of 4 per knot;
//                                           bspline: N + 3 rows of control points for N + 1 knots)
//   }
//
// The loader is strict (the style of quad/params_io.cpp): malformed JSON, a
// missing, unknown, duplicate or mistyped key, a non-finite number, knots
// that do not start at 0 or do not increase, a row count that differs from
// the knot count (bspline: the knot count + 2), bspline knots that are not
// equally spaced (within kUniformKnotRelTol of dt), a row that is not 4 numbers, or a file larger than
// kMaxScheduleFileBytes are liedyn::InvalidArgument errors beginning with
// the source and naming the key ("rotor_speeds[3][1]"). The writer validates
// first, then writes atomically (quad/detail/atomic_file.hpp) with every
// double printed so that it reads back to the same bits.
//
// Flying: simulateSchedule() restarts the integrator at every knot (the
// knots are the schedule's breakpoints: the input has a kink or a jump
// there), so every method of the registry keeps its order (Hairer, Norsett &
// Wanner, Solving ODEs I, §II.6), and a fixed-step one takes equal steps of
// at most h inside each knot interval.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "liedyn/integrate/adaptive.hpp"
#include "liedyn/quad/flight_log.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/params.hpp"
#include "liedyn/quad/shooting.hpp"

namespace liedyn::design {

using quad::QuadState;
using quad::VehicleParams;

/// The largest schedule file the loader reads: 16 MiB (a 1e5-knot schedule
/// is ~8 MB of text; a wrong path such as /dev/zero is not read without end).
inline constexpr std::size_t kMaxScheduleFileBytes = std::size_t{16} << 20;

enum class Interpolation { kLinear, kZeroOrderHold, kBSpline };
const char* toString(Interpolation i);
/// "linear", "zoh" or "bspline"; InvalidArgument naming the valid ones otherwise.
Interpolation interpolationFromString(std::string_view s);

/// bspline knots must be equally spaced: |t_k - k T/N| <= this times T/N
/// (a uniform grid written in 17 digits is far inside it).
inline constexpr double kUniformKnotRelTol = 1e-9;

/// The uniform cubic B-spline basis B_0..B_3 at s in [0, 1] (see the header).
inline std::array<double, 4> bsplineBasis(double s) {
  const double u = 1.0 - s, s2 = s * s, s3 = s2 * s;
  return {u * u * u / 6.0, (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0, (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0,
          s3 / 6.0};
}

/// The rotor speeds of one knot interval [t0, t1] of a schedule, in Scalar T
/// (double, or the design's ceres::Jet: the control values are the unknowns),
/// with s = (t - t0)/(t1 - t0): linear c[0] + (c[1] - c[0]) s; zoh c[0];
/// bspline sum_j B_j(s) c[j]. Unused entries of c are ignored.
template <typename T>
struct PieceSpeeds {
  using Vector4 = Eigen::Matrix<T, 4, 1>;
  double t0 = 0.0, t1 = 1.0;
  Interpolation interpolation = Interpolation::kLinear;
  std::array<Vector4, 4> c{Vector4::Zero(), Vector4::Zero(), Vector4::Zero(), Vector4::Zero()};

  /// How many entries of c the interpolation reads.
  static int controls(Interpolation i) { return i == Interpolation::kBSpline ? 4 : i == Interpolation::kLinear ? 2 : 1; }
  Vector4 rotorSpeeds(double t) const {
    const double s = (t - t0) / (t1 - t0);
    if (interpolation == Interpolation::kZeroOrderHold) return c[0];
    if (interpolation == Interpolation::kLinear) return c[0] + (c[1] - c[0]) * s;
    const std::array<double, 4> b = bsplineBasis(s);
    return c[0] * b[0] + c[1] * b[1] + c[2] * b[2] + c[3] * b[3];
  }
};

struct RotorSchedule {
  std::string vehicle;  ///< the vehicle it was designed for (informative)
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<double> knots;                ///< t_0 = 0 < t_1 < ... [s]
  /// Signed rotor speeds at each knot [rad/s]; bspline: the N + 3 control points.
  std::vector<Eigen::Vector4d> speeds;

  double duration() const { return knots.empty() ? 0.0 : knots.back(); }
  /// Throws InvalidArgument naming the first problem: fewer than 2 knots,
  /// t_0 != 0, knots not finite and strictly increasing, speeds.size() !=
  /// knots.size() (bspline: knots.size() + 2), bspline knots not equally
  /// spaced, a non-finite speed.
  void validate() const;
  /// The speeds at t (held before t_0 and after t_N, see the header).
  Eigen::Vector4d rotorSpeeds(double t) const;
  /// The input of knot interval k (0 <= k < N).
  PieceSpeeds<double> piece(std::size_t k) const;
  /// The smallest and largest value of rotor i's signed speed on knot
  /// interval k [rad/s]: its end values (linear, zoh), or also the cubic's
  /// interior extrema (bspline, the roots of its derivative).
  std::array<double, 2> pieceRange(std::size_t k, int i) const;
  /// Largest |phi_dot_i(t)| over [0, T] [rad/s] (exact for every interpolation).
  double peakSpeed() const;
  /// int_0^T sum_i (phi_dot_i(t) - hover_i)^2 dt [rad^2/s]: the effort
  /// measure of docs/open-loop-design.md, exact for every interpolation.
  double effort(const Eigen::Vector4d& hover) const;
  /// Throws InvalidArgument naming the knot (interval) and rotor when a speed
  /// exceeds max_speed in magnitude (max_speed > 0), or turns against the
  /// rotor's spin beyond round-off when allow_reverse is false (bspline: of
  /// the spline's values over the interval, not of its control points).
  void checkLimits(const VehicleParams& params, double max_speed, bool allow_reverse = true) const;
};

/// The signed hover speeds of a vehicle: spin_i sqrt(c_i / k2) of the hover
/// thrusts M^-1 (m|g|, 0, 0, 0) (seed 000 §5.1.3, seed 001 eqs 3-6).
Eigen::Vector4d hoverSpeeds(const VehicleParams& params);

/// The same in a RotorSchedule: `seconds` of hover on `knots` intervals.
RotorSchedule hoverSchedule(const VehicleParams& params, double seconds, int intervals);

/// A piecewise-constant schedule of quad/open_loop.hpp (seed 001's
/// hand-designed patterns) as a zoh RotorSchedule: its breakpoints as
/// knots, each segment's (saturated) speeds at its knot, the last row
/// repeated. The first segment must begin at 0.
RotorSchedule scheduleFromSegments(const quad::RotorSpeedSchedule& pattern);

/// Parses and validates a schedule file's text; `source` begins every error.
RotorSchedule scheduleFromJson(const std::string& text, const std::string& source = "<json>");
/// scheduleFromJson of the file at path (I/O errors name the path).
RotorSchedule loadSchedule(const std::string& path);
/// Validates, then formats (doubles round-trip exactly).
std::string scheduleToJson(const RotorSchedule& schedule);
/// Validates, then writes atomically (InvalidArgument before any file is
/// touched; std::runtime_error naming the path for I/O).
void saveSchedule(const RotorSchedule& schedule, const std::string& path);

/// What simulateSchedule returns.
struct ScheduleFlight {
  QuadState<double> final_state;
  quad::FlightLog log;  ///< rows every log_dt (empty when log_dt <= 0)
};

/// Flies `schedule` open loop on the vehicle from y0 over [0, T] with the
/// integrator of that registry name (any of integrate/registry.hpp; h its
/// step, or the first step of an adaptive one), restarting at every knot,
/// and logs every log_dt (0: final state only) with the rows of
/// quad::openLoopLogRow (reference position: y0's). Throws InvalidArgument
/// for an invalid schedule or vehicle, a speed beyond the vehicle's
/// max_rotor_speed, an unknown method name (listing the valid ones), or a
/// method that cannot integrate the quadcopter; and the method's error
/// (IntegrationError, e.g. the Euler-angle baseline at gimbal lock) when the
/// run fails. `adaptive`: the tolerances of an adaptive method (ignored by
/// the fixed-step ones).
ScheduleFlight simulateSchedule(const VehicleParams& params, const RotorSchedule& schedule,
                                const QuadState<double>& y0, double h, std::string_view method_name,
                                double log_dt = 0.0, const AdaptiveOptions& adaptive = {});

/// The same, logged at t = 0 and at the given times (increasing, in (0, T];
/// InvalidArgument otherwise): the rows of the flight at arbitrary times
/// (each is a breakpoint of the run, like a knot).
ScheduleFlight simulateScheduleAt(const VehicleParams& params, const RotorSchedule& schedule,
                                  const QuadState<double>& y0, double h, std::string_view method_name,
                                  const std::vector<double>& times);

}  // namespace liedyn::design
