// liedyn/design/design.hpp — rotor-speed schedules that take the nonlinear
// quadcopter to a target: seed 001's open problem (the paragraph after its
// eq (63) and its conclusion: "a systematic method to solve these inverse
// kinematics problems instead of guessing and checking"), solved by direct
// multiple shooting with Ceres (docs/open-loop-design.md).
//
// Problem. A vehicle (instant rotors, quad/dynamics.hpp, on SO(3) x R^3), a
// start state y(0), a duration T, a target at T — position, velocity,
// attitude (any rotation, upside down included), angular velocity, each
// optional with a weight —, optional waypoints at given times, and rotor
// limits: find signed rotor speeds phi_dot_i(t) with
// min_speed <= spin_i phi_dot_i(t) <= max_speed that take the model there.
//
// Method (Bock & Plitt 1984; Diehl et al. 2006). The schedule is
// piecewise-linear or a uniform cubic B-spline on N knot intervals t_k =
// k T / N (DesignOptions::interpolation; RotorSchedule); the unknowns are the
// N + 1 knot speeds w_k (bspline: N + 3 control points; 4 each) and the start
// states y_a = (X_a, v_a, omega_a) of the shooting intervals (the knot
// intervals, split at the path points' times) and the end state, the poses
// on liedyn::SO3xR3Manifold (the body-frame right plus,
// lie/ceres_manifold.hpp). Residuals (all as whitened least-squares terms):
//   defects    Phi(y_a; controls) (-) y_b   (12 per shooting interval; Phi
//              by the method chosen by name, ceres::Jet<double, 14> through
//              it w.r.t. the start attitude, rate and two control blocks,
//              the start position and (without drag) velocity and the next
//              state analytic; src/design/defect.cpp, intervalDefect below),
//              weight defect_weight;
//   terminal   log(R_target^-1 R_N) [rad] (the SO(3) log), s_N - s_target
//              [m], v_N - v_target [m/s], omega_N - omega_target [rad/s],
//              each with its weight;
//   waypoints  the same terms at the knot nearest each waypoint's time;
//   path       path_weight (s(t_j) - p_j) at each path point's time;
//   effort     effort_weight sqrt(dt/T) (w_k - hover) / max_speed;
//   smoothness smoothness_weight (w_k+1 - w_k) / max_speed.
// Solved in two phases: with these weights, then ("polish") with the effort
// and smoothness weights lowered by polish_factor from that solution, so that
// the targets and defects close to far below the tolerances while the
// regularisation still picks the schedule.
// y_0 is held at the start state. The limits are Ceres bounds on the knot
// blocks (SetParameterLowerBound / UpperBound): for a piecewise-linear
// schedule the bounds at the knots bound it everywhere. The initial guess:
// hover speeds at every knot (or, InitialGuess::kLinear, the linearised
// model's, seed 000 eq 5.22, see design.cpp) and the interval states on the
// interpolation of the start, the waypoints and the target (positions
// linear, attitudes by SO(3) interpolation, velocities and rates from
// their differences).
//
// Report. The schedule is flown again, open loop, by simulateSchedule with
// the design's integrator and step (never taken from the optimiser's
// residuals), and the miss in position and attitude of that flight is
// compared with the tolerances. `reachable` is false when the miss exceeds
// a tolerance, and `limiting` then names what held the solution back (the
// rotor bounds active at how many knots, or the optimiser's termination).
// designSchedule never returns a missing schedule silently: the schedule is
// always the optimiser's best, and `reachable`/`limiting` say what it is.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "liedyn/design/schedule.hpp"
#include "liedyn/lie/so3.hpp"
#include "liedyn/quad/params.hpp"

namespace liedyn::design {

/// What the design asks of the state at one time; every part optional.
struct StateTarget {
  std::optional<Eigen::Vector3d> position;          ///< s_E [m]
  std::optional<Eigen::Vector3d> velocity;          ///< v_E [m/s]
  std::optional<SO3d> attitude;                     ///< R_EB
  std::optional<Eigen::Vector3d> angular_velocity;  ///< omega_B [rad/s]
  double position_weight = 1.0;          ///< per m
  double velocity_weight = 1.0;          ///< per m/s
  double attitude_weight = 1.0;          ///< per rad
  double angular_velocity_weight = 1.0;  ///< per rad/s
};

struct Waypoint {
  double time = 0.0;  ///< [s], 0 < time < T; applied at the nearest knot
  StateTarget target;
};

/// A point of the path to follow between the waypoints: the position s_E
/// [m] wanted at `time` (0 < time < T), applied at that exact time (the
/// shooting grid gets a node there), residual path_weight (s(t) - position).
struct PathPoint {
  double time = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

/// The piecewise-linear path through `corners` (at least 2, times
/// increasing), sampled at `samples` equally spaced interior times of each
/// segment (the corners themselves excluded): path points for
/// DesignProblem::path. InvalidArgument for fewer than 2 corners, times not
/// increasing, non-finite values or samples < 1.
std::vector<PathPoint> samplePath(const std::vector<PathPoint>& corners, int samples);

enum class InitialGuess {
  kHover,   ///< hover speeds at every knot
  kLinear,  ///< the linearised model about hover (seed 000 eq 5.22) along the interpolated path
};

struct DesignProblem {
  VehicleParams vehicle;
  QuadState<double> start{SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()};
  double duration = 0.0;  ///< T [s]
  StateTarget target;
  std::vector<Waypoint> waypoints;
  /// Rotor limits on |phi_dot_i| turning the rotor's own way [rad/s];
  /// max_speed 0 takes the vehicle's max_rotor_speed (one of the two must be > 0).
  double min_speed = 0.0;
  double max_speed = 0.0;
  /// Whether the last knot is held at the hover speeds (the vehicle stays at
  /// rest after T when the target is at rest and level); bspline: the last
  /// three control points, so that the schedule ends at hover with zero slope.
  bool end_in_hover = true;
  /// The path to follow in between (optional): positions at interior times,
  /// each a residual path_weight (s(t) - position) [per m].
  std::vector<PathPoint> path;
  double path_weight = 1.0;
};

struct DesignOptions {
  int intervals = 10;                ///< N knot intervals (N + 1 knots)
  /// The schedule's parameterisation: kLinear (N + 1 knot speeds) or
  /// kBSpline (uniform cubic, N + 3 control points; schedule.hpp).
  Interpolation interpolation = Interpolation::kLinear;
  std::string integrator = "rkmk4";  ///< designIntegrators()
  double step = 0.01;                ///< integrator step inside each interval [s]
  InitialGuess initial_guess = InitialGuess::kHover;
  double defect_weight = 1.0;        ///< per (rad, m, m/s, rad/s) of continuity defect
  double effort_weight = 1e-2;       ///< on (w - hover)/max_speed, sqrt(dt/T)-weighted
  double smoothness_weight = 1e-2;   ///< on (w_k+1 - w_k)/max_speed
  int max_iterations = 100;          ///< of the first phase
  /// Ceres' function_tolerance (relative decrease of the cost) of both phases.
  double function_tolerance = 1e-10;
  /// Second phase ("polish"): effort and smoothness weights times this
  /// factor (0 or >= 1: no polish), at most polish_iterations iterations.
  double polish_factor = 1e-2;
  int polish_iterations = 30;
  /// Ceres' use_nonmonotonic_steps.
  bool nonmonotonic_steps = false;
  /// Tolerances of the re-simulated miss (the report's reachable).
  double position_tolerance = 1e-3;  ///< [m]
  double attitude_tolerance = 1e-3;  ///< [rad]
  double velocity_tolerance = 1e-3;  ///< [m/s] and [rad/s]
  /// Numeric (central) differences instead of AutoDiff, for the benchmark
  /// (linear schedules only).
  bool numeric_diff = false;
  /// Tolerance of the path's largest open-loop miss for `reachable` [m]
  /// (0: the path is a soft goal, its miss is reported, not required).
  double path_tolerance = 0.0;
  /// Ceres' per-iteration table on stdout (minimizer_progress_to_stdout).
  bool verbose = false;
  /// Called after every iteration with (iteration, cost); for progress.
  std::function<void(int, double)> progress;
};

struct DesignReport {
  RotorSchedule schedule;
  QuadState<double> final_state;  ///< the re-simulated open-loop flight's
  double position_miss = 0.0;     ///< |s(T) - s_target| [m] (0 when not targeted)
  double attitude_miss = 0.0;     ///< |log(R_target^-1 R(T))| [rad]
  double velocity_miss = 0.0;     ///< |v(T) - v_target| [m/s]
  double angular_velocity_miss = 0.0;  ///< [rad/s]
  double waypoint_miss = 0.0;     ///< largest position miss at a waypoint (open loop) [m]
  double waypoint_attitude_miss = 0.0;  ///< largest |log(R_w^-1 R)| at a waypoint that targets attitude [rad]
  double waypoint_velocity_miss = 0.0;  ///< largest velocity or rate miss at a waypoint [m/s or rad/s]
  /// The knot time each waypoint was applied at (Waypoint::time moved to the
  /// nearest knot), in the order of DesignProblem::waypoints; the command
  /// says when it differs from the time asked for.
  std::vector<double> waypoint_knot_times;
  double path_miss = 0.0;         ///< largest |s(t) - position| over the path points (open loop) [m]
  double path_rms = 0.0;          ///< its root mean square over the path points [m]
  double max_defect = 0.0;        ///< largest continuity defect at the solution
  double effort = 0.0;            ///< RotorSchedule::effort against hover [rad^2/s]
  double peak_speed = 0.0;        ///< [rad/s]
  int knots_at_upper = 0;         ///< knot speeds at max_speed (within 1e-6 relative)
  int knots_at_lower = 0;         ///< at min_speed
  int iterations = 0;
  std::string termination;        ///< Ceres' termination type and message
  double initial_cost = 0.0, final_cost = 0.0;
  double solve_seconds = 0.0;
  bool reachable = false;         ///< every miss within its tolerance
  std::string limiting;           ///< why not, when !reachable
};

/// The methods designSchedule accepts: three explicit fixed-step Lie-group
/// methods of the registry, lie-euler (order 1, seed 001 eq 63), rkmk4 and
/// cf4 (order 4). Each one is compiled with the 14-partial Jet of a defect
/// Jacobian (src/design/defect.cpp, 1m15s of GCC CPU for the three), so the
/// others (rkmk2, rkmk3, rkmk4-mko, cg3, rkmk-dp5) are left
/// out; any registry method flies the result (simulateSchedule). Not the adaptive ones (the accepted step sequence changes
/// with the knots, so the shooting map is not smooth in them), not the LGVI
/// (implicit: the Jet derivative would be that of a truncated Newton
/// iteration), not the baselines (double only).
const std::vector<std::string>& designIntegrators();

/// Solves the problem; throws InvalidArgument for an invalid problem (a
/// non-finite or non-positive duration, no target, a waypoint outside
/// (0, T), no rotor limit, an unknown integrator, bounds that exclude hover).
DesignReport designSchedule(const DesignProblem& problem, const DesignOptions& options = {});

/// The terminal residual (position [m], attitude log [rad], velocity,
/// angular velocity; 12, unweighted) of the schedule on the knots `speeds`
/// (N + 1 rows of 4, linear interpolation) flown by single shooting through
/// all intervals, in double and with the derivatives with respect to the
/// speeds of knot k (a 12 x 4 Jacobian by ceres::Jet through the
/// integrator). For the derivative check of the tests.
struct TerminalJacobian {
  Eigen::Matrix<double, 12, 1> residual;
  Eigen::Matrix<double, 12, 4> d_knot;
};
TerminalJacobian terminalResidual(const DesignProblem& problem, const DesignOptions& options,
                                  const std::vector<Eigen::Vector4d>& speeds, int knot);

/// One shooting interval's defect (12, times options.defect_weight) from y0
/// at t0 with the knot speeds w0, w1 to y1 at t1 (options' integrator and
/// step), and its Jacobian as designSchedule's AutoDiff path assembles it,
/// in tangent coordinates (right perturbation, docs/conventions.md):
/// columns 0..5 y0's pose X0 exp(d), 6..11 y0's velocities, 12..15 w0,
/// 16..19 w1, 20..25 y1's pose, 26..31 y1's velocities. For the derivative
/// check of the tests; throws InvalidArgument when the flight fails.
struct DefectJacobian {
  Eigen::Matrix<double, 12, 1> residual;
  Eigen::Matrix<double, 12, 32> d_tangent;
};
DefectJacobian intervalDefect(const DesignProblem& problem, const DesignOptions& options, double t0, double t1,
                              const QuadState<double>& y0, const Eigen::Vector4d& w0, const Eigen::Vector4d& w1,
                              const QuadState<double>& y1);

/// The same for options.interpolation with the interval's control blocks
/// `controls` (2 for linear, 4 for bspline: P_k .. P_k+3), integrated over
/// [ta, tb] inside the knot interval [t0, t1] (a shooting interval that ends
/// at a path point): columns 0..11 y0, then 4 per control, then 12 for y1.
struct DefectJacobianN {
  Eigen::Matrix<double, 12, 1> residual;
  Eigen::MatrixXd d_tangent;
};
DefectJacobianN intervalDefect(const DesignProblem& problem, const DesignOptions& options, double t0, double t1,
                               double ta, double tb, const QuadState<double>& y0,
                               const std::vector<Eigen::Vector4d>& controls, const QuadState<double>& y1);

}  // namespace liedyn::design
