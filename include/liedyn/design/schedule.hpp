// liedyn/design/schedule.hpp — rotor-speed schedules as data, and flying
// them open loop (docs/open-loop-design.md, "Schedule files").
//
// A schedule is a list of knots t_0 = 0 < t_1 < ... < t_N = T with the four
// signed rotor speeds phi_dot_i(t_k) [rad/s, + counter-clockwise about 3^B]
// at each, and an interpolation between them:
//  * "linear": phi_dot(t) linear on each [t_k, t_k+1] (continuous, with a
//    kink at every knot);
//  * "zoh": phi_dot(t) = phi_dot(t_k) on [t_k, t_k+1) (the speeds of the
//    last knot are not used), seed 001's piecewise-constant patterns.
// Before t_0 and from t_N on, the rotors turn at the speeds of the last
// knot used (phi_dot(t_0) before, phi_dot(t_N) — linear — or
// phi_dot(t_N-1) — zoh — after). The thrusts are seed 001 eqs (3)-(6)
// (quad/rotor.hpp) of those speeds.
//
// The file (JSON; every key required unless marked optional, no other keys):
//
//   {
//     "format": "liedyn-rotor-schedule",
//     "version": 1,
//     "vehicle": "seed generic",            (optional: the vehicle it was designed for)
//     "interpolation": "linear",            ("linear" or "zoh")
//     "units": "rad/s",                     (optional; if present must be "rad/s")
//     "knots": [0.0, 0.5, 1.0],             (seconds, strictly increasing, t_0 = 0)
//     "rotor_speeds": [[495.2, -495.2, 495.2, -495.2], ...]   (one row of 4 per knot)
//   }
//
// The loader is strict (the style of quad/params_io.cpp): malformed JSON, a
// missing, unknown, duplicate or mistyped key, a non-finite number, knots
// that do not start at 0 or do not increase, a row count that differs from
// the knot count, a row that is not 4 numbers, or a file larger than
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

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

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

enum class Interpolation { kLinear, kZeroOrderHold };
const char* toString(Interpolation i);
/// "linear" or "zoh"; InvalidArgument naming the valid ones otherwise.
Interpolation interpolationFromString(std::string_view s);

struct RotorSchedule {
  std::string vehicle;  ///< the vehicle it was designed for (informative)
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<double> knots;                ///< t_0 = 0 < t_1 < ... [s]
  std::vector<Eigen::Vector4d> speeds;      ///< signed rotor speeds at each knot [rad/s]

  double duration() const { return knots.empty() ? 0.0 : knots.back(); }
  /// Throws InvalidArgument naming the first problem: fewer than 2 knots,
  /// t_0 != 0, knots not finite and strictly increasing, speeds.size() !=
  /// knots.size(), a non-finite speed.
  void validate() const;
  /// The speeds at t (held before t_0 and after t_N, see the header).
  Eigen::Vector4d rotorSpeeds(double t) const;
  /// The input of knot interval k (0 <= k < N) as a linear piece (a zoh
  /// piece is a linear one with w1 = w0).
  quad::LinearRotorSpeeds<double> piece(std::size_t k) const;
  /// Largest |phi_dot_i| over the knots [rad/s] (the peak of the schedule:
  /// both interpolations stay between knot values).
  double peakSpeed() const;
  /// int_0^T sum_i (phi_dot_i(t) - hover_i)^2 dt [rad^2/s]: the effort
  /// measure of docs/open-loop-design.md, exact for both interpolations.
  double effort(const Eigen::Vector4d& hover) const;
  /// Throws InvalidArgument naming the knot and rotor when a speed exceeds
  /// max_speed in magnitude (max_speed > 0), or turns against the rotor's
  /// spin beyond round-off when allow_reverse is false.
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
/// run fails.
ScheduleFlight simulateSchedule(const VehicleParams& params, const RotorSchedule& schedule,
                                const QuadState<double>& y0, double h, std::string_view method_name,
                                double log_dt = 0.0);

}  // namespace liedyn::design
