// The named scenarios of `liedyn simulate` (scenario_registry.hpp).
#include "liedyn/quad/scenario_registry.hpp"

#include <array>
#include <filesystem>

#include "liedyn/core/error.hpp"
#include "liedyn/quad/params_io.hpp"
#include "liedyn/quad/scenarios.hpp"

namespace liedyn::quad {

const char* toString(ScenarioKind k) {
  return k == ScenarioKind::kClosedLoop ? "closed loop" : "open loop";
}
const char* toString(ControllerKind k) {
  switch (k) {
    case ControllerKind::kNone: return "none";
    case ControllerKind::kLqr: return "lqr";
    case ControllerKind::kGeometric: return "geometric";
  }
  return "unknown";
}

namespace {

using Eigen::Vector3d;

/// Where the closed-loop flights happen: 1 m above the origin of E.
const Vector3d kHoverPoint(0.0, 0.0, 1.0);
/// hover: the start is off the hover point by this much (0.2 m to the side,
/// 0.3 m low), so the LQR has something to correct.
const Vector3d kHoverStartOffset(0.2, 0.0, -0.3);
/// step: 1 m along 1^E and 0.5 m up, at t = 1 s.
const Vector3d kStepSize(1.0, 0.0, 0.5);
constexpr double kStepTime = 1.0;
/// circle: r = 1 m at 0.5 rad/s (0.5 m/s, a period of 12.6 s), as quad_flight.
constexpr double kCircleRadius = 1.0;
constexpr double kCircleRate = 0.5;
/// figure-eight: 1 m half-width at 0.5 rad/s.
constexpr double kEightSize = 1.0;
constexpr double kEightRate = 0.5;
/// square (closed loop): 2 m sides, 3 s legs with minimum-jerk profiles.
constexpr double kSquareSide = 2.0;
constexpr double kSquareLegTime = 3.0;
/// seed 001's patterns: a 2 m square at 0.1 rad tilt; take off by 1 m and move 2 m.
constexpr double kPatternSide = 2.0;
constexpr double kPatternTilt = 0.1;
constexpr double kTakeOffHeight = 1.0;
constexpr double kTakeOffDistance = 2.0;

State<SO3xR3d, 6> restAt(const Vector3d& s_E) {
  return {SO3xR3d(SO3d(), s_E), Eigen::Matrix<double, 6, 1>::Zero()};
}

ScenarioSetup closedLoop(const ScenarioInfo& info, Trajectory trajectory, const Vector3d& start) {
  ScenarioSetup s;
  s.name = info.name;
  s.kind = info.kind;
  s.controller = info.controller;
  s.trajectory = std::move(trajectory);
  s.y0 = restAt(start);
  s.duration = info.default_duration;
  s.description = info.description;
  return s;
}

ScenarioSetup openLoop(const ScenarioInfo& info, RotorSpeedSchedule schedule, const Vector3d& start) {
  ScenarioSetup s;
  s.name = info.name;
  s.kind = info.kind;
  s.controller = ControllerKind::kNone;
  s.duration = schedule.duration();
  s.schedule.emplace(std::move(schedule));
  s.y0 = restAt(start);
  s.description = info.description;
  return s;
}

struct ScenarioEntry {
  ScenarioInfo info;
  ScenarioSetup (*build)(const ScenarioInfo&, const VehicleParams&);
};

// One entry per scenario (a new one is one more line here).
const std::array<ScenarioEntry, 9> kScenarioTable{{
    {{"hover", ScenarioKind::kClosedLoop, ControllerKind::kLqr, 5.0,
      "LQR recovers hover 1 m up from a start 0.2 m aside and 0.3 m low"},
     [](const ScenarioInfo& i, const VehicleParams&) {
       return closedLoop(i, scenarios::hover(kHoverPoint), kHoverPoint + kHoverStartOffset);
     }},
    {{"step", ScenarioKind::kClosedLoop, ControllerKind::kLqr, 6.0,
      "LQR, a position step of (1, 0, 0.5) m at t = 1 s from hover 1 m up"},
     [](const ScenarioInfo& i, const VehicleParams&) {
       return closedLoop(i, scenarios::step(kHoverPoint, kHoverPoint + kStepSize, kStepTime), kHoverPoint);
     }},
    {{"circle", ScenarioKind::kClosedLoop, ControllerKind::kGeometric, 20.0,
      "geometric SE(3) controller, circle r = 1 m at 0.5 rad/s, 1 m up"},
     [](const ScenarioInfo& i, const VehicleParams&) {
       const Trajectory t = scenarios::circle(kHoverPoint, kCircleRadius, kCircleRate);
       return closedLoop(i, t, t(0.0).s);
     }},
    {{"figure-eight", ScenarioKind::kClosedLoop, ControllerKind::kGeometric, 20.0,
      "geometric SE(3) controller, lemniscate of Gerono 1 m wide at 0.5 rad/s"},
     [](const ScenarioInfo& i, const VehicleParams&) {
       const Trajectory t = scenarios::figureEight(kHoverPoint, kEightSize, kEightRate);
       return closedLoop(i, t, t(0.0).s);
     }},
    {{"square", ScenarioKind::kClosedLoop, ControllerKind::kGeometric, 15.0,
      "geometric SE(3) controller, 2 m square of minimum-jerk legs (3 s each)"},
     [](const ScenarioInfo& i, const VehicleParams&) {
       return closedLoop(i, scenarios::squareWaypoints(kHoverPoint, kSquareSide, kSquareLegTime), kHoverPoint);
     }},
    {{"excitation", ScenarioKind::kClosedLoop, ControllerKind::kGeometric, 20.0,
      "identification flight: orthogonal multisines on roll, pitch, yaw and collective around hover 1 m up"},
     [](const ScenarioInfo& i, const VehicleParams& p) {
       const Trajectory t = scenarios::excitation(p, kHoverPoint);
       return closedLoop(i, t, t(0.0).s);
     }},
    {{"excitation-figure-eight", ScenarioKind::kClosedLoop, ControllerKind::kGeometric, 20.0,
      "identification flight: the same multisines along a 1 m figure-eight"},
     [](const ScenarioInfo& i, const VehicleParams& p) {
       scenarios::ExcitationOptions o;
       o.figure_eight_size = kEightSize;
       const Trajectory t = scenarios::excitation(p, kHoverPoint, o);
       return closedLoop(i, t, t(0.0).s);
     }},
    {{"square-open-loop", ScenarioKind::kOpenLoop, ControllerKind::kNone, 0.0,
      "seed 001's open-loop square: 2 m legs at 0.1 rad tilt, rotor speeds only"},
     [](const ScenarioInfo& i, const VehicleParams& p) {
       return openLoop(i, squarePattern(p, kPatternSide, kPatternTilt), kHoverPoint);
     }},
    {{"take-off-forward", ScenarioKind::kOpenLoop, ControllerKind::kNone, 0.0,
      "seed 001's open-loop take-off by 1 m, then 2 m forward along 1^E"},
     [](const ScenarioInfo& i, const VehicleParams& p) {
       return openLoop(i, takeOffForward(p, kTakeOffHeight, kTakeOffDistance, kPatternTilt), Vector3d::Zero());
     }},
}};

const std::array<ScenarioInfo, kScenarioTable.size()> kInfos = [] {
  std::array<ScenarioInfo, kScenarioTable.size()> out{};
  for (std::size_t i = 0; i < kScenarioTable.size(); ++i) out[i] = kScenarioTable[i].info;
  return out;
}();

const std::array<VehiclePresetInfo, 4> kPresets{{
    {"seed-generic", &presets::seedGeneric, "the seeds' generic X quad: 1 kg, l = 0.2 m, k2 = 1e-5"},
    {"crazyflie2", &presets::crazyflie2, "Crazyflie 2.0 (Foerster 2015, as CrazyS carries it), X layout"},
    {"hummingbird", &presets::hummingbird, "AscTec Hummingbird (RotorS), + layout"},
    {"iris", &presets::iris, "PX4 Iris (PX4 SITL Gazebo), asymmetric rotors"},
}};

template <typename Table, typename Name>
std::string joinNames(const Table& table, Name name) {
  std::string out;
  for (const auto& e : table) {
    if (!out.empty()) out += ", ";
    out += name(e);
  }
  return out;
}

}  // namespace

std::span<const ScenarioInfo> scenarioInfos() { return kInfos; }

std::string scenarioNames() {
  return joinNames(kInfos, [](const ScenarioInfo& i) { return std::string(i.name); });
}

const ScenarioInfo& scenarioInfo(std::string_view name) {
  for (const ScenarioInfo& i : kInfos) {
    if (i.name == name) return i;
  }
  detail::throwInvalid("unknown scenario '", name, "'; the scenarios are: ", scenarioNames());
}

ScenarioSetup buildScenario(std::string_view name, const VehicleParams& params) {
  params.validate();
  for (const ScenarioEntry& e : kScenarioTable) {
    if (e.info.name == name) return e.build(e.info, params);
  }
  scenarioInfo(name);  // throws, listing the names
  detail::throwInvalid("unknown scenario '", name, "'");
}

std::span<const VehiclePresetInfo> vehiclePresets() { return kPresets; }

std::string vehiclePresetNames() {
  return joinNames(kPresets, [](const VehiclePresetInfo& p) { return std::string(p.name); });
}

VehicleParams vehicleByNameOrFile(const std::string& name_or_path) {
  for (const VehiclePresetInfo& p : kPresets) {
    if (p.name == name_or_path) return p.make();
  }
  // Not a preset: a parameter file if it looks like a path or exists.
  std::error_code ec;
  const bool looks_like_path = name_or_path.find('/') != std::string::npos ||
                               name_or_path.ends_with(".json") ||
                               std::filesystem::exists(name_or_path, ec);
  if (!looks_like_path) {
    detail::throwInvalid("unknown vehicle '", name_or_path, "': not a preset (", vehiclePresetNames(),
                         ") nor a parameter file (a path, e.g. ./my_quad.json)");
  }
  return loadVehicleParams(name_or_path);
}

}  // namespace liedyn::quad
