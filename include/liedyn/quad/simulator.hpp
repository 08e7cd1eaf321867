// liedyn/quad/simulator.hpp — fly a scenario with any integrator and write a
// flight log (docs/log-format.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "liedyn/core/error.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/integrate/integrator.hpp"
#include "liedyn/quad/dynamics.hpp"
#include "liedyn/quad/flight_log.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/rotor.hpp"

namespace liedyn::quad {

/// Most rows a log grid may have: 1e8 rows of a LogRow (~300 bytes each) are
/// 30 GB, beyond any machine this runs on; more is taken for a mistyped T or
/// log_dt (T = 1e30 used to overflow the row count into one row).
inline constexpr double kMaxLogRows = 1e8;

/// The times of a log every log_dt over [0, T], T itself the last. Throws
/// InvalidArgument when T or log_dt is not positive and finite, or when the
/// grid would have more than kMaxLogRows rows.
std::vector<double> logTimes(double T, double log_dt);

/// Flies trajectory under controller from y0 for [0, T] with `method` (any
/// integrator of the common interface, integrate/integrator.hpp: h is its
/// step, or the first step of an adaptive one) and logs onto the grid
/// k log_dt into `log` (rows exactly on the grid for every method: the grid
/// times are the integrators' breakpoints). Wind (wind.hpp) acts through the
/// drag. The rows `log` held are replaced, its storage kept: a loop of
/// flights that passes one log allocates its rows once (a 60 s flight logged
/// at 100 Hz is 1.4 MB of rows, which glibc would otherwise map and unmap per
/// flight when its mmap threshold is fixed, as under Dask's workers:
/// docs/python.md, "Ensembles on Dask: memory").
template <typename Method, typename Controller>
void simulateInto(FlightLog& log, const VehicleParams& params, Controller controller, Trajectory trajectory,
                  const State<SO3xR3d, 6>& y0, double T, double h, double log_dt, Method method = Method{},
                  Wind wind = Wind()) {
  // h itself is the method's to check (0 is "automatic" for an adaptive one)
  if (!(log_dt > 0) || !(T > 0) || !std::isfinite(T) || !std::isfinite(log_dt)) {
    liedyn::detail::throwInvalid("simulate: T ", T, " and log_dt ", log_dt, " must be positive and finite");
  }
  const QuadcopterSystem<ControlledThrusts<Controller>> sys(
      params, ControlledThrusts<Controller>(params, std::move(controller), std::move(trajectory)),
      Gyroscopic::kIncluded, std::move(wind));
  const ControlledThrusts<Controller>& input = sys.model().input();  // the one the dynamics use
  const std::vector<double> times = logTimes(T, log_dt);
  log.vehicle = params.name;
  log.method = Method::kName;
  log.scenario.clear();
  log.rows.clear();
  log.rows.reserve(times.size());
  method.integrateOnGrid(sys, y0, times, h, [&](std::size_t, double t, const State<SO3xR3d, 6>& y) {
    log.rows.push_back(logRow(sys.model(), input, t, y));
  });
}

/// simulateInto a new log.
template <typename Method, typename Controller>
FlightLog simulate(const VehicleParams& params, Controller controller, Trajectory trajectory,
                   const State<SO3xR3d, 6>& y0, double T, double h, double log_dt,
                   Method method = Method{}, Wind wind = Wind()) {
  FlightLog log;
  simulateInto(log, params, std::move(controller), std::move(trajectory), y0, T, h, log_dt, std::move(method),
               std::move(wind));
  return log;
}

/// The part of a row that the state gives: time, position, velocity,
/// attitude, rates, and the specific force the model's accelerometer reads
/// at collective thrust c_sigma (with the wind at t).
template <typename Model>
LogRow stateRow(const Model& model, double t, const State<SO3xR3d, 6>& y, double c_sigma) {
  LogRow row;
  row.t = t;
  row.s_E = y.X.translation();
  row.v_E = y.x.head<3>();
  row.q_EB = y.X.rotation().quaternion();
  row.omega_B = y.x.tail<3>();
  row.specific_force_B = model.specificForce(t, y.X, y.x, c_sigma);
  return row;
}

/// One row of the log at (t, y): what the controller asked, what the mixer
/// gave, the specific force with the wind at t.
template <typename Model, typename Input>
LogRow logRow(const Model& model, const Input& input, double t, const State<SO3xR3d, 6>& y) {
  const VehicleParams& params = model.params();
  const MixedThrusts mixed = input.mixed(t, y.X, y.x);
  const Eigen::Vector4d w = model.allocation() * mixed.thrusts;  // (5.12)
  LogRow row = stateRow(model, t, y, w(0));
  for (int i = 0; i < 4; ++i) {
    row.rotor_speed(i) = rotorSpeedForThrust(params.rotors[i].spin, params.k2, mixed.thrusts(i), 0.0);  // unclamped: the mixer kept c within the limit
  }
  row.command = input.requested(t, y.X, y.x);
  row.saturated = mixed.saturated;
  row.s_ref_E = input.trajectory()(t).s;
  return row;
}

/// One input segment of a schedule, as a constant input: rotorSpeeds(t) is
/// the same at every t (flySchedule's piece).
struct ConstantRotorSpeeds {
  Eigen::Vector4d speeds = Eigen::Vector4d::Zero();  ///< signed [rad/s], already saturated
  Eigen::Vector4d rotorSpeeds(double) const { return speeds; }
};

/// Grid times and breakpoints closer than this many ulps of t are the same
/// instant in flySchedule: the rounding of a sum of a few segment durations
/// (each sum adds at most half an ulp) or of k log_dt, with margin.
inline constexpr double kSameInstantUlps = 8.0;

/// Flies a rotor-speed schedule from y0 at times[0] onto the grid `times`
/// (non-decreasing), calling output(i, times[i], y_i) for every time, and
/// returns the state at times.back().
///
/// The schedule's breakpoints are honoured: the run is split at every
/// breakpoint inside the span, and each piece [b_i, b_i+1] is integrated
/// with its segment as a constant input (ConstantRotorSpeeds), restarting
/// the method's step grid at b_i with the state carried over. So no step
/// crosses a jump and every stage of a step, the one at c = 1 on b_i+1
/// included, sees that step's segment: the input is smooth on each piece and
/// the method keeps its order whatever h and wherever times[0] falls (the
/// left limit at a boundary for a step ending there, the right limit for one
/// starting there — what the exact solution of a piecewise-constant input
/// sees). This is the piecewise integration of an ODE with a discontinuous
/// right-hand side at known times (Hairer, Norsett & Wanner, Solving ODEs I,
/// 2nd ed., §II.6, "discontinuities": integrate up to the discontinuity and
/// restart there). Any method of the common interface (integrator.hpp).
template <typename Method, typename Output>
State<SO3xR3d, 6> flySchedule(Method& method, const RotorSpeedSchedule& schedule,
                              const State<SO3xR3d, 6>& y0, std::span<const double> times, double h,
                              Output&& output, Gyroscopic gyroscopic = Gyroscopic::kIncluded,
                              const Wind& wind = Wind()) {
  liedyn::detail::validateTimes("flySchedule", times);
  const std::vector<double>& b = schedule.breakpoints();
  State<SO3xR3d, 6> y = y0;
  double t = times.front();
  std::size_t next = 1;  // the next grid time to output
  output(std::size_t{0}, t, y);
  constexpr std::size_t kNotOnGrid = static_cast<std::size_t>(-1);
  while (next < times.size()) {
    const long piece = schedule.pieceAt(t);
    // the end of the piece holding t: its next boundary, or past the span
    const auto upper = std::upper_bound(b.begin(), b.end(), t);
    const double end = (upper == b.end()) ? times.back() : std::min(*upper, times.back());
    // A grid time and a breakpoint a few ulps apart are one instant: the
    // breakpoints are sums of segment durations and the grid is k log_dt,
    // each rounded, so 1.6 on one may be 1.6000000000000001 on the other.
    // Kept apart they would leave a piece of a few 1e-16 s, which an adaptive
    // method rejects as a step-size underflow; merged, the row at that time
    // is the state at the breakpoint (the difference, ulps of t times the
    // rates, is far below the integration's own rounding).
    const double same_instant = kSameInstantUlps * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(end));
    std::vector<double> local{t};
    std::vector<std::size_t> index{kNotOnGrid};
    while (next < times.size() && times[next] <= end + same_instant) {
      local.push_back(times[next]);
      index.push_back(next++);
    }
    if (end - local.back() > same_instant) {  // the boundary is a breakpoint of the run, not a row
      local.push_back(end);
      index.push_back(kNotOnGrid);
    }
    const QuadcopterSystem<ConstantRotorSpeeds> sys(schedule.params(),
                                                    ConstantRotorSpeeds{schedule.pieceSpeeds(piece)},
                                                    gyroscopic, wind);
    y = method.integrateOnGrid(sys, y, local, h, [&](std::size_t k, double tk, const State<SO3xR3d, 6>& yk) {
      if (k > 0 && index[k] != kNotOnGrid) output(index[k], tk, yk);
    });
    t = end;
  }
  return y;
}

/// One row of an open-loop log at (t, y): the schedule's (saturated) rotor
/// speeds, their thrusts by the rotor law and wrench (c_Sigma, n) = M c
/// (seed 000 eq 5.12) as the command, and the specific force the model's
/// accelerometer reads (QuadcopterBody::specificForce: +|g| along 3^B in
/// hover). `saturated` says the schedule's speeds were clamped at the limit.
template <typename Model>
LogRow openLoopLogRow(const Model& model, const RotorSpeedSchedule& schedule, double t,
                      const State<SO3xR3d, 6>& y, const Eigen::Vector3d& s_ref_E) {
  const Eigen::Vector4d speeds = schedule.rotorSpeeds(t);
  const Eigen::Vector4d w = model.allocation() * rotorThrusts(model.params(), speeds);  // (5.12)
  LogRow row = stateRow(model, t, y, w(0));
  row.rotor_speed = speeds;
  row.command = w;
  row.saturated = schedule.saturatedAt(t);
  row.s_ref_E = s_ref_E;
  return row;
}

/// Flies a schedule over [0, schedule.duration()] with flySchedule and logs
/// every log_dt (logTimes), the reference being the start position (seed
/// 001's patterns return to it). The rows of openLoopLogRow.
template <typename Method>
FlightLog simulateOpenLoop(const RotorSpeedSchedule& schedule, const State<SO3xR3d, 6>& y0, double h,
                           double log_dt, Method method = Method{}, Wind wind = Wind()) {
  const std::vector<double> times = logTimes(schedule.duration(), log_dt);
  const QuadcopterSystem<ConstantRotorSpeeds> model(schedule.params(), ConstantRotorSpeeds{}, Gyroscopic::kIncluded,
                                                    wind);
  FlightLog log;
  log.vehicle = schedule.params().name;
  log.method = Method::kName;
  log.rows.reserve(times.size());
  flySchedule(method, schedule, y0, times, h,
              [&](std::size_t, double t, const State<SO3xR3d, 6>& y) {
                log.rows.push_back(openLoopLogRow(model.model(), schedule, t, y, y0.X.translation()));
              },
              Gyroscopic::kIncluded, wind);
  return log;
}

}  // namespace liedyn::quad
