// liedyn/quad/scenario_registry.hpp — the flights of `liedyn simulate` by
// name: the closed-loop references of scenarios.hpp with their controller,
// and seed 001's open-loop rotor-speed patterns (open_loop.hpp), each built
// for a given vehicle with its start state and default duration.
//
// Adding a scenario is one entry in kScenarioTable (src/quad/scenario_registry.cpp):
// its ScenarioInfo and a function that builds the ScenarioSetup for a vehicle.
// What flies a setup with an integrator chosen by name is
// liedyn/compare/flight.hpp (it needs every method, so Boost).
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "liedyn/integrate/system.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/params.hpp"

namespace liedyn::quad {

enum class ScenarioKind {
  kClosedLoop,  ///< a reference trajectory tracked by a controller through the mixer
  kOpenLoop,    ///< a rotor-speed schedule, no feedback (seed 001)
};
enum class ControllerKind {
  kNone,       ///< open loop
  kLqr,        ///< LqrController::withBrysonWeights (hover linearisation, seed 000 eqs 5.21-5.22)
  kGeometric,  ///< GeometricController (Lee, Leok & McClamroch 2010)
};
const char* toString(ScenarioKind k);
const char* toString(ControllerKind k);

struct ScenarioInfo {
  std::string_view name;         ///< lower case, dashes
  ScenarioKind kind;
  ControllerKind controller;     ///< kNone for the open-loop ones
  double default_duration;       ///< [s]; an open-loop pattern's is its schedule's length
  std::string_view description;
};

/// Everything a flight needs besides the vehicle and the integrator.
struct ScenarioSetup {
  std::string name;
  ScenarioKind kind = ScenarioKind::kClosedLoop;
  ControllerKind controller = ControllerKind::kNone;
  Trajectory trajectory;                      ///< closed loop: the reference
  std::optional<RotorSpeedSchedule> schedule; ///< open loop: the rotor speeds (hover after its end)
  State<SO3xR3d, 6> y0;                       ///< start state
  double duration = 0.0;                      ///< default flight time [s]
  std::string description;
};

/// The registered scenarios, in the order `liedyn list scenarios` prints them.
std::span<const ScenarioInfo> scenarioInfos();
/// Comma-separated names (for messages and --help).
std::string scenarioNames();
/// The scenario of that name; InvalidArgument listing the valid names otherwise.
const ScenarioInfo& scenarioInfo(std::string_view name);
/// The scenario built for `params` (validated first); InvalidArgument for an
/// unknown name or a pattern the vehicle cannot fly (thrust limits).
ScenarioSetup buildScenario(std::string_view name, const VehicleParams& params);

/// The vehicle presets by name (presets:: in params.hpp).
struct VehiclePresetInfo {
  std::string_view name;
  VehicleParams (*make)();
  std::string_view description;
};
std::span<const VehiclePresetInfo> vehiclePresets();
std::string vehiclePresetNames();
/// A preset by name, or else a JSON parameter file (params_io.hpp) at that
/// path. A name that is neither is an InvalidArgument listing the presets;
/// a file that does not load is the loader's InvalidArgument (path, key).
VehicleParams vehicleByNameOrFile(const std::string& name_or_path);

}  // namespace liedyn::quad
