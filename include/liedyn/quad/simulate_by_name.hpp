// liedyn/quad/simulate_by_name.hpp — simulate() with the integrator picked by
// its registry name (integrate/registry.hpp), for the command line and the
// bindings. Includes every method (and Boost.Odeint's headers); code that
// knows its method at compile time includes simulator.hpp alone.
#pragma once

#include <string_view>

#include "liedyn/integrate/registry.hpp"
#include "liedyn/quad/simulator.hpp"

namespace liedyn::quad {

/// simulateInto() with the method of that name (options: its tolerances, if
/// it is adaptive); an unknown name lists the valid ones.
template <typename Controller>
void simulateInto(FlightLog& log, std::string_view integrator, const MethodOptions& options,
                  const VehicleParams& params, Controller controller, Trajectory trajectory,
                  const State<SO3xR3d, 6>& y0, double T, double h, double log_dt, Wind wind = Wind()) {
  using Sys = QuadcopterSystem<ControlledThrusts<Controller>>;
  withMethod<Sys>(integrator, options, [&](auto& method) {
    simulateInto(log, params, controller, trajectory, y0, T, h, log_dt, method, wind);
  });
}

/// simulate() with the method of that name: simulateInto a new log.
template <typename Controller>
FlightLog simulate(std::string_view integrator, const MethodOptions& options, const VehicleParams& params,
                   Controller controller, Trajectory trajectory, const State<SO3xR3d, 6>& y0, double T,
                   double h, double log_dt, Wind wind = Wind()) {
  FlightLog log;
  simulateInto(log, integrator, options, params, std::move(controller), std::move(trajectory), y0, T, h, log_dt,
               std::move(wind));
  return log;
}

}  // namespace liedyn::quad
