// src/cli/identify.cpp — `liedyn identify`: the identification pipeline
// (liedyn/ident/estimators.hpp) on logs named on the command line:
//   log -> map -> problem -> solve -> report, then the identified vehicle
// written as a parameter file (quad/params_io.hpp, atomic).
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/ident/column_map.hpp"
#include "liedyn/ident/estimators.hpp"
#include "liedyn/ident/preprocess.hpp"
#include "liedyn/quad/flight_log.hpp"
#include "liedyn/quad/detail/atomic_file.hpp"
#include "liedyn/quad/params_io.hpp"

namespace liedyn::cli {
namespace {

struct IdentifyArgs {
  std::vector<std::string> logs;
  std::string map, vehicle, method = "equation-error", free = "k2,kappa", integrator = "rkmk4";
  std::string loss = "none", out, actuator_map_out;
  std::string command_hold = "linear";  ///< output error on commands: linear | zero
  std::string covariance = "model";     ///< output error: model | window-sandwich
  double window = 0.5;
  double from = -1.0, to = -1.0;
  int sg_half_window = 5, sg_order = 3;
  double rotor_noise = 0.0;
  std::string torque_rows = "acceleration";
  bool json = false, mass_per_log = false, motor_lag = false;
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

/// Rotor speeds from commands through the map's actuator map (fixed
/// coefficients), signed by the vehicle's spins.
void applyActuatorMap(ident::FlightData& d, const ident::ActuatorMap& map, const quad::VehicleParams& v) {
  for (bool f : map.free)
    if (f)
      detail::throwInvalid(d.source, ": actuator-map coefficients are estimated by the equation error only "
                                     "(--method equation-error); fix them in the map for this method");
  if (map.output != ident::ActuatorMap::Output::kRotorSpeed)
    detail::throwInvalid(d.source, ": an actuator map with output 'thrust' is not supported by the estimators yet; "
                                   "give one with output 'rotor_speed'");
  if (map.needsVoltage() && !d.has(ident::Signal::kBatteryVoltage))
    detail::throwInvalid(d.source, ": the actuator map scales by the battery voltage, which the log does not have");
  d.rotor_speed.resize(d.size());
  for (std::size_t i = 0; i < d.size(); ++i)
    for (int k = 0; k < 4; ++k) {
      const double vb = map.needsVoltage() ? d.battery_voltage[i] : 0.0;
      d.rotor_speed[i](k) = v.rotors[static_cast<std::size_t>(k)].spin * std::max(0.0, map.evaluate(d.command[i](k), vb));
    }
}

void run(const IdentifyArgs& a) {
  const quad::VehicleParams vehicle = quad::vehicleByNameOrFile(a.vehicle);
  const ident::Method method = ident::methodFromName(a.method);
  ident::ProblemOptions po;
  po.free = splitList(a.free);
  po.loss = ident::lossFromName(a.loss);
  po.mass_per_log = a.mass_per_log;
  if (a.covariance != "model" && a.covariance != "window-sandwich")
    detail::throwInvalid("--covariance '", a.covariance, "': model or window-sandwich");
  if (a.covariance == "window-sandwich" && method != ident::Method::kOutputError)
    detail::throwInvalid("--covariance window-sandwich: only the output error has windows (--method output-error)");
  // log -> map -> FlightData
  std::vector<ident::FlightData> logs;
  std::optional<ident::ColumnMap> map;
  if (!a.map.empty()) map = ident::ColumnMap::readFile(a.map);
  // The equation error evaluates an actuator map inside its residual (its
  // coefficients and motor_tau may then be free); the output error drives
  // its windows by the commands through it (OutputErrorOptions::actuator_map,
  // with the vehicle's motor lag, motor_tau free or fixed); the thrust stand
  // takes rotor speeds computed from it here (fixed coefficients).
  std::optional<ident::ActuatorMap> map_in_residual;
  for (const std::string& path : a.logs) {
    ident::FlightData d;
    if (map) {
      ident::ReadOptions ro;
      std::array<int, 4> spin{};
      for (int k = 0; k < 4; ++k) spin[static_cast<std::size_t>(k)] = vehicle.rotors[static_cast<std::size_t>(k)].spin;
      ro.vehicle_spin = spin;
      d = ident::readLogFile(path, *map, ro);
      if (!d.has(ident::Signal::kRotorSpeed) && d.has(ident::Signal::kCommand) && map->actuator_map) {
        if (method == ident::Method::kEquationError || method == ident::Method::kOutputError)
          map_in_residual = map->actuator_map;
        else
          applyActuatorMap(d, *map->actuator_map, vehicle);
      }
    } else {
      d = ident::fromFlightLog(quad::readCsvFile(path), path);
    }
    if (a.from >= 0 || a.to >= 0)
      d = ident::cutWindow(d, a.from >= 0 ? a.from : d.t.front(), a.to >= 0 ? a.to : d.t.back());
    logs.push_back(std::move(d));
  }
  // problem -> solve
  ident::Solution s = [&] {
    switch (method) {
      case ident::Method::kStatic: {
        if (logs.size() != 1) detail::throwInvalid("--method static takes one stand log, got ", logs.size());
        return ident::Problem::thrustStand(logs[0], vehicle, po).solve();
      }
      case ident::Method::kEquationError: {
        ident::EquationErrorOptions ee;
        ee.differentiator.half_window = a.sg_half_window;
        ee.differentiator.order = a.sg_order;
        if (!(a.rotor_noise >= 0.0 && a.rotor_noise < 1.0)) {
          detail::throwInvalid("--rotor-noise ", a.rotor_noise, ": a fraction of the rotor speed in [0, 1)");
        }
        ee.rotor_speed_relative_sigma = a.rotor_noise;
        ee.actuator_map = map_in_residual;
        ee.motor_lag = a.motor_lag;
        if (a.torque_rows == "rotor") {
          ee.torque_rows_in_rotor_units = true;
        } else if (a.torque_rows != "acceleration") {
          detail::throwInvalid("--torque-rows '", a.torque_rows, "': acceleration or rotor");
        }
        return ident::Problem::equationError(logs, vehicle, po, ee).solve();
      }
      case ident::Method::kOutputError: {
        ident::OutputErrorOptions oe;
        oe.integrator = a.integrator;
        oe.window = a.window;
        oe.actuator_map = map_in_residual;
        oe.window_sandwich = a.covariance == "window-sandwich";
        if (a.command_hold == "zero") {
          oe.command_zero_order_hold = true;
        } else if (a.command_hold != "linear") {
          detail::throwInvalid("--command-hold '", a.command_hold, "': linear or zero");
        }
        return ident::Problem::outputError(logs, vehicle, po, oe).solve();
      }
    }
    detail::throwInvalid("unknown method");
  }();
  // report
  std::cout << (a.json ? s.report.json() : s.report.text());
  if (!a.actuator_map_out.empty()) {
    if (!s.actuator_map)
      detail::throwInvalid("--actuator-map-out: this run fitted no actuator map (the static method with pwm and "
                           "battery voltage does)");
    quad::internal::writeFileAtomically("liedyn identify", a.actuator_map_out, s.actuator_map->map.toJson());
  }
  if (!a.out.empty()) {
    if (!s.vehicle_valid)
      detail::throwInvalid("the estimates do not make a valid vehicle (see the report); ", a.out, " not written");
    quad::saveVehicleParams(s.vehicle, a.out);
    if (!a.json) std::cout << "identified vehicle written to " << a.out << "\n";
  }
}

}  // namespace

void addIdentifyCommand(CLI::App& app) {
  auto args = std::make_shared<IdentifyArgs>();
  CLI::App* sub = app.add_subcommand(
      "identify",
      "Identify k2, kappa (= k1/k2) and other vehicle constants from logs (docs/identification.md)");
  sub->add_option("LOG", args->logs, "log files: liedyn's CSV (docs/log-format.md), or any CSV/ULog with --map")
      ->required();
  sub->add_option("--map", args->map, "column map (JSON) for foreign logs (docs/identification.md)");
  sub->add_option("--vehicle", args->vehicle,
                  "preset (seed-generic, crazyflie2, hummingbird, iris) or parameter file: the known constants and "
                  "the initial guess")
      ->required();
  sub->add_option("--method", args->method, "static | equation-error | output-error")->capture_default_str();
  std::string names;
  for (const std::string& n : ident::parameterNames()) names += (names.empty() ? "" : ", ") + n;
  sub->add_option("--free", args->free,
                  "comma-separated, of: " + names +
                      " (accel_bias: equation error; gyro_bias: output error; motor_tau: either on commands through "
                      "the map's actuator_map; actuator_c0, actuator_c1, ...: equation error on commands)")
      ->capture_default_str();
  sub->add_flag("--motor-lag", args->motor_lag,
                "equation error on commands: rotor speed = first-order lag of the map's output, tau = the "
                "vehicle's motor_time_constant (or free: --free ...,motor_tau)");
  sub->add_flag("--mass-per-log", args->mass_per_log, "with mass free: one mass per log");
  sub->add_option("--integrator", args->integrator, "output error: lie-euler | rkmk4 | cf4")->capture_default_str();
  sub->add_option("--window", args->window, "output error: window length [s]")->capture_default_str();
  sub->add_option("--covariance", args->covariance,
                  "output error: model (the information's inverse, noise levels inflated for their "
                  "correlation) | window-sandwich (cluster-robust over the windows; docs/identification.md)")
      ->capture_default_str();
  sub->add_option("--sg-half-window", args->sg_half_window,
                  "equation error: Savitzky-Golay half window m (2m+1 samples)")
      ->capture_default_str();
  sub->add_option("--sg-order", args->sg_order, "equation error: Savitzky-Golay degree")->capture_default_str();
  sub->add_option("--loss", args->loss, "none | huber | cauchy")->capture_default_str();
  sub->add_option("--rotor-noise", args->rotor_noise,
                  "equation error: the rotor-speed telemetry's relative noise (e.g. 0.002), corrected for "
                  "(errors in variables; docs/identification.md)")
      ->capture_default_str();
  sub->add_option("--torque-rows", args->torque_rows,
                  "equation error: torque residuals in angular acceleration, or in rotor units (the reverse "
                  "regression, robust to rotor-speed noise; docs/identification.md)")
      ->capture_default_str();
  sub->add_option("--command-hold", args->command_hold,
                  "output error on commands: between samples the command is interpolated (linear) or held "
                  "(zero: a flight controller's output updated at the log's rate)")
      ->capture_default_str();
  sub->add_option("--from", args->from, "use the samples from this time on [s, the log's time after reading]");
  sub->add_option("--to", args->to, "use the samples up to this time [s]");
  sub->add_flag("--json", args->json, "print the report as JSON");
  sub->add_option("--out", args->out, "write the identified vehicle to this parameter file (atomic)");
  sub->add_option("--actuator-map-out", args->actuator_map_out,
                  "static method: write the fitted actuator map (actuator_map.hpp's JSON) to this file");
  sub->callback([args] {
    try {
      run(*args);
    } catch (const std::exception& e) {
      std::cerr << "liedyn identify: " << e.what() << "\n";
      throw CLI::RuntimeError(1);
    }
  });
}

}  // namespace liedyn::cli
