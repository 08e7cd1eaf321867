// src/cli/design.cpp — `liedyn design`: rotor-speed schedules for a target
// by direct multiple shooting (liedyn/design/design.hpp,
// docs/open-loop-design.md). Contract: commands.hpp.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "errors.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/design/design.hpp"
#include "liedyn/integrate/method_info.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/params_io.hpp"

namespace liedyn::cli {

namespace {

struct DesignArgs {
  std::string vehicle = "hummingbird";
  double duration = 0.0;
  std::string to;
  std::vector<std::string> via;
  std::vector<std::string> path;
  int path_samples = 0;
  double path_weight = 1.0, path_tolerance = 0.0;
  std::string interpolation = "linear";
  int knots = 20;
  std::string integrator = "rkmk4";
  double step = 0.01;
  double max_rotor_speed = 0.0;
  int max_iterations = 100;
  std::string guess = "hover";
  std::string out;
  std::string log;
  double log_dt = 0.01;
  std::string log_integrator;
  bool json = false;
  bool quiet = false;
  bool verbose = false;
  double defect_weight = 1.0, effort_weight = 1e-2, smoothness_weight = 1e-2, polish_factor = 1e-2;
  bool nonmonotonic = false;
  int polish_iterations = 30;
  double position_tolerance = 1e-3, attitude_tolerance = 1e-3, rest_tolerance = 1e-3;
};

/// A waypoint time within this fraction of T of its knot counts as on it
/// (the knots are T k / N in double; 1e-9 T is far below any step).
constexpr double kKnotTimeSlack = 1e-9;

[[noreturn]] void fail(const std::string& message) {
  std::cerr << "liedyn design: " << message << "\n";
  throw CLI::RuntimeError(1);
}

std::vector<double> numbers(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double d = 0.0;
    try {
      d = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
    if (item.empty() || used != item.size() || !std::isfinite(d)) {
      fail(what + ": '" + item + "' is not a finite number (in \"" + text + "\")");
    }
    v.push_back(d);
  }
  return v;
}

/// "x,y,z" (level, yaw 0 — or, for a waypoint, the position alone),
/// "x,y,z,yaw" (yaw in rad, level) or "x,y,z,qw,qx,qy,qz" (any attitude,
/// normalised).
design::StateTarget targetOf(const std::string& text, const std::string& what, bool position_alone = false) {
  const std::vector<double> v = numbers(text, what);
  if (v.size() != 3 && v.size() != 4 && v.size() != 7) {
    fail(what + " \"" + text + "\": give x,y,z or x,y,z,yaw (rad) or x,y,z,qw,qx,qy,qz (" +
         std::to_string(v.size()) + " numbers given)");
  }
  design::StateTarget t;
  t.position = Eigen::Vector3d(v[0], v[1], v[2]);
  if (v.size() == 7) {
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (!(q.norm() > 1e-9)) fail(what + " \"" + text + "\": the quaternion is zero");
    t.attitude = SO3d::fromQuaternionNormalizing(q);
  } else if (v.size() == 4 || !position_alone) {
    t.attitude = SO3d::exp(Eigen::Vector3d(0, 0, v.size() == 4 ? v[3] : 0.0));
  }
  return t;
}

void printReport(std::ostream& os, const design::DesignReport& r, const design::DesignProblem& p,
                 const design::DesignOptions& o, bool json) {
  const auto& s = r.final_state.X.translation();
  if (json) {
    nlohmann::ordered_json j;
    j["reachable"] = r.reachable;
    j["limiting"] = r.limiting;
    j["vehicle"] = p.vehicle.name;
    j["duration"] = p.duration;
    j["intervals"] = o.intervals;
    j["integrator"] = o.integrator;
    j["step"] = o.step;
    j["position_miss"] = r.position_miss;
    j["attitude_miss"] = r.attitude_miss;
    j["velocity_miss"] = r.velocity_miss;
    j["angular_velocity_miss"] = r.angular_velocity_miss;
    j["waypoint_miss"] = r.waypoint_miss;
    j["waypoint_attitude_miss"] = r.waypoint_attitude_miss;
    j["waypoint_velocity_miss"] = r.waypoint_velocity_miss;
    j["waypoint_knot_times"] = r.waypoint_knot_times;
    j["interpolation"] = design::toString(o.interpolation);
    j["path_points"] = p.path.size();
    j["path_miss"] = r.path_miss;
    j["path_rms"] = r.path_rms;
    j["max_defect"] = r.max_defect;
    j["effort"] = r.effort;
    j["peak_speed"] = r.peak_speed;
    j["knots_at_upper"] = r.knots_at_upper;
    j["knots_at_lower"] = r.knots_at_lower;
    j["iterations"] = r.iterations;
    j["termination"] = r.termination;
    j["solve_seconds"] = r.solve_seconds;
    j["final_position"] = {s.x(), s.y(), s.z()};
    os << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return;
  }
  os << (r.reachable ? "reached" : "NOT REACHED") << ": " << p.vehicle.name << ", T = " << p.duration << " s, "
     << o.intervals << " knot intervals (" << design::toString(o.interpolation) << "), " << o.integrator
     << " h = " << o.step << " s\n"
     << "  open-loop miss: position " << r.position_miss << " m, attitude " << r.attitude_miss << " rad, velocity "
     << r.velocity_miss << " m/s, rate " << r.angular_velocity_miss << " rad/s, waypoints " << r.waypoint_miss
     << " m / " << r.waypoint_attitude_miss << " rad / " << r.waypoint_velocity_miss << " (velocity, rate)";
  if (!p.path.empty()) os << ", path (" << p.path.size() << " points) max " << r.path_miss << " m, rms " << r.path_rms << " m";
  os << "\n"
     << "  effort " << r.effort << " rad^2/s, peak rotor speed " << r.peak_speed << " rad/s, knot speeds at the bounds "
     << r.knots_at_upper << " upper / " << r.knots_at_lower << " lower\n"
     << "  " << r.iterations << " iterations in " << r.solve_seconds << " s, " << r.termination << "\n";
  for (std::size_t i = 0; i < r.waypoint_knot_times.size() && i < p.waypoints.size(); ++i) {
    // a waypoint acts at the nearest knot: say so when that is not its time
    if (std::abs(r.waypoint_knot_times[i] - p.waypoints[i].time) > kKnotTimeSlack * p.duration) {
      os << "  note: --via " << i + 1 << " at t = " << p.waypoints[i].time << " s was applied at the nearest knot, t = "
         << r.waypoint_knot_times[i] << " s (choose --knots so that it falls on a knot)\n";
    }
  }
  if (!r.reachable) os << "  limiting: " << r.limiting << "\n";
}

void run(const DesignArgs& a) {
  design::DesignProblem p;
  design::DesignOptions o;
  try {
    p.vehicle = quad::vehicleByNameOrFile(a.vehicle);  // a preset, or a parameter file
  } catch (const InvalidArgument& e) {
    fail(e.what());
  }
  p.duration = a.duration;
  p.target = targetOf(a.to, "--to");
  p.target.velocity = Eigen::Vector3d::Zero();
  p.target.angular_velocity = Eigen::Vector3d::Zero();
  for (const std::string& v : a.via) {
    const std::size_t colon = v.find(':');
    if (colon == std::string::npos) fail("--via \"" + v + "\": give TIME:x,y,z[,yaw|qw,qx,qy,qz]");
    const std::vector<double> t = numbers(v.substr(0, colon), "--via time");
    if (t.size() != 1) fail("--via \"" + v + "\": one time before ':'");
    design::Waypoint w;
    w.time = t[0];
    const std::string rest = v.substr(colon + 1);
    if (rest.rfind("q=", 0) == 0) {  // "TIME:q=qw,qx,qy,qz": the attitude alone
      const std::vector<double> q = numbers(rest.substr(2), "--via attitude");
      if (q.size() != 4) fail("--via \"" + v + "\": q= takes qw,qx,qy,qz");
      const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      if (!(quat.norm() > 1e-9)) fail("--via \"" + v + "\": the quaternion is zero");
      w.target.attitude = SO3d::fromQuaternionNormalizing(quat);
    } else {
      w.target = targetOf(rest, "--via", true);
    }
    p.waypoints.push_back(w);
  }
  // --path "TIME:x,y,z" (repeatable): timed positions; with --path-samples K
  // they are the corners of a piecewise-linear path sampled K times per segment
  std::vector<design::PathPoint> path;
  for (const std::string& v : a.path) {
    const std::size_t colon = v.find(':');
    if (colon == std::string::npos) fail("--path \"" + v + "\": give TIME:x,y,z");
    const std::vector<double> t = numbers(v.substr(0, colon), "--path time");
    const std::vector<double> x = numbers(v.substr(colon + 1), "--path position");
    if (t.size() != 1 || x.size() != 3) fail("--path \"" + v + "\": give TIME:x,y,z (one time, three coordinates)");
    path.push_back({t[0], Eigen::Vector3d(x[0], x[1], x[2])});
  }
  if (a.path_samples < 0) fail("--path-samples " + std::to_string(a.path_samples) + ": 0 (the points themselves) or more");
  try {
    if (a.path_samples > 0) {
      // the corners: the start, the given points, the target
      std::vector<design::PathPoint> corners{{0.0, p.start.X.translation()}};
      corners.insert(corners.end(), path.begin(), path.end());
      corners.push_back({p.duration, *p.target.position});
      path = design::samplePath(corners, a.path_samples);
      std::vector<design::PathPoint> with_corners;
      for (std::size_t i = 1; i + 1 < corners.size(); ++i) with_corners.push_back(corners[i]);
      path.insert(path.end(), with_corners.begin(), with_corners.end());
    }
  } catch (const InvalidArgument& e) {
    fail(std::string("--path: ") + e.what());
  }
  try {
    o.interpolation = design::interpolationFromString(a.interpolation);
  } catch (const InvalidArgument& e) {
    fail(std::string("--interpolation: ") + e.what());
  }
  p.path = path;
  p.path_weight = a.path_weight;
  o.path_tolerance = a.path_tolerance;
  p.max_speed = a.max_rotor_speed;
  o.intervals = a.knots;
  o.integrator = a.integrator;
  o.step = a.step;
  o.max_iterations = a.max_iterations;
  o.verbose = a.verbose;
  o.defect_weight = a.defect_weight;
  o.effort_weight = a.effort_weight;
  o.smoothness_weight = a.smoothness_weight;
  o.polish_factor = a.polish_factor;
  o.nonmonotonic_steps = a.nonmonotonic;
  o.polish_iterations = a.polish_iterations;
  o.position_tolerance = a.position_tolerance;
  o.attitude_tolerance = a.attitude_tolerance;
  o.velocity_tolerance = a.rest_tolerance;
  if (a.guess == "hover") {
    o.initial_guess = design::InitialGuess::kHover;
  } else if (a.guess == "linear") {
    o.initial_guess = design::InitialGuess::kLinear;
  } else {
    fail("--guess '" + a.guess + "': hover or linear");
  }
  // the outputs and the log's integrator are checked before the solve
  try {
    if (!a.out.empty()) checkOutputFile("--out", a.out);
    if (!a.log.empty()) checkOutputFile("--log", a.log);
    if (!a.log_integrator.empty()) (void)methodInfo(a.log_integrator);  // an unknown name lists the valid ones
  } catch (const InvalidArgument& e) {
    fail(e.what());
  }
  if (!a.quiet && ::isatty(STDERR_FILENO)) {
    o.progress = [](int iteration, double cost) {
      std::fprintf(stderr, "\r  iteration %4d  cost %.6e", iteration, cost);
      std::fflush(stderr);
    };
  }
  design::DesignReport r;
  try {
    r = design::designSchedule(p, o);
  } catch (const InvalidArgument& e) {
    fail(e.what());
  } catch (const std::exception& e) {
    fail(std::string("the design failed: ") + e.what());
  }
  if (o.progress) std::fprintf(stderr, "\n");
  printReport(std::cout, r, p, o, a.json);
  if (!r.reachable) {
    fail("the target is not reachable within the limits: " + r.limiting +
         (a.out.empty() ? "" : "; no schedule written to " + a.out));
  }
  if (!a.out.empty()) {
    try {
      design::saveSchedule(r.schedule, a.out);
    } catch (const std::exception& e) {
      fail(e.what());
    }
    if (!a.json) std::cout << "  schedule written to " << a.out << "\n";
  }
  if (!a.log.empty()) {
    // the open-loop flight of the schedule, as `liedyn simulate --schedule` flies it
    const std::string method = a.log_integrator.empty() ? a.integrator : a.log_integrator;
    try {
      quad::VehicleParams fly = p.vehicle;
      if (a.max_rotor_speed > 0.0) fly.max_rotor_speed = a.max_rotor_speed;
      const design::ScheduleFlight f = design::simulateSchedule(fly, r.schedule, p.start, a.step, method, a.log_dt);
      f.log.writeCsvFile(a.log);
    } catch (const IntegrationError& e) {
      fail(std::string("the open-loop flight for --log failed: ") + e.what());
    } catch (const std::exception& e) {
      fail(e.what());
    }
    if (!a.json) std::cout << "  open-loop flight (" << method << ") written to " << a.log << "\n";
  }
}

}  // namespace

void addDesignCommand(CLI::App& app) {
  auto args = std::make_shared<DesignArgs>();
  CLI::App* sub = app.add_subcommand(
      "design",
      "Design rotor-speed schedules that take the vehicle from hover at the origin to a target at rest, by direct "
      "multiple shooting on the nonlinear model (docs/open-loop-design.md)");
  sub->add_option("--vehicle", args->vehicle, "preset (seed-generic, crazyflie2, hummingbird, iris) or parameter file")
      ->capture_default_str();
  sub->add_option("--duration", args->duration, "T [s]")->required();
  sub->add_option("--to", args->to, "target at T, at rest: \"x,y,z\", \"x,y,z,yaw\" (rad) or \"x,y,z,qw,qx,qy,qz\"")
      ->required();
  sub->add_option("--via", args->via, "waypoint \"TIME:x,y,z[,yaw|qw,qx,qy,qz]\" (repeatable; at the nearest knot; x,y,z alone: the position only; \"TIME:q=qw,qx,qy,qz\": the attitude only)");
  sub->add_option("--path", args->path,
                  "a point of the path to follow \"TIME:x,y,z\" (repeatable; a residual at that exact time)");
  sub->add_option("--path-samples", args->path_samples,
                  "with --path: the piecewise-linear path start -> the --path points -> the target, sampled this many "
                  "times per segment (0: the --path points alone)")
      ->capture_default_str();
  sub->add_option("--path-weight", args->path_weight, "weight of the path residuals [per m]")->capture_default_str();
  sub->add_option("--path-tolerance", args->path_tolerance,
                  "largest open-loop path miss accepted [m] (0: the path is a soft goal)")
      ->capture_default_str();
  sub->add_option("--knots", args->knots, "knot intervals N (linear: N + 1 knot speeds; bspline: N + 3 control points)")
      ->capture_default_str();
  sub->add_option("--interpolation", args->interpolation,
                  "schedule between the knots: linear or bspline (uniform cubic, twice continuously differentiable)")
      ->capture_default_str();
  sub->add_option("--integrator", args->integrator,
                  "Lie-group integrator of the design: lie-euler, rkmk4, cf4")
      ->capture_default_str();
  sub->add_option("--step", args->step, "integrator step [s]")->capture_default_str();
  sub->add_option("--max-rotor-speed", args->max_rotor_speed,
                  "rotor speed limit [rad/s] (default: the vehicle's max_rotor_speed)");
  sub->add_option("--max-iterations", args->max_iterations, "Ceres iterations")->capture_default_str();
  sub->add_option("--guess", args->guess, "initial rotor speeds: hover or linear (seed 000 eq 5.22)")
      ->capture_default_str();
  sub->add_option("--out", args->out, "write the schedule (JSON, liedyn/design/schedule.hpp) when reached");
  sub->add_option("--log", args->log, "write the schedule's open-loop flight as a flight log (CSV, docs/log-format.md)");
  sub->add_option("--log-dt", args->log_dt, "row spacing of --log [s]")->capture_default_str();
  sub->add_option("--log-integrator", args->log_integrator,
                  "any registry integrator for --log (default: the design's), e.g. euler-angles-rk4");
  sub->add_flag("--json", args->json, "print the report as JSON");
  sub->add_flag("--verbose", args->verbose, "Ceres' iteration table on stdout");
  sub->add_option("--defect-weight", args->defect_weight, "weight of the continuity defects")->capture_default_str();
  sub->add_option("--effort-weight", args->effort_weight, "weight of the effort term")->capture_default_str();
  sub->add_option("--smoothness-weight", args->smoothness_weight, "weight of the smoothness term")
      ->capture_default_str();
  sub->add_option("--polish-factor", args->polish_factor, "effort/smoothness weight factor of the polish phase (0: none)")
      ->capture_default_str();
  sub->add_option("--polish-iterations", args->polish_iterations, "iterations of the polish phase")
      ->capture_default_str();
  sub->add_option("--position-tolerance", args->position_tolerance, "open-loop position miss accepted [m]")
      ->capture_default_str();
  sub->add_option("--attitude-tolerance", args->attitude_tolerance, "open-loop attitude miss accepted [rad]")
      ->capture_default_str();
  sub->add_option("--rest-tolerance", args->rest_tolerance, "open-loop velocity [m/s] and rate [rad/s] miss accepted")
      ->capture_default_str();
  sub->add_flag("--nonmonotonic", args->nonmonotonic, "Ceres' nonmonotonic steps");
  sub->add_flag("--quiet", args->quiet, "no progress on the terminal");
  sub->callback([args] { run(*args); });
}

}  // namespace liedyn::cli
