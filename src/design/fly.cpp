// simulateSchedule: a rotor-speed schedule flown open loop by any method of
// the registry, restarted at every knot (include/liedyn/design/schedule.hpp).
// Every method is instantiated here, in double, for the one input type.
#include <algorithm>
#include <cmath>
#include <vector>

#include "liedyn/core/error.hpp"
#include "liedyn/design/schedule.hpp"
#include "liedyn/integrate/registry.hpp"
#include "liedyn/quad/dynamics.hpp"
#include "liedyn/quad/rotor.hpp"
#include "liedyn/quad/simulator.hpp"

namespace liedyn::design {

namespace {

/// The flight, logged at log_times (increasing, the first 0; empty: no log).
ScheduleFlight fly(const VehicleParams& params, const RotorSchedule& schedule, const QuadState<double>& y0, double h,
                   std::string_view method_name, const std::vector<double>& log_times,
                   const AdaptiveOptions& adaptive) {
  params.validate();
  schedule.validate();
  schedule.checkLimits(params, params.max_rotor_speed);
  if (!detail::isFiniteState(y0)) detail::throwInvalid("simulateSchedule: the start state is not finite");
  using Input = PieceSpeeds<double>;
  using Sys = quad::QuadcopterSystem<Input>;
  ScheduleFlight flight;
  flight.log.vehicle = params.name;
  flight.log.method = std::string(methodInfo(method_name).name);
  flight.log.scenario = "schedule";
  const Sys probe(params, Input{});
  const auto row = [&](double t, const QuadState<double>& y) {
    const Eigen::Vector4d speeds = schedule.rotorSpeeds(t);
    const Eigen::Vector4d w = probe.model().allocation() * quad::rotorThrusts(params, speeds);  // (5.12)
    quad::LogRow r = quad::stateRow(probe.model(), t, y, w(0));
    r.rotor_speed = speeds;
    r.command = w;
    r.s_ref_E = y0.X.translation();
    flight.log.rows.push_back(r);
  };
  MethodOptions options;
  options.adaptive = adaptive;
  flight.final_state = withMethod<Sys>(method_name, options, [&](auto& method) {
    QuadState<double> y = y0;
    std::size_t next = 0;  // the next log time
    if (!log_times.empty()) {
      row(0.0, y);
      next = 1;
    }
    for (std::size_t k = 0; k + 1 < schedule.knots.size(); ++k) {
      const double t0 = schedule.knots[k], t1 = schedule.knots[k + 1];
      std::vector<double> local{t0};
      std::vector<bool> logged{false};
      while (next < log_times.size() && log_times[next] <= t1) {
        if (log_times[next] > t0) {
          local.push_back(log_times[next]);
          logged.push_back(true);
        }
        ++next;
      }
      if (local.back() != t1) {  // the knot is a breakpoint of the run, not a row
        local.push_back(t1);
        logged.push_back(false);
      }
      const Sys sys(params, schedule.piece(k));
      y = method.integrateOnGrid(sys, y, local, h, [&](std::size_t i, double t, const QuadState<double>& yi) {
        if (i > 0 && logged[i]) row(t, yi);
      });
    }
    return y;
  });
  return flight;
}

}  // namespace

ScheduleFlight simulateSchedule(const VehicleParams& params, const RotorSchedule& schedule,
                                const QuadState<double>& y0, double h, std::string_view method_name,
                                double log_dt, const AdaptiveOptions& adaptive) {
  if (!std::isfinite(log_dt) || log_dt < 0.0) {
    detail::throwInvalid("simulateSchedule: log_dt = ", log_dt, " must be finite and >= 0 (0: no log)");
  }
  schedule.validate();
  return fly(params, schedule, y0, h, method_name,
             log_dt > 0.0 ? quad::logTimes(schedule.duration(), log_dt) : std::vector<double>{}, adaptive);
}

ScheduleFlight simulateScheduleAt(const VehicleParams& params, const RotorSchedule& schedule,
                                  const QuadState<double>& y0, double h, std::string_view method_name,
                                  const std::vector<double>& times) {
  schedule.validate();
  std::vector<double> log_times{0.0};
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!(times[i] > log_times.back()) || !(times[i] <= schedule.duration())) {
      detail::throwInvalid("simulateScheduleAt: times[", i, "] = ", times[i],
                           " s must increase, be > 0 and <= the schedule's duration ", schedule.duration(), " s");
    }
    log_times.push_back(times[i]);
  }
  return fly(params, schedule, y0, h, method_name, log_times, AdaptiveOptions{});
}

}  // namespace liedyn::design
