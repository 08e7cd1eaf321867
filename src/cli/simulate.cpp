// src/cli/simulate.cpp — `liedyn simulate`: fly a named scenario with a vehicle
// (preset or parameter file) and an integrator by name, write the flight log
// (docs/log-format.md) atomically, print a one-line summary (docs/cli.md).
// With --schedule FILE instead of --scenario it flies a rotor-speed schedule
// (liedyn design's output, design/schedule.hpp) open loop from rest at the
// origin, restarting the integrator at every knot.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "errors.hpp"
#include "liedyn/compare/flight.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/design/schedule.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/sensors.hpp"

namespace liedyn::cli {
namespace {

struct SimulateOptions {
  std::string vehicle, scenario, schedule, integrator = "rkmk4", noise = "none", wind, out;
  double dt = 1e-3, duration = 0.0, log_rate = 100.0, tol = 1e-9;
  std::uint64_t seed = 1;
  bool json = false;
};

/// --wind "MX,MY,MZ[,GUST_RMS]": the mean wind in E [m/s] and the RMS of the
/// seeded gusts on each axis (wind.hpp), seeded by --seed.
quad::Wind parseWind(const std::string& spec, std::uint64_t seed) {
  if (spec.empty()) return quad::Wind();
  std::vector<double> v;
  std::stringstream in(spec);
  std::string part;
  while (std::getline(in, part, ',')) {
    v.push_back(parseNumber("--wind '" + spec + "' (MX,MY,MZ[,GUST_RMS] in m/s)", part));
  }
  if (v.size() != 3 && v.size() != 4) {
    detail::throwInvalid("--wind '", spec, "': expected 3 or 4 numbers MX,MY,MZ[,GUST_RMS], got ", v.size());
  }
  return quad::Wind(Eigen::Vector3d(v[0], v[1], v[2]), v.size() == 4 ? v[3] : 0.0, seed);
}

/// --schedule FILE: the schedule flown open loop from rest at the origin (the
/// start state `liedyn design` designs from) over the schedule's knots; its
/// last knot sets the duration, and the wind (which needs the closed-loop
/// flight's drag model) is not available.
quad::FlightLog flySchedule(const SimulateOptions& o, const compare::FlightOptions& fo,
                            const quad::VehicleParams& params) {
  if (o.duration > 0.0) detail::throwInvalid("--duration: a --schedule's last knot sets the flight time");
  if (!o.wind.empty()) detail::throwInvalid("--wind: not available with --schedule (open loop, no drag model)");
  const design::RotorSchedule schedule = design::loadSchedule(o.schedule);
  quad::QuadState<double> y0;  // at rest at the origin, level
  y0.X = SO3xR3d::identity();
  y0.x.setZero();
  checkOutputFile("--out", o.out);
  quad::FlightLog log = design::simulateSchedule(params, schedule, y0, fo.h, o.integrator, 1.0 / o.log_rate,
                                                 fo.method.adaptive).log;
  log.scenario = "schedule " + o.schedule;
  return log;
}

void run(const SimulateOptions& o) {
  // everything is checked before the flight
  compare::FlightOptions fo;
  fo.integrator = o.integrator;
  fo.h = o.dt;
  fo.duration = o.duration;
  fo.log_rate = o.log_rate;
  fo.method.adaptive.atol = fo.method.adaptive.rtol = o.tol;
  compare::validate(fo);
  if (o.scenario.empty() == o.schedule.empty()) detail::throwInvalid("give exactly one of --scenario and --schedule");
  if (!o.scenario.empty()) quad::scenarioInfo(o.scenario);  // an unknown name lists the valid ones, before the vehicle is read
  const quad::VehicleParams params = quad::vehicleByNameOrFile(o.vehicle);
  const quad::SensorModel sensors = compare::sensorModelFromSpec(o.noise, o.seed);
  quad::FlightLog log;
  if (!o.schedule.empty()) {
    log = flySchedule(o, fo, params);
  } else {
    const quad::ScenarioSetup setup = quad::buildScenario(o.scenario, params);
    fo.wind = parseWind(o.wind, o.seed);
    checkOutputFile("--out", o.out);
    log = compare::fly(setup, params, fo);
  }
  const std::string what = o.schedule.empty() ? o.scenario : "schedule " + o.schedule;
  if (!compare::isNoNoise(o.noise)) {
    const std::string scenario = log.scenario;
    log = quad::measure(log, sensors);
    log.scenario = scenario + " (measured: noise " + o.noise + ", seed " + std::to_string(o.seed) + ")";
  }
  log.writeCsvFile(o.out);

  const compare::FlightSummary s = compare::summarize(log);
  const quad::LogRow& f = s.final_row;
  const bool drag = params.linear_drag.squaredNorm() > 0.0;
  if (o.json) {
    nlohmann::json j = {
        {"out", o.out}, {"vehicle", params.name}, {"scenario", what}, {"integrator", o.integrator},
        {"dt", o.dt}, {"duration", s.duration}, {"rows", s.rows}, {"rms_tracking_error", s.rms_tracking_error},
        {"saturated_time", s.saturated_time},
        {"final", {{"t", f.t}, {"s_E", {f.s_E.x(), f.s_E.y(), f.s_E.z()}}, {"v_E", {f.v_E.x(), f.v_E.y(), f.v_E.z()}},
                   {"q_EB", {f.q_EB.w(), f.q_EB.x(), f.q_EB.y(), f.q_EB.z()}},
                   {"omega_B", {f.omega_B.x(), f.omega_B.y(), f.omega_B.z()}}}},
        {"noise", o.noise}, {"seed", o.seed}, {"wind_acts", o.wind.empty() || drag}};
    std::cout << j.dump(2) << '\n';
  } else {
    std::printf(
        "%s, %s, %s h = %g s, %.3g s, %zu rows -> %s: RMS tracking error %.3g mm, saturated %.3g s, final s = "
        "(%.3f, %.3f, %.3f) m, v = (%.3f, %.3f, %.3f) m/s, |omega| = %.3g rad/s\n",
        what.c_str(), params.name.c_str(), o.integrator.c_str(), o.dt, s.duration, s.rows, o.out.c_str(),
        1e3 * s.rms_tracking_error, s.saturated_time, f.s_E.x(), f.s_E.y(), f.s_E.z(), f.v_E.x(), f.v_E.y(),
        f.v_E.z(), f.omega_B.norm());
  }
  if (!o.wind.empty() && !drag) {
    std::cerr << "liedyn simulate: note: " << params.name
              << " has no linear drag, so the wind does nothing (it acts through the drag, wind.hpp)\n";
  }
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate", "Fly a scenario and write its flight log (docs/log-format.md)");
  sub->add_option("--vehicle", o->vehicle, "Preset (liedyn list vehicles) or JSON parameter file")->required();
  CLI::Option* scenario = sub->add_option("--scenario", o->scenario, "Scenario (liedyn list scenarios)");
  sub->add_option("--schedule", o->schedule,
                  "Rotor-speed schedule file (liedyn design --out) flown open loop from rest at the origin")
      ->excludes(scenario);
  sub->add_option("--integrator", o->integrator, "Integrator (liedyn list integrators)")->capture_default_str();
  sub->add_option("--dt", o->dt, "Step [s] (first step of an adaptive integrator; 0 = automatic for those)")
      ->capture_default_str();
  sub->add_option("--tol", o->tol, "atol = rtol of an adaptive integrator")->capture_default_str();
  sub->add_option("--duration", o->duration, "Flight time [s] (default: the scenario's)");
  sub->add_option("--log-rate", o->log_rate, "Log rows per second [Hz]")->capture_default_str();
  sub->add_option("--noise", o->noise, "Sensor noise: none, realistic, or a JSON sensor-model file")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed of the sensor noise and the wind gusts")->capture_default_str();
  sub->add_option("--wind", o->wind, "Wind MX,MY,MZ[,GUST_RMS] in E [m/s] (acts through the vehicle's drag)");
  sub->add_option("--out", o->out, "The flight log to write (CSV)")->required();
  sub->add_flag("--json", o->json, "Print the summary as JSON");
  sub->callback([o] { guarded("simulate", [&] { run(*o); }); });
}

}  // namespace liedyn::cli
