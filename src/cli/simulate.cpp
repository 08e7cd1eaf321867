// src/cli/simulate.cpp — `liedyn simulate`: fly a named scenario with a vehicle
// (preset or parameter file) and an integrator by name, write the flight log
// (docs/log-format.md) atomically, print a one-line summary (docs/cli.md).
// With --schedule FILE instead of --scenario it flies a rotor-speed schedule
// (liedyn design's output, design/schedule.hpp) open loop from rest at the
// origin, restarting the integrator at every knot.
//
// Over lists (issue 11): --seeds LIST and --vehicles LIST fly the members
// vehicles x seeds (vehicle-major) through liedyn::runEnsemble on --threads
// threads. Member (v, s) is exactly the single flight `--vehicle v --seed s`
// (the listed seed, not runEnsemble's taskSeed), written to --out with
// {vehicle} and {seed} expanded; its summary is printed in member order once
// all have flown, so the output does not depend on the thread count.
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "errors.hpp"
#include "liedyn/compare/flight.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/design/schedule.hpp"
#include "liedyn/ensemble.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/sensors.hpp"

namespace liedyn::cli {
namespace {

/// The most members one command flies: a guard against a typo such as
/// --seeds 1-1000000000, which would otherwise try to write a billion logs.
/// A log is about 430 bytes a row (measured: 0.5 s of the circle at 100 Hz
/// with realistic noise, 51 rows, 22 kB), so 10 s flights at this bound are
/// already 40 GB of logs.
constexpr std::size_t kMaxMembers = 100000;

struct SimulateOptions {
  std::string vehicle, vehicles, scenario, schedule, integrator = "rkmk4", noise = "none", wind, out, seeds;
  double dt = 1e-3, duration = 0.0, log_rate = 100.0, tol = 1e-9;
  std::uint64_t seed = 1;
  int threads = 0;
  bool json = false;
  // which of these were on the command line (--seeds '' is an empty list, not no list)
  bool seed_given = false, seeds_given = false, vehicles_given = false;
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

/// The comma-separated items of `list` (value of `option`); an empty item
/// ("a,,b", a trailing comma) or an empty list is an error.
std::vector<std::string> listItems(const std::string& option, const std::string& list) {
  std::vector<std::string> items;
  std::string item;
  std::stringstream in(list);
  while (std::getline(in, item, ',')) items.push_back(item);
  if (list.empty() || list.back() == ',') items.emplace_back();
  for (const std::string& s : items) {
    if (s.empty()) {
      detail::throwInvalid(option, " '", list, "': an empty item (the list is comma-separated, no spaces)");
    }
  }
  return items;
}

/// A seed: decimal digits only, within 64 bits.
std::uint64_t parseSeed(const std::string& list, const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) {
    detail::throwInvalid("--seeds '", list, "': '", text, "' is not a seed (a whole number from 0 to 2^64 - 1)");
  }
  return v;
}

/// --seeds "1-100", "3,5,9", "1-10,20": seeds and inclusive ascending ranges,
/// in the order listed; a descending range, a seed listed twice or more than
/// kMaxMembers seeds is an error.
std::vector<std::uint64_t> parseSeedList(const std::string& list) {
  std::vector<std::uint64_t> seeds;
  std::set<std::uint64_t> seen;
  for (const std::string& item : listItems("--seeds", list)) {
    const std::size_t dash = item.find('-');
    const std::uint64_t first = parseSeed(list, item.substr(0, dash));
    const std::uint64_t last = dash == std::string::npos ? first : parseSeed(list, item.substr(dash + 1));
    if (last < first) {
      detail::throwInvalid("--seeds '", list, "': the range '", item, "' is empty (ranges ascend: ", last, "-",
                           first, ")");
    }
    if (last - first >= kMaxMembers - seeds.size()) {
      detail::throwInvalid("--seeds '", list, "': more than ", kMaxMembers, " seeds");
    }
    for (std::uint64_t s = first;; ++s) {
      if (!seen.insert(s).second) detail::throwInvalid("--seeds '", list, "': seed ", s, " is listed twice");
      seeds.push_back(s);
      if (s == last) break;  // not s <= last: last may be 2^64 - 1
    }
  }
  return seeds;
}

/// {vehicle} of a member: the preset's name, or the parameter file's stem,
/// with every character other than [A-Za-z0-9._-] replaced by '_'.
std::string vehicleTag(const std::string& name_or_path) {
  std::string tag = name_or_path;
  bool preset = false;
  for (const quad::VehiclePresetInfo& p : quad::vehiclePresets()) preset = preset || p.name == name_or_path;
  if (!preset) tag = std::filesystem::path(name_or_path).stem().string();
  for (char& c : tag) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                      c == '_' || c == '-';
    if (!safe) c = '_';
  }
  return tag.empty() ? "_" : tag;
}

/// The placeholders of an --out pattern.
constexpr std::string_view kSeedKey = "{seed}", kVehicleKey = "{vehicle}";

/// --out with {seed} and {vehicle} replaced; any other "{word}" is an error.
std::string expandOut(const std::string& pattern, std::uint64_t seed, const std::string& tag) {
  std::string out;
  for (std::size_t i = 0; i < pattern.size();) {
    const std::string_view rest = std::string_view(pattern).substr(i);
    if (rest.starts_with(kSeedKey)) {
      out += std::to_string(seed);
      i += kSeedKey.size();
    } else if (rest.starts_with(kVehicleKey)) {
      out += tag;
      i += kVehicleKey.size();
    } else if (const std::size_t close = rest.find('}'); rest[0] == '{' && close != std::string_view::npos &&
               rest.substr(1, close - 1).find_first_not_of("abcdefghijklmnopqrstuvwxyz_") == std::string_view::npos) {
      detail::throwInvalid("--out '", pattern, "': unknown placeholder '", rest.substr(0, close + 1),
                           "' (the placeholders are {seed} and {vehicle})");
    } else {
      out += pattern[i++];
    }
  }
  return out;
}

/// One flight of the command: a vehicle of the list, a seed, its log's path.
struct Member {
  std::size_t vehicle;  ///< index into the vehicle list
  std::uint64_t seed;
  std::string out;
};

/// The members vehicles x seeds (vehicle-major) with their expanded paths,
/// checked: with several seeds (vehicles) the pattern must hold {seed}
/// ({vehicle}), the paths must be distinct, each must pass checkOutputFile.
std::vector<Member> makeMembers(const std::string& pattern, const std::vector<std::string>& vehicles,
                                const std::vector<std::uint64_t>& seeds) {
  if (vehicles.size() * seeds.size() > kMaxMembers) {
    detail::throwInvalid(vehicles.size(), " vehicles x ", seeds.size(), " seeds: more than ", kMaxMembers, " members");
  }
  const auto need = [&](std::string_view key, std::size_t count, const char* what) {
    if (count > 1 && pattern.find(key) == std::string::npos) {
      detail::throwInvalid("--out '", pattern, "': ", count, " ", what, " write ", count,
                           " logs, so the path must contain ", key, " (e.g. logs/flight_{vehicle}_{seed}.csv)");
    }
  };
  expandOut(pattern, 0, "");  // an unknown placeholder first: it may be a misspelt {seed}
  need(kSeedKey, seeds.size(), "seeds");
  need(kVehicleKey, vehicles.size(), "vehicles");
  std::vector<Member> members;
  std::map<std::string, std::size_t> by_path;  // canonical path -> member
  for (std::size_t v = 0; v < vehicles.size(); ++v) {
    const std::string tag = vehicleTag(vehicles[v]);
    for (const std::uint64_t seed : seeds) {
      Member m{v, seed, expandOut(pattern, seed, tag)};
      // The same file by another spelling too: through a symbolic link to a
      // directory, '..', or './' (weakly_canonical resolves what exists); a
      // path it cannot resolve is compared as written, normalised.
      std::error_code ec;
      const std::filesystem::path canonical = std::filesystem::weakly_canonical(m.out, ec);
      const std::string normal =
          ec ? std::filesystem::path(m.out).lexically_normal().string() : canonical.string();
      const auto [it, fresh] = by_path.emplace(normal, members.size());
      if (!fresh) {
        const Member& other = members[it->second];
        detail::throwInvalid("--out '", pattern, "': vehicle ", vehicles[other.vehicle], " seed ", other.seed,
                             " and vehicle ", vehicles[v], " seed ", seed, " would both write '", m.out, "'");
      }
      checkOutputFile("--out", m.out);
      members.push_back(std::move(m));
    }
  }
  return members;
}

/// A member's outcome: its summary once its log is written, or its error.
struct MemberResult {
  std::exception_ptr error;
  compare::FlightSummary summary;
};

/// Everything checked and built before the first flight, shared read-only by the members.
struct Plan {
  compare::FlightOptions fo;
  std::vector<std::string> vehicle_names;   ///< as listed
  std::vector<quad::VehicleParams> params;  ///< loaded, one per vehicle
  std::optional<design::RotorSchedule> schedule;
  std::string what;  ///< the scenario, or "schedule FILE"
  quad::SensorModel sensors;  ///< --noise, read once (its seed is each member's)
};

/// One member's flight, as the single-flight command flies it: the scenario
/// (or the schedule open loop from rest at the origin, the start state
/// `liedyn design` designs from), the wind and noise seeded by `seed`, the
/// log written atomically to `out`.
compare::FlightSummary flyMember(const SimulateOptions& o, const Plan& plan, const quad::VehicleParams& params,
                                 std::uint64_t seed, const std::string& out) {
  quad::FlightLog log;
  if (plan.schedule) {
    quad::QuadState<double> y0;  // at rest at the origin, level
    y0.X = SO3xR3d::identity();
    y0.x.setZero();
    log = design::simulateSchedule(params, *plan.schedule, y0, plan.fo.h, o.integrator, 1.0 / o.log_rate,
                                   plan.fo.method.adaptive).log;
    log.scenario = "schedule " + o.schedule;
  } else {
    compare::FlightOptions fo = plan.fo;
    fo.wind = parseWind(o.wind, seed);
    log = compare::fly(quad::buildScenario(o.scenario, params), params, fo);
  }
  if (!compare::isNoNoise(o.noise)) {
    quad::SensorModel model = plan.sensors;
    model.seed = seed;
    quad::measureInPlace(log, model);
    log.scenario += " (measured: noise " + o.noise + ", seed " + std::to_string(seed) + ")";
  }
  log.writeCsvFile(out);
  return compare::summarize(log);
}

nlohmann::json summaryJson(const SimulateOptions& o, const Plan& plan, const quad::VehicleParams& params,
                           const Member& m, const compare::FlightSummary& s) {
  const quad::LogRow& f = s.final_row;
  const bool drag = params.linear_drag.squaredNorm() > 0.0;
  return {{"out", m.out}, {"vehicle", params.name}, {"scenario", plan.what}, {"integrator", o.integrator},
          {"dt", o.dt}, {"duration", s.duration}, {"rows", s.rows}, {"rms_tracking_error", s.rms_tracking_error},
          {"saturated_time", s.saturated_time},
          {"final", {{"t", f.t}, {"s_E", {f.s_E.x(), f.s_E.y(), f.s_E.z()}}, {"v_E", {f.v_E.x(), f.v_E.y(), f.v_E.z()}},
                     {"q_EB", {f.q_EB.w(), f.q_EB.x(), f.q_EB.y(), f.q_EB.z()}},
                     {"omega_B", {f.omega_B.x(), f.omega_B.y(), f.omega_B.z()}}}},
          {"noise", o.noise}, {"seed", m.seed}, {"wind_acts", o.wind.empty() || drag}};
}

std::string summaryLine(const SimulateOptions& o, const Plan& plan, const quad::VehicleParams& params,
                        const Member& m, const compare::FlightSummary& s) {
  const quad::LogRow& f = s.final_row;
  const char* format =
      "%s, %s, %s h = %g s, %.3g s, %zu rows -> %s: RMS tracking error %.3g mm, saturated %.3g s, final s = "
      "(%.3f, %.3f, %.3f) m, v = (%.3f, %.3f, %.3f) m/s, |omega| = %.3g rad/s\n";
  const auto print = [&](char* buffer, std::size_t size) {
    return std::snprintf(buffer, size, format, plan.what.c_str(), params.name.c_str(), o.integrator.c_str(), o.dt,
                         s.duration, s.rows, m.out.c_str(), 1e3 * s.rms_tracking_error, s.saturated_time, f.s_E.x(),
                         f.s_E.y(), f.s_E.z(), f.v_E.x(), f.v_E.y(), f.v_E.z(), f.omega_B.norm());
  };
  std::string line(static_cast<std::size_t>(print(nullptr, 0)), '\0');
  print(line.data(), line.size() + 1);
  return line;
}

/// The report, in member order once all have flown (so it does not depend on
/// the thread count): a summary line (or JSON object) per member whose log
/// was written; the failed members named in the error, after the others.
void report(const SimulateOptions& o, const Plan& plan, const std::vector<Member>& members,
            const std::vector<MemberResult>& results, bool listed) {
  if (!listed && results.front().error) {
    std::rethrow_exception(results.front().error);  // as the single flight always did
  }
  nlohmann::json array = nlohmann::json::array();
  std::string failures;
  std::size_t failed = 0;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Member& m = members[i];
    const quad::VehicleParams& params = plan.params[m.vehicle];
    if (results[i].error) {
      std::string why;
      try {
        std::rethrow_exception(results[i].error);
      } catch (const std::exception& e) {
        why = e.what();
      } catch (...) {
        why = "an unknown error";
      }
      ++failed;
      failures += "\n  vehicle " + plan.vehicle_names[m.vehicle] + " seed " + std::to_string(m.seed) + ": " + why;
      // The log was not written (writers are atomic); a file from an earlier
      // run at its path is left as it was, and said so, not passed off as this run's.
      std::error_code ec;
      if (!m.out.empty() && std::filesystem::exists(m.out, ec))
        failures += " (" + m.out + " is an older file, left unchanged)";
      if (o.json) {
        array.push_back({{"vehicle", params.name}, {"seed", m.seed}, {"scenario", plan.what}, {"error", why}});
      }
    } else if (o.json && listed) {
      array.push_back(summaryJson(o, plan, params, m, results[i].summary));
    } else if (o.json) {
      std::cout << summaryJson(o, plan, params, m, results[i].summary).dump(2) << '\n';
    } else {
      std::fputs(summaryLine(o, plan, params, m, results[i].summary).c_str(), stdout);
    }
  }
  if (listed && o.json) std::cout << array.dump(2) << '\n';
  std::fflush(stdout);
  for (const quad::VehicleParams& params : plan.params) {
    if (!o.wind.empty() && params.linear_drag.squaredNorm() == 0.0) {
      std::cerr << "liedyn simulate: note: " << params.name
                << " has no linear drag, so the wind does nothing (it acts through the drag, wind.hpp)\n";
    }
  }
  if (failed > 0) {
    throw std::runtime_error(std::to_string(failed) + " of " + std::to_string(members.size()) +
                             " flights failed (their logs were not written):" + failures);
  }
}

void run(const SimulateOptions& o) {
  // everything is checked before the first flight
  Plan plan;
  compare::FlightOptions& fo = plan.fo;
  fo.integrator = o.integrator;
  fo.h = o.dt;
  fo.duration = o.duration;
  fo.log_rate = o.log_rate;
  fo.method.adaptive.atol = fo.method.adaptive.rtol = o.tol;
  compare::validate(fo);
  if (o.scenario.empty() == o.schedule.empty()) detail::throwInvalid("give exactly one of --scenario and --schedule");
  if (!o.scenario.empty()) quad::scenarioInfo(o.scenario);  // an unknown name lists the valid ones, before the vehicle is read
  if (o.vehicle.empty() == !o.vehicles_given) detail::throwInvalid("give exactly one of --vehicle and --vehicles");
  if (o.seed_given && o.seeds_given) {
    detail::throwInvalid("--seed ", o.seed, " and --seeds '", o.seeds, "': give one of them (--seeds N is --seed N)");
  }
  const bool listed = o.vehicles_given || o.seeds_given;  // the list form: a JSON array, per-member errors
  const std::vector<std::uint64_t> seeds =
      o.seeds_given ? parseSeedList(o.seeds) : std::vector<std::uint64_t>{o.seed};
  plan.vehicle_names =
      o.vehicles_given ? listItems("--vehicles", o.vehicles) : std::vector<std::string>{o.vehicle};
  for (std::size_t i = 0; i < plan.vehicle_names.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (plan.vehicle_names[j] == plan.vehicle_names[i]) {
        detail::throwInvalid("--vehicles '", o.vehicles, "': '", plan.vehicle_names[i], "' is listed twice");
      }
    }
  }
  const EnsembleOptions ensemble{.threads = o.threads};
  ensembleThreads(ensemble);  // --threads < 0 is an error
  for (const std::string& v : plan.vehicle_names) plan.params.push_back(quad::vehicleByNameOrFile(v));
  plan.sensors = compare::sensorModelFromSpec(o.noise, seeds.front());  // a bad --noise spec or file, before any flight
  if (!o.schedule.empty()) {
    if (o.duration > 0.0) detail::throwInvalid("--duration: a --schedule's last knot sets the flight time");
    if (!o.wind.empty()) detail::throwInvalid("--wind: not available with --schedule (open loop, no drag model)");
    plan.schedule = design::loadSchedule(o.schedule);
    plan.what = "schedule " + o.schedule;
  } else {
    for (const quad::VehicleParams& p : plan.params) quad::buildScenario(o.scenario, p);  // a pattern it cannot fly
    parseWind(o.wind, seeds.front());
    plan.what = o.scenario;
  }
  const std::vector<Member> members = makeMembers(o.out, plan.vehicle_names, seeds);

  // the flights: member i's own seed is the listed one, not runEnsemble's taskSeed
  const std::vector<MemberResult> results = runEnsemble(
      members.size(),
      [&](std::size_t i, std::uint64_t) {
        const Member& m = members[i];
        MemberResult r;
        try {
          r.summary = flyMember(o, plan, plan.params[m.vehicle], m.seed, m.out);
        } catch (...) {
          r.error = std::current_exception();
        }
        return r;
      },
      ensemble);

  report(o, plan, members, results, listed);
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate", "Fly a scenario and write its flight log (docs/log-format.md)");
  sub->add_option("--vehicle", o->vehicle, "Preset (liedyn list vehicles) or JSON parameter file");
  CLI::Option* vehicles = sub->add_option("--vehicles", o->vehicles,
                  "Comma-separated presets or parameter files: one flight per vehicle and seed ({vehicle} in --out)");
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
  CLI::Option* seed =
      sub->add_option("--seed", o->seed, "Seed of the sensor noise and the wind gusts")->capture_default_str();
  CLI::Option* seeds =
      sub->add_option("--seeds", o->seeds, "Seeds, e.g. 1-100 or 1-10,20: one flight per seed ({seed} in --out)");
  sub->add_option("--threads", o->threads, "Flights in parallel over --seeds/--vehicles (0: all cores, 1: in order)")
      ->capture_default_str();
  sub->add_option("--wind", o->wind, "Wind MX,MY,MZ[,GUST_RMS] in E [m/s] (acts through the vehicle's drag)");
  sub->add_option("--out", o->out, "The flight log to write (CSV); with lists a pattern with {seed}, {vehicle}")
      ->required();
  sub->add_flag("--json", o->json, "Print the summary as JSON (an array over --seeds/--vehicles)");
  sub->callback([o, seed, seeds, vehicles] {
    o->seed_given = seed->count() > 0;
    o->seeds_given = seeds->count() > 0;
    o->vehicles_given = vehicles->count() > 0;
    guarded("simulate", [&] { run(*o); });
  });
}

}  // namespace liedyn::cli
