// src/cli/list.cpp — `liedyn list [integrators|problems|scenarios|vehicles] [--json]`:
// the registries, one line each (docs/cli.md).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "errors.hpp"
#include "liedyn/compare/harness.hpp"
#include "liedyn/integrate/method_info.hpp"
#include "liedyn/quad/scenario_registry.hpp"

namespace liedyn::cli {
namespace {

struct ListOptions {
  std::string what = "integrators";
  bool json = false;
};

void printIntegrators(bool json) {
  nlohmann::json out = nlohmann::json::array();
  for (const MethodInfo& m : kMethods) {
    if (json) {
      out.push_back({{"name", m.name}, {"order", m.order}, {"kind", toString(m.kind)}, {"adaptive", m.adaptive},
                     {"symplectic", m.symplectic}, {"needs", m.needs}, {"description", m.description}});
    } else {
      std::printf("%-22s order %d  %-11s %-12s %s\n", std::string(m.name).c_str(), m.order, toString(m.kind),
                  m.adaptive ? "adaptive" : "fixed step", std::string(m.description).c_str());
    }
  }
  if (json) std::cout << out.dump(2) << '\n';
}

void printProblems(bool json) {
  nlohmann::json out = nlohmann::json::array();
  for (const compare::ProblemInfo& p : compare::problemInfos()) {
    if (json) {
      out.push_back({{"name", p.name}, {"final_time", p.final_time}, {"steps", p.steps},
                     {"conservative", p.conservative}, {"description", p.description}});
    } else {
      std::printf("%-16s T = %4g s  %-13s %s\n", std::string(p.name).c_str(), p.final_time,
                  p.conservative ? "conservative" : "driven", std::string(p.description).c_str());
    }
  }
  if (json) std::cout << out.dump(2) << '\n';
}

void printScenarios(bool json) {
  nlohmann::json out = nlohmann::json::array();
  for (const quad::ScenarioInfo& s : quad::scenarioInfos()) {
    const std::string duration = s.kind == quad::ScenarioKind::kOpenLoop ? "schedule" : [&] {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g s", s.default_duration);
      return std::string(buf);
    }();
    if (json) {
      nlohmann::json j = {{"name", s.name}, {"kind", toString(s.kind)}, {"controller", toString(s.controller)},
                          {"description", s.description}};
      if (s.kind == quad::ScenarioKind::kOpenLoop) {
        j["default_duration"] = nullptr;  // the schedule's length, which depends on the vehicle
      } else {
        j["default_duration"] = s.default_duration;
      }
      out.push_back(j);
    } else {
      std::printf("%-18s %-11s %-10s %-9s %s\n", std::string(s.name).c_str(), toString(s.kind),
                  toString(s.controller), duration.c_str(), std::string(s.description).c_str());
    }
  }
  if (json) std::cout << out.dump(2) << '\n';
}

void printVehicles(bool json) {
  nlohmann::json out = nlohmann::json::array();
  for (const quad::VehiclePresetInfo& v : quad::vehiclePresets()) {
    const quad::VehicleParams p = v.make();
    if (json) {
      out.push_back({{"name", v.name}, {"mass", p.mass}, {"inertia", {p.inertia.x(), p.inertia.y(), p.inertia.z()}},
                     {"k1", p.k1}, {"k2", p.k2}, {"max_rotor_speed", p.max_rotor_speed},
                     {"description", v.description}});
    } else {
      std::printf("%-13s m = %6.3f kg  %s\n", std::string(v.name).c_str(), p.mass, std::string(v.description).c_str());
    }
  }
  if (json) std::cout << out.dump(2) << '\n';
}

}  // namespace

void addListCommand(CLI::App& app) {
  auto opt = std::make_shared<ListOptions>();
  CLI::App* sub = app.add_subcommand("list", "List the integrators, comparison problems, scenarios or vehicle presets");
  sub->add_option("what", opt->what, "integrators (default), problems, scenarios or vehicles");
  sub->add_flag("--json", opt->json, "Print the table as JSON");
  sub->callback([opt] {
    if (opt->what == "integrators") {
      printIntegrators(opt->json);
    } else if (opt->what == "problems") {
      printProblems(opt->json);
    } else if (opt->what == "scenarios") {
      printScenarios(opt->json);
    } else if (opt->what == "vehicles") {
      printVehicles(opt->json);
    } else {
      fail("list", "unknown table '" + opt->what + "'; the tables are: integrators, problems, scenarios, vehicles");
    }
  });
}

}  // namespace liedyn::cli
