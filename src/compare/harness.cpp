// The comparison harness (compare/harness.hpp).
#include "liedyn/compare/harness.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/method_info.hpp"
#include "problem.hpp"

namespace liedyn::compare {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Step sizes: halvings, so that the log-log fit has evenly spaced points.
// The free body (T = 10) and the Dzhanibekov flip (T = 30) span the ranges
// of tests/integrate/convergence_test.cpp (0.2 .. 0.00125); the heavy top
// spins at ~8 rad/s, so its steps are a quarter as long (as in that suite);
// the quadcopter's attitude loop has a 20 rad/s bandwidth
// (GeometricGains::fromBandwidth), so its steps start at 0.02 s.
const std::vector<ProblemInfo> kProblems{
    {"free-rigid-body", "torque-free body, J = diag(2, 1, 2/3), Pi0 = (cos 1.1, 0, sin 1.1) (issue 3)", 10.0,
     {0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125}, 1e-3, 0.01, true},
    {"heavy-top", "heavy top, J = diag(1, 1, 0.4), m g chi = 4.905 e3, tilted 0.3 rad, Pi3 = 3", 2.0,
     {0.05, 0.025, 0.0125, 0.00625, 0.003125, 0.0015625}, 2.5e-4, 0.0025, true},
    {"dzhanibekov", "intermediate-axis flip, J = diag(1, 2, 3), Pi0 = (1e-3, 2, 1e-3)", 30.0,
     {0.2, 0.1, 0.05, 0.025, 0.0125, 0.00625, 0.003125}, 1e-3, 0.01, true},
    {"quadcopter", "Hummingbird on a 1 m circle at 0.5 rad/s, geometric SE(3) controller, started on it", 5.0,
     {0.02, 0.01, 0.005, 0.0025, 0.00125}, 1e-4, 0.002, false},
};

std::unique_ptr<internal::Problem> makeProblem(const ProblemInfo& info) {
  if (info.name == "free-rigid-body") return internal::makeFreeRigidBodyProblem(info);
  if (info.name == "heavy-top") return internal::makeHeavyTopProblem(info);
  if (info.name == "dzhanibekov") return internal::makeDzhanibekovProblem(info);
  return internal::makeQuadcopterProblem(info);
}

// The recommendation: the fastest run that reaches kTargetError; else the
// most accurate run.
Recommendation recommend(const std::string& problem, const std::vector<RunResult>& runs) {
  const RunResult* best = nullptr;
  for (const RunResult& r : runs) {
    if (r.problem != problem || r.status != "success" || !(r.error <= kTargetError)) continue;
    if (best == nullptr || r.wall_seconds < best->wall_seconds) best = &r;
  }
  Recommendation rec{problem, "", ""};
  if (best != nullptr) {
    rec.method = best->method;
    rec.reason = detail::message("lowest time to ", kTargetError, ": ", best->wall_seconds * 1e3, " ms at ",
                                 best->adaptive ? "tol = " : "h = ", best->adaptive ? best->tolerance : best->step,
                                 " (error ", best->error, ", ", best->rhs_evaluations, " evaluations)");
    return rec;
  }
  for (const RunResult& r : runs) {
    if (r.problem != problem || r.status != "success") continue;
    if (best == nullptr || r.error < best->error) best = &r;
  }
  if (best != nullptr) {
    rec.method = best->method;
    rec.reason = detail::message("no run reached ", kTargetError, "; smallest error ", best->error, " at ",
                                 best->adaptive ? "tol = " : "h = ", best->adaptive ? best->tolerance : best->step);
  } else {
    rec.reason = "no run succeeded";
  }
  return rec;
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

}  // namespace

// Build facts, set by CMake on this file (CMakeLists.txt, "liedyn::compare").
#ifndef LIEDYN_GIT_DESCRIBE
#define LIEDYN_GIT_DESCRIBE "unknown"
#endif
#ifndef LIEDYN_CXX_FLAGS
#define LIEDYN_CXX_FLAGS "unknown"
#endif
#ifndef LIEDYN_BUILD_TYPE
#define LIEDYN_BUILD_TYPE "unknown"
#endif
#ifndef LIEDYN_CXX_COMPILER
#define LIEDYN_CXX_COMPILER "unknown"
#endif

MachineInfo machineInfo(int threads) {
  MachineInfo m;
  m.cpu = cpuModel();
  m.cores = std::thread::hardware_concurrency();
  m.threads = threads;
  m.compiler = LIEDYN_CXX_COMPILER;
  m.flags = LIEDYN_CXX_FLAGS;
  m.build_type = LIEDYN_BUILD_TYPE;
  m.commit = LIEDYN_GIT_DESCRIBE;
  return m;
}

std::span<const ProblemInfo> problemInfos() { return kProblems; }

std::string problemNames() {
  std::string out;
  for (const ProblemInfo& p : kProblems) out += (out.empty() ? "" : ", ") + std::string(p.name);
  return out;
}

const ProblemInfo& problemInfo(std::string_view name) {
  for (const ProblemInfo& p : kProblems) {
    if (p.name == name) return p;
  }
  detail::throwInvalid("unknown problem '", name, "'; the problems are: ", problemNames(), " (or all)");
}

double logLogSlope(std::span<const double> x, std::span<const double> y) {
  if (x.size() < 2 || x.size() != y.size()) return kNaN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void CompareOptions::validate() const {
  for (const std::string& p : problems) problemInfo(p);
  for (const std::string& m : integrators) methodInfo(m);
  for (double h : steps) {
    if (!(h > 0.0) || !std::isfinite(h)) detail::throwInvalid("step ", h, " must be positive and finite");
  }
  for (double tol : tolerances) {
    if (!(tol > 0.0) || !std::isfinite(tol)) detail::throwInvalid("tolerance ", tol, " must be positive and finite");
  }
  if (!std::isfinite(duration) || duration < 0.0) {
    detail::throwInvalid("duration ", duration, " must be positive and finite (0: each problem's)");
  }
  if (long_steps < 0) detail::throwInvalid("long-steps ", long_steps, " must be >= 0");
  if (threads < 0) detail::throwInvalid("threads ", threads, " must be >= 0 (0: all cores)");
  if (repeats < 1) detail::throwInvalid("repeats ", repeats, " must be >= 1");
}

CompareResults runComparison(const CompareOptions& options) {
  options.validate();
  const auto start = std::chrono::steady_clock::now();
  CompareResults res;
  res.options = options;
  const int threads = options.threads > 0 ? options.threads
                                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  res.machine = machineInfo(threads);

  std::vector<std::string> problem_names = options.problems, methods = options.integrators;
  if (problem_names.empty()) {
    for (const ProblemInfo& p : kProblems) problem_names.emplace_back(p.name);
  }
  if (methods.empty()) {
    for (const MethodInfo& m : kMethods) methods.emplace_back(m.name);
  }
  std::vector<std::unique_ptr<internal::Problem>> problems;
  std::vector<double> final_times;
  for (const std::string& n : problem_names) {
    problems.push_back(makeProblem(problemInfo(n)));
    final_times.push_back(options.duration > 0.0 ? options.duration : problems.back()->info().final_time);
  }

  // The tasks, each writing its own slot: results independent of the order
  // in which threads run them.
  struct Task {
    std::size_t problem;
    std::string method;
    enum Kind { kWorkPrecision, kLongRun, kTrajectory } kind;
    double h, tol;
  };
  std::vector<Task> wp_tasks, long_tasks, traj_tasks;
  for (std::size_t p = 0; p < problems.size(); ++p) {
    const ProblemInfo& info = problems[p]->info();
    const std::vector<double>& hs = options.steps.empty() ? info.steps : options.steps;
    const std::vector<double>& tols = options.tolerances.empty() ? kDefaultTolerances : options.tolerances;
    for (const std::string& m : methods) {
      if (methodInfo(m).adaptive) {
        for (double tol : tols) wp_tasks.push_back({p, m, Task::kWorkPrecision, 0.0, tol});
      } else {
        for (double h : hs) wp_tasks.push_back({p, m, Task::kWorkPrecision, h, 0.0});
      }
      if (options.long_steps > 0) {
        long_tasks.push_back({p, m, Task::kLongRun, info.long_step, kLongRunTolerance});
      }
      if (problems[p]->hasTrajectory()) {
        // the trajectory at the middle default step (or the middle given one)
        traj_tasks.push_back({p, m, Task::kTrajectory, hs[hs.size() / 2], 0.0});
      }
    }
    if (problems[p]->hasTrajectory()) traj_tasks.push_back({p, "reference", Task::kTrajectory, 0.0, 0.0});
  }
  const std::size_t total = problems.size() + wp_tasks.size() + long_tasks.size() + traj_tasks.size();
  std::atomic<std::size_t> done{0};
  std::mutex progress_mutex;
  const auto tick = [&] {
    const std::size_t d = ++done;
    if (options.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      options.progress(d, total);
    }
  };

  tbb::task_arena arena(threads);
  res.references.resize(problems.size());
  res.runs.resize(wp_tasks.size());
  res.long_runs.resize(long_tasks.size());
  std::vector<std::vector<TrajectoryRow>> traj(traj_tasks.size());
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, problems.size(), [&](std::size_t p) {
      res.references[p] = problems[p]->computeReference(final_times[p]);
      tick();
    });
    tbb::parallel_for(std::size_t{0}, wp_tasks.size(), [&](std::size_t i) {
      const Task& t = wp_tasks[i];
      res.runs[i] = problems[t.problem]->run(t.method, t.h, t.tol, final_times[t.problem], options.repeats);
      tick();
    });
    tbb::parallel_for(std::size_t{0}, long_tasks.size(), [&](std::size_t i) {
      const Task& t = long_tasks[i];
      res.long_runs[i] = problems[t.problem]->longRun(t.method, t.h, t.tol, options.long_steps);
      tick();
    });
    tbb::parallel_for(std::size_t{0}, traj_tasks.size(), [&](std::size_t i) {
      const Task& t = traj_tasks[i];
      traj[i] = problems[t.problem]->trajectory(t.method, t.h, final_times[t.problem]);
      tick();
    });
  });
  for (auto& rows : traj) res.trajectory.insert(res.trajectory.end(), rows.begin(), rows.end());

  // Measured slopes: log(error) against log(h) (against log(tol) for the
  // adaptive methods) over the runs whose error is in the asymptotic range.
  for (std::size_t p = 0; p < problems.size(); ++p) {
    const std::string pname(problems[p]->info().name);
    const double floor = std::max(kSlopeErrorFloor, 10.0 * res.references[p].agreement);
    for (const std::string& m : methods) {
      const MethodInfo& mi = methodInfo(m);
      std::vector<double> xs, ys;
      for (const RunResult& r : res.runs) {
        if (r.problem != pname || r.method != m || r.status != "success") continue;
        if (!(r.error >= floor && r.error <= kSlopeErrorCeiling)) continue;
        xs.push_back(mi.adaptive ? r.tolerance : r.step);
        ys.push_back(r.error);
      }
      SlopeResult s{pname, m, mi.order, mi.adaptive, kNaN, static_cast<int>(xs.size())};
      if (xs.size() >= 3) s.slope = logLogSlope(xs, ys);
      res.slopes.push_back(s);
    }
    res.recommendations.push_back(recommend(pname, res.runs));
  }
  res.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace liedyn::compare
