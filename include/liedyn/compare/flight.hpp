// liedyn/compare/flight.hpp — fly a named scenario (quad/scenario_registry.hpp)
// with an integrator chosen by its registry name: what `liedyn simulate`
// and the bindings call. Part of liedyn::compare (it compiles every method
// of the registry, Boost.Odeint's included).
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "liedyn/integrate/registry.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/flight_log.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/quad/simulate_by_name.hpp"
#include "liedyn/quad/wind.hpp"

namespace liedyn::quad {
// The closed-loop flights by integrator name with the presets' two
// controllers are compiled once, in src/compare/flight.cpp: each is every
// method of the registry through the whole flight loop (minutes of compile
// time), so an includer links liedyn::compare instead of compiling them again.
extern template void simulateInto<LqrController>(FlightLog&, std::string_view, const MethodOptions&,
                                                const VehicleParams&, LqrController, Trajectory,
                                                const State<SO3xR3d, 6>&, double, double, double, Wind);
extern template void simulateInto<GeometricController>(FlightLog&, std::string_view, const MethodOptions&,
                                                      const VehicleParams&, GeometricController, Trajectory,
                                                      const State<SO3xR3d, 6>&, double, double, double, Wind);
}  // namespace liedyn::quad

namespace liedyn::compare {

struct FlightOptions {
  std::string integrator = "rkmk4";
  MethodOptions method;      ///< tolerances of an adaptive integrator
  double h = 1e-3;           ///< step (first step of an adaptive one; 0 = automatic for those)
  double duration = 0.0;     ///< [s]; 0 = the scenario's default
  double log_rate = 100.0;   ///< rows per second [Hz]
  quad::Wind wind;           ///< acts through the vehicle's linear drag (wind.hpp)
};

/// Checks the options (integrator name, h, duration, log rate) before any
/// work; InvalidArgument naming the option and, for a name, the valid ones.
void validate(const FlightOptions& options);

/// Flies the setup with `params` (closed loop: its controller on its
/// reference through the saturating mixer, quad::simulate; open loop: the
/// rotor-speed schedule piece by piece, quad::flySchedule, hover after its
/// end) and returns the log with vehicle, method and scenario set.
quad::FlightLog fly(const quad::ScenarioSetup& setup, const quad::VehicleParams& params,
                    const FlightOptions& options);

/// quad::simulateOpenLoop (quad/simulator.hpp: the schedule piece by piece,
/// exactly its length) with the method of that name, compiled here once.
quad::FlightLog simulateOpenLoop(std::string_view integrator, const MethodOptions& options,
                                 const quad::RotorSpeedSchedule& schedule, const State<SO3xR3d, 6>& y0, double h,
                                 double log_dt, const quad::Wind& wind);

/// Summary numbers of a log for the one-line report.
struct FlightSummary {
  double rms_tracking_error = 0.0;  ///< RMS |s - s_ref| over all rows [m]
  double saturated_time = 0.0;      ///< time with the saturated flag set [s] (rows x log interval)
  double duration = 0.0;
  std::size_t rows = 0;
  quad::LogRow final_row;
};
FlightSummary summarize(const quad::FlightLog& log);

/// "none" (no noise), "realistic" (quad::realisticSensors, quad/sensors.hpp), or a JSON file with
/// the fields of quad::SensorModel (any subset; others 0), with `seed`.
/// InvalidArgument naming the file and key for a bad file.
quad::SensorModel sensorModelFromSpec(const std::string& spec, std::uint64_t seed);
/// Whether sensorModelFromSpec(spec) adds no noise at all.
bool isNoNoise(const std::string& spec);

}  // namespace liedyn::compare
