// liedyn/compare/harness.hpp — the integrator comparison of `liedyn compare`:
// every registered method on reference problems, work-precision and
// long-time behaviour, against a reference the harness computes and
// cross-checks with a second method.
//
// Problems (problemInfos()): the free rigid body of issue 3, the heavy top,
// the Dzhanibekov flip (problems/rigid_body.hpp) and the quadcopter tracking
// a circle under the geometric controller (quad/).
//
// Work-precision: each method at each step size h (each tolerance, for an
// adaptive one) from t = 0 to T: global error at T (rotation angle of
// R_ref^T R, R the normalised rotation, plus |s - s_ref| and |x - x_ref|:
// the distance of tests/integrate/convergence_test.cpp), right-hand-side
// evaluations, exponentials, accepted and rejected steps, and the median
// wall time of `repeats` runs. The measured order is the least-squares slope
// of log(error) against log(h) over the step sizes whose error lies in the
// asymptotic range [kSlopeErrorFloor-or-10x the reference's uncertainty,
// kSlopeErrorCeiling].
//
// Long time: each method for long_steps steps of the problem's long-run h
// (adaptive ones at kLongRunTolerance over the same span): relative energy
// and Casimir errors sampled along the run, the distance from the group
// (| |q| - 1 |, or |R^T R - I|_F for the rotation-matrix baseline) and the
// slope of the energy error against t.
//
// Determinism: every run is independent and writes its own slot, so the
// results (errors, counters, slopes) are the same for any thread count;
// only the wall times differ.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace liedyn::compare {

struct ProblemInfo {
  std::string_view name;
  std::string_view description;
  double final_time;             ///< T of the work-precision runs [s]
  std::vector<double> steps;     ///< default step sizes
  double reference_step;         ///< h of the reference (RKMK-DP5)
  double long_step;              ///< h of the long runs
  bool conservative;             ///< has an energy and a Casimir
};

/// The problems, in the order `liedyn list problems` prints them.
std::span<const ProblemInfo> problemInfos();
std::string problemNames();
const ProblemInfo& problemInfo(std::string_view name);

/// Default tolerances of the adaptive methods (atol = rtol).
inline const std::vector<double> kDefaultTolerances{1e-4, 1e-6, 1e-8, 1e-10, 1e-12};
/// Errors above this are pre-asymptotic for the slope fit: the error adds a
/// rotation angle to |Pi - Pi_ref| (|Pi| ~ 1-3 here), so 1 is where it is no
/// longer small against the state. (The heavy top's Lie-Euler errors of
/// 0.45 .. 0.056 at the convergence suite's steps are cleanly first order.)
inline constexpr double kSlopeErrorCeiling = 1.0;
/// Errors below this are round-off for the slope fit: a run of 10^3-10^4
/// steps accumulates ~1e-13 of rounding in the rotation (sqrt(n) eps growth
/// of ~1e-14 per step at unit rates).
inline constexpr double kSlopeErrorFloor = 1e-13;
/// The adaptive methods' tolerance on the long runs.
inline constexpr double kLongRunTolerance = 1e-8;
/// The error target of the recommendation ("lowest time to 1e-8", the
/// target of integrators_bench and of issue 3).
inline constexpr double kTargetError = 1e-8;
/// Long runs whose largest relative energy error stays below this get no
/// energy slope: it would measure rounding, not the method. 10^5 steps of
/// rounding at eps = 2.2e-16 add up to ~2e-11 at worst (every step's error of
/// one sign) and ~7e-14 typically (a random walk, sqrt(10^5) eps); the
/// LGVI's 1e-14-level errors on the free body wander with slopes from -0.6
/// to 2 from one run length to the next.
inline constexpr double kEnergySlopeFloor = 1e-12;
/// Samples of each long run (energy drift plot).
inline constexpr int kLongRunSamples = 200;
/// Output times of the quadcopter trajectory runs.
inline constexpr int kTrajectorySamples = 201;

struct CompareOptions {
  std::vector<std::string> problems;     ///< names; empty = all
  std::vector<std::string> integrators;  ///< names; empty = all
  std::vector<double> steps;             ///< empty = each problem's default
  std::vector<double> tolerances;        ///< empty = kDefaultTolerances
  double duration = 0.0;                 ///< 0 = each problem's final_time
  long long long_steps = 100000;         ///< 0 = no long runs
  int threads = 0;                       ///< 0 = all cores
  int repeats = 3;                       ///< timed repeats per run (median)
  /// Called after every finished run with (done, total); from any thread,
  /// one call at a time.
  std::function<void(std::size_t, std::size_t)> progress;

  /// Throws InvalidArgument naming the first bad option (unknown problem or
  /// integrator with the valid names, a non-positive or non-finite step or
  /// tolerance, duration, long_steps < 0, threads < 0, repeats < 1).
  void validate() const;
};

/// The high-accuracy solution at T and how well two methods agree on it.
struct ReferenceInfo {
  std::string problem;
  double final_time = 0;
  std::string method_a, method_b;  ///< the reference and its cross-check
  double step_a = 0, step_b = 0;
  double agreement = 0;            ///< distance between the two at T
};

struct RunResult {
  std::string problem, method, kind;
  int order = 0;
  bool adaptive = false;
  double step = 0;       ///< h (first step 0 = automatic for adaptive runs)
  double tolerance = 0;  ///< atol = rtol for adaptive runs, 0 otherwise
  std::string status;    ///< "success" or the IntegrationStatus / "unsupported"
  std::string message;
  double error = 0;      ///< global error at T (NaN unless success)
  std::int64_t steps = 0, rejected = 0, rhs_evaluations = 0, exps = 0;
  double wall_seconds = 0;  ///< median over the repeats
  double energy_error = 0, casimir_error = 0;  ///< relative, at T (NaN if none)
  double group_error = 0;
};

struct SlopeResult {
  std::string problem, method;
  int order = 0;
  bool adaptive = false;  ///< then the slope is against the tolerance
  double slope = 0;       ///< NaN when fewer than 3 points are in range
  int points = 0;
};

struct LongRunSample {
  double t, energy_error, casimir_error, group_error;
};
struct LongRunResult {
  std::string problem, method;
  double step = 0, tolerance = 0;
  long long steps = 0;
  std::string status, message;
  double final_time = 0;
  double max_energy_error = 0, final_energy_error = 0;
  double max_casimir_error = 0, final_group_error = 0;
  double energy_slope = 0;  ///< of log|energy error| against log t over the second half
                            ///< (NaN when max_energy_error < kEnergySlopeFloor)
  double wall_seconds = 0;
  std::vector<LongRunSample> samples;
};

/// The quadcopter's trajectory and attitude error of one method (the
/// reference trajectory's own rows have method "reference").
struct TrajectoryRow {
  std::string method;
  double step, t;
  double x, y, z;           ///< s_E
  double x_ref, y_ref, z_ref;  ///< the commanded reference
  double attitude_error;    ///< angle of R_ref^T R [rad] against the reference solution
  double position_error;    ///< |s - s_ref solution| [m]
};

struct Recommendation {
  std::string problem, method, reason;
};

struct MachineInfo {
  std::string cpu, compiler, flags, commit, build_type;
  unsigned cores = 0;
  int threads = 0;
};
MachineInfo machineInfo(int threads);

struct CompareResults {
  CompareOptions options;
  MachineInfo machine;
  std::vector<ReferenceInfo> references;
  std::vector<RunResult> runs;
  std::vector<SlopeResult> slopes;
  std::vector<LongRunResult> long_runs;
  std::vector<TrajectoryRow> trajectory;
  std::vector<Recommendation> recommendations;
  double total_seconds = 0;
};

/// Runs the comparison (options validated first).
CompareResults runComparison(const CompareOptions& options);

/// Least-squares slope of log y against log x (NaN for fewer than 2 points).
double logLogSlope(std::span<const double> x, std::span<const double> y);

}  // namespace liedyn::compare
