// Open-loop design by direct multiple shooting (include/liedyn/design/design.hpp,
// docs/open-loop-design.md): the problem, the two-phase solve and the
// report. The defects, with ceres::Jet through the integrators, are built in
// src/design/defect.cpp (internal.hpp); the small target residual (13
// parameters) uses its own AutoDiff Jet, without an integrator.
#include "liedyn/design/design.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string_view>

#include <ceres/ceres.h>

#include "internal.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/integrate/registry.hpp"
#include "liedyn/lie/ceres_manifold.hpp"
#include "liedyn/quad/mixer.hpp"
#include "liedyn/quad/shooting.hpp"

namespace liedyn::design {

using namespace internal;

namespace {

/// A knot speed at a bound counts as active within this fraction of max_speed.
constexpr double kActiveBoundRelTol = 1e-6;

/// a (w - w_ref): the effort of one knot (a constant Jacobian a I).
class EffortCost final : public ceres::SizedCostFunction<4, 4> {
 public:
  /// `scale` (owned by the caller) multiplies a: the polish phase lowers it.
  EffortCost(double a, Eigen::Vector4d ref, const double* scale) : a_(a), ref_(std::move(ref)), scale_(scale) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double a = a_ * *scale_;
    for (int i = 0; i < 4; ++i) r[i] = a * (p[0][i] - ref_(i));
    if (J != nullptr && J[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> j0(J[0]);
      j0 = a * Eigen::Matrix4d::Identity();
    }
    return true;
  }

 private:
  double a_;
  Eigen::Vector4d ref_;
  const double* scale_;
};

/// b (w_k+1 - w_k): the smoothness of one knot interval.
class SmoothnessCost final : public ceres::SizedCostFunction<4, 4, 4> {
 public:
  SmoothnessCost(double b, const double* scale) : b_(b), scale_(scale) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    const double b = b_ * *scale_;
    for (int i = 0; i < 4; ++i) r[i] = b * (p[1][i] - p[0][i]);
    if (J != nullptr) {
      using M = Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>;
      if (J[0] != nullptr) {
        M j0(J[0]);
        j0 = -b * Eigen::Matrix4d::Identity();
      }
      if (J[1] != nullptr) {
        M j1(J[1]);
        j1 = b * Eigen::Matrix4d::Identity();
      }
    }
    return true;
  }

 private:
  double b_;
  const double* scale_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(const std::function<void(int, double)>& f) : f_(f) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (f_) f_(s.iteration, s.cost);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(int, double)>& f_;
};

bool hasAnyTarget(const StateTarget& t) {
  return t.position || t.velocity || t.attitude || t.angular_velocity;
}

void checkTarget(const StateTarget& t, const std::string& where) {
  const auto vec = [&](const std::optional<Eigen::Vector3d>& v, const char* what) {
    if (v && !v->allFinite()) detail::throwInvalid("design: ", where, " ", what, " is not finite");
  };
  vec(t.position, "position");
  vec(t.velocity, "velocity");
  vec(t.angular_velocity, "angular velocity");
  if (t.attitude && !detail::isFiniteGroup(*t.attitude)) detail::throwInvalid("design: ", where, " attitude is not finite");
  for (double w : {t.position_weight, t.velocity_weight, t.attitude_weight, t.angular_velocity_weight}) {
    if (!(w > 0.0) || !std::isfinite(w)) detail::throwInvalid("design: ", where, " weight ", w, " must be positive and finite");
  }
}

double maxSpeedOf(const DesignProblem& p) {
  const double m = p.max_speed > 0.0 ? p.max_speed : p.vehicle.max_rotor_speed;
  if (!(m > 0.0) || !std::isfinite(m)) {
    detail::throwInvalid("design: no rotor speed limit: the vehicle '", p.vehicle.name,
                         "' has max_rotor_speed 0 (unlimited) and DesignProblem::max_speed is ", p.max_speed,
                         "; give a positive limit (--max-rotor-speed)");
  }
  return m;
}

}  // namespace

void internal::validateProblem(const DesignProblem& p, const DesignOptions& o) {
  p.vehicle.validate();
  if (!(p.duration > 0.0) || !std::isfinite(p.duration)) {
    detail::throwInvalid("design: duration ", p.duration, " s must be positive and finite");
  }
  if (!detail::isFiniteState(p.start)) detail::throwInvalid("design: the start state is not finite");
  if (!hasAnyTarget(p.target)) detail::throwInvalid("design: the target asks for nothing (no position, velocity, attitude or rate)");
  checkTarget(p.target, "target");
  for (std::size_t i = 0; i < p.waypoints.size(); ++i) {
    const Waypoint& w = p.waypoints[i];
    if (!(w.time > 0.0 && w.time < p.duration)) {
      detail::throwInvalid("design: waypoint ", i, " at t = ", w.time, " s is not inside (0, T = ", p.duration, " s)");
    }
    if (!hasAnyTarget(w.target)) detail::throwInvalid("design: waypoint ", i, " asks for nothing");
    checkTarget(w.target, "waypoint " + std::to_string(i));
  }
  std::vector<double> path_times;
  for (std::size_t i = 0; i < p.path.size(); ++i) {
    const PathPoint& q = p.path[i];
    if (!(q.time > 0.0 && q.time < p.duration)) {
      detail::throwInvalid("design: path point ", i, " at t = ", q.time, " s is not inside (0, T = ", p.duration, " s)");
    }
    if (!q.position.allFinite()) detail::throwInvalid("design: path point ", i, " position is not finite");
    path_times.push_back(q.time);
  }
  std::sort(path_times.begin(), path_times.end());
  if (std::adjacent_find(path_times.begin(), path_times.end()) != path_times.end()) {
    detail::throwInvalid("design: two path points at the same time t = ",
                         *std::adjacent_find(path_times.begin(), path_times.end()), " s");
  }
  if (!(p.path_weight > 0.0) || !std::isfinite(p.path_weight)) {
    detail::throwInvalid("design: path_weight ", p.path_weight, " must be positive and finite");
  }
  if (o.interpolation != Interpolation::kLinear && o.interpolation != Interpolation::kBSpline) {
    detail::throwInvalid("design: interpolation '", toString(o.interpolation),
                         "' cannot be designed; the design interpolations are: linear, bspline");
  }
  if (o.numeric_diff && o.interpolation != Interpolation::kLinear) {
    detail::throwInvalid("design: numeric_diff supports linear schedules only, not ", toString(o.interpolation));
  }
  if (!(o.path_tolerance >= 0.0) || !std::isfinite(o.path_tolerance)) {
    detail::throwInvalid("design: path_tolerance ", o.path_tolerance, " must be finite and >= 0");
  }
  const double max_speed = maxSpeedOf(p);
  if (!(p.min_speed >= 0.0) || !(p.min_speed < max_speed)) {
    detail::throwInvalid("design: rotor limits min ", p.min_speed, " .. max ", max_speed,
                         " rad/s: need 0 <= min < max");
  }
  const Eigen::Vector4d hover = hoverSpeeds(p.vehicle);
  for (int i = 0; i < 4; ++i) {
    if (std::abs(hover(i)) > max_speed || std::abs(hover(i)) < p.min_speed) {
      detail::throwInvalid("design: rotor ", i, "'s hover speed ", std::abs(hover(i)), " rad/s is outside the limits ",
                           p.min_speed, " .. ", max_speed, " rad/s: the vehicle cannot hover within them");
    }
  }
  if (o.intervals < 1 || o.intervals > 100000) detail::throwInvalid("design: ", o.intervals, " knot intervals; 1 .. 100000");
  if (!(o.step > 0.0) || !std::isfinite(o.step)) detail::throwInvalid("design: step ", o.step, " s must be positive and finite");
  for (double w : {o.defect_weight, o.effort_weight, o.smoothness_weight}) {
    if (!(w >= 0.0) || !std::isfinite(w)) detail::throwInvalid("design: weight ", w, " must be finite and >= 0");
  }
  if (!(o.defect_weight > 0.0)) detail::throwInvalid("design: defect_weight must be positive");
  if (o.max_iterations < 0) detail::throwInvalid("design: max_iterations ", o.max_iterations, " must be >= 0");
  if (!(o.function_tolerance > 0.0) || !std::isfinite(o.function_tolerance)) {
    detail::throwInvalid("design: function_tolerance ", o.function_tolerance, " must be positive and finite");
  }
  if (!(o.polish_factor >= 0.0) || !std::isfinite(o.polish_factor) || o.polish_iterations < 0) {
    detail::throwInvalid("design: polish_factor ", o.polish_factor, " must be finite and >= 0, polish_iterations ",
                         o.polish_iterations, " >= 0");
  }
}

namespace {

/// An anchor of the guess path: a time and what is known there.
struct Anchor {
  double t;
  std::optional<Eigen::Vector3d> s;
  std::optional<SO3d> R;
};

/// The guess path at the knots: positions linear between the anchors that
/// have one, attitudes interpolated on SO(3) between those that have one;
/// velocities and rates from the differences of consecutive knots.
std::vector<quad::QuadState<double>> guessPath(const DesignProblem& p, const std::vector<double>& knots) {
  std::vector<Anchor> anchors{{0.0, p.start.X.translation(), p.start.X.rotation()}};
  for (const Waypoint& w : p.waypoints) anchors.push_back({w.time, w.target.position, w.target.attitude});
  for (const PathPoint& q : p.path) anchors.push_back({q.time, q.position, std::nullopt});
  anchors.push_back({p.duration, p.target.position, p.target.attitude});
  std::stable_sort(anchors.begin(), anchors.end(), [](const Anchor& a, const Anchor& b) { return a.t < b.t; });
  // the last anchor at or before t and the first after it that have the
  // part (the start, first, has both)
  const auto interp = [&](double t, auto get, auto mix) {
    std::size_t a = 0, b = anchors.size();
    for (std::size_t i = 0; i < anchors.size(); ++i) {
      if (!get(anchors[i]).has_value()) continue;
      if (anchors[i].t <= t) a = i;
      if (anchors[i].t > t && b == anchors.size()) b = i;
    }
    const auto va = get(anchors[a]).value();
    if (b == anchors.size()) return va;
    return mix(va, get(anchors[b]).value(), (t - anchors[a].t) / (anchors[b].t - anchors[a].t));
  };
  std::vector<quad::QuadState<double>> path(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const Eigen::Vector3d s = interp(
        knots[k], [](const Anchor& x) -> const std::optional<Eigen::Vector3d>& { return x.s; },
        [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double u) -> Eigen::Vector3d { return a + u * (b - a); });
    const SO3d R = interp(
        knots[k], [](const Anchor& x) -> const std::optional<SO3d>& { return x.R; },
        [](const SO3d& a, const SO3d& b, double u) { return SO3d::interpolate(a, b, u); });
    path[k].X = SO3xR3d::fromRotationTranslationUnchecked(R, s);
    path[k].x.setZero();
  }
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const double dt = knots[k + 1] - knots[k];
    path[k].x.head<3>() = (path[k + 1].X.translation() - path[k].X.translation()) / dt;
    path[k].x.tail<3>() = path[k + 1].X.rotation().rminus(path[k].X.rotation()) / dt;
  }
  path.front().x = p.start.x;  // the start is given
  if (p.target.velocity) path.back().x.head<3>() = *p.target.velocity;
  if (p.target.angular_velocity) path.back().x.tail<3>() = *p.target.angular_velocity;
  return path;
}

/// The linearised model's knot speeds along the guess path (seed 000 eq
/// 5.22): c_Sigma = m (|g| + a_3) with a from the path's second differences,
/// n = J domega/dt from its rate differences, thrusts M^-1 (c_Sigma, n),
/// speeds of the thrusts clamped to the limits.
std::vector<Eigen::Vector4d> linearGuess(const DesignProblem& p, const std::vector<double>& knots,
                                         const std::vector<quad::QuadState<double>>& path, double min_speed,
                                         double max_speed) {
  const quad::Mixer mixer(p.vehicle);
  std::vector<Eigen::Vector4d> w(knots.size());
  for (std::size_t k = 0; k < knots.size(); ++k) {
    const std::size_t a = k == 0 ? 0 : k - 1, b = std::min(k + 1, knots.size() - 1);
    const double dt = knots[b] - knots[a];
    const Eigen::Vector3d acc = (path[b].x.head<3>() - path[a].x.head<3>()) / dt;
    const Eigen::Vector3d domega = (path[b].x.tail<3>() - path[a].x.tail<3>()) / dt;
    const Eigen::Vector4d wrench(p.vehicle.mass * (p.vehicle.gravity + acc.z()),
                                 p.vehicle.inertia.x() * domega.x(), p.vehicle.inertia.y() * domega.y(),
                                 p.vehicle.inertia.z() * domega.z());
    const Eigen::Vector4d c = mixer.thrusts(wrench);
    for (int i = 0; i < 4; ++i) {
      const int spin = p.vehicle.rotors[static_cast<std::size_t>(i)].spin;
      const double mag = std::clamp(std::sqrt(std::max(c(i), 0.0) / p.vehicle.k2), min_speed, max_speed);
      w[k](i) = spin * mag;
    }
  }
  return w;
}

std::vector<double> knotTimes(double T, int n) {
  std::vector<double> t(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k < n; ++k) t[static_cast<std::size_t>(k)] = T * k / n;
  t[static_cast<std::size_t>(n)] = T;  // exactly
  return t;
}

std::size_t nearestKnot(double t, double T, int n) {
  return static_cast<std::size_t>(std::clamp(std::lround(t / T * n), 0L, static_cast<long>(n)));
}

/// The unweighted miss of a state against a target: (attitude, position,
/// velocity, rate) norms, 0 for parts not targeted.
Eigen::Vector4d missOf(const StateTarget& t, const quad::QuadState<double>& y) {
  Eigen::Vector4d m = Eigen::Vector4d::Zero();
  if (t.attitude) m(0) = y.X.rotation().rminus(*t.attitude).norm();
  if (t.position) m(1) = (y.X.translation() - *t.position).norm();
  if (t.velocity) m(2) = (y.x.head<3>() - *t.velocity).norm();
  if (t.angular_velocity) m(3) = (y.x.tail<3>() - *t.angular_velocity).norm();
  return m;
}

/// A shooting node: its time and the knot interval it starts (the last
/// node, at T, carries the last interval).
struct Node {
  double t;
  std::size_t interval;
};

/// The shooting nodes: the knots and the path points' times (sorted; a path
/// point on a knot is that knot's node).
std::vector<Node> shootingNodes(const DesignProblem& p, const std::vector<double>& knots) {
  std::vector<double> t = knots;
  for (const PathPoint& pp : p.path) t.push_back(pp.time);
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  std::vector<Node> nodes;
  for (double ti : t) {
    const auto it = std::upper_bound(knots.begin(), knots.end(), ti);
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - knots.begin()), knots.size() - 1) - 1;
    nodes.push_back({ti, k});
  }
  return nodes;
}

}  // namespace

DesignReport designSchedule(const DesignProblem& problem, const DesignOptions& options) {
  validateProblem(problem, options);
  const double max_speed = maxSpeedOf(problem);
  const double min_speed = problem.min_speed;
  const int n = options.intervals;
  const double T = problem.duration;
  const bool spline = options.interpolation == Interpolation::kBSpline;
  const std::vector<double> knots = knotTimes(T, n);
  const std::size_t nk = knots.size();
  const std::size_t nc = nk + (spline ? 2 : 0);  // control blocks: knot speeds or B-spline control points
  const std::size_t fixed_tail = problem.end_in_hover ? (spline ? 3 : 1) : 0;
  const Eigen::Vector4d hover = hoverSpeeds(problem.vehicle);
  const std::vector<Node> nodes = shootingNodes(problem, knots);
  const std::size_t nn = nodes.size();

  // the unknowns, initialised from the guess path and the chosen speeds
  std::vector<double> node_times;
  for (const Node& nd : nodes) node_times.push_back(nd.t);
  const std::vector<quad::QuadState<double>> path = guessPath(problem, node_times);
  std::vector<std::array<double, kPose>> pose(nn);
  std::vector<std::array<double, kVel>> vel(nn);
  std::vector<std::array<double, kKnot>> w(nc);
  for (std::size_t k = 0; k < nn; ++k) quad::stateToBlocks(k == 0 ? problem.start : path[k], pose[k].data(), vel[k].data());
  const std::vector<Eigen::Vector4d> w0 =
      options.initial_guess == InitialGuess::kLinear
          ? linearGuess(problem, knots, guessPath(problem, knots), min_speed, max_speed)
          : std::vector<Eigen::Vector4d>(nk, hover);
  for (std::size_t j = 0; j < nc; ++j) {
    // a B-spline's value near t_k is about its control point P_k+1
    const std::size_t k = spline ? std::clamp<std::size_t>(j, 1, nk) - 1 : j;
    const Eigen::Vector4d& src = j + fixed_tail >= nc ? hover : w0[k];
    for (int i = 0; i < 4; ++i) w[j][static_cast<std::size_t>(i)] = src(i);
  }

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  SO3xR3Manifold manifold;
  for (std::size_t k = 0; k < nn; ++k) {
    cp.AddParameterBlock(pose[k].data(), kPose, &manifold);
    cp.AddParameterBlock(vel[k].data(), kVel);
  }
  for (std::size_t j = 0; j < nc; ++j) {
    // a linear schedule (at its knots) and a B-spline (convex hull of its
    // control points) stay within bounds on the control blocks everywhere
    cp.AddParameterBlock(w[j].data(), kKnot);
    for (int i = 0; i < 4; ++i) {
      const int spin = problem.vehicle.rotors[static_cast<std::size_t>(i)].spin;
      cp.SetParameterLowerBound(w[j].data(), i, spin > 0 ? min_speed : -max_speed);
      cp.SetParameterUpperBound(w[j].data(), i, spin > 0 ? max_speed : -min_speed);
    }
    if (j + fixed_tail >= nc) cp.SetParameterBlockConstant(w[j].data());
  }
  cp.SetParameterBlockConstant(pose[0].data());
  cp.SetParameterBlockConstant(vel[0].data());

  std::vector<ceres::ResidualBlockId> defects;
  double regularisation = 1.0;  // the scale of the effort and smoothness weights (polish: lower)
  const int reads = PieceSpeeds<double>::controls(options.interpolation);
  for (std::size_t a = 0; a + 1 < nn; ++a) {
    const std::size_t k = nodes[a].interval;
    std::vector<double*> blocks{pose[a].data(), vel[a].data()};
    for (int j = 0; j < reads; ++j) blocks.push_back(w[k + static_cast<std::size_t>(j)].data());
    blocks.push_back(pose[a + 1].data());
    blocks.push_back(vel[a + 1].data());
    defects.push_back(cp.AddResidualBlock(
        makeDefectCost(&problem.vehicle, options.integrator, options.interpolation, knots[k], knots[k + 1], nodes[a].t,
                       nodes[a + 1].t, options.step, options.defect_weight, options.numeric_diff),
        nullptr, blocks));
  }
  const auto nodeAt = [&](double t) {  // the node at exactly t (path points and knots are nodes)
    return static_cast<std::size_t>(std::find_if(nodes.begin(), nodes.end(), [&](const Node& nd) { return nd.t == t; }) -
                                    nodes.begin());
  };
  cp.AddResidualBlock(new ceres::AutoDiffCostFunction<TargetCost, 12, kPose, kVel>(new TargetCost{problem.target}),
                      nullptr, pose[nn - 1].data(), vel[nn - 1].data());
  for (const Waypoint& wp : problem.waypoints) {
    const std::size_t k = nodeAt(knots[nearestKnot(wp.time, T, n)]);
    cp.AddResidualBlock(new ceres::AutoDiffCostFunction<TargetCost, 12, kPose, kVel>(new TargetCost{wp.target}),
                        nullptr, pose[k].data(), vel[k].data());
  }
  for (const PathPoint& pp : problem.path) {
    StateTarget at;
    at.position = pp.position;
    at.position_weight = problem.path_weight;
    const std::size_t k = nodeAt(pp.time);
    cp.AddResidualBlock(new ceres::AutoDiffCostFunction<TargetCost, 12, kPose, kVel>(new TargetCost{at}), nullptr,
                        pose[k].data(), vel[k].data());
  }
  if (options.effort_weight > 0.0) {
    for (std::size_t j = 0; j < nc; ++j) {
      // trapezoidal weights of int (w - hover)^2 dt / T (bspline: dt for every control point)
      const double dt = !spline && (j == 0 || j + 1 == nc) ? 0.5 * T / n : T / n;
      cp.AddResidualBlock(new EffortCost(options.effort_weight * std::sqrt(dt / T) / max_speed, hover, &regularisation),
                          nullptr, w[j].data());
    }
  }
  if (options.smoothness_weight > 0.0) {
    for (std::size_t j = 0; j + 1 < nc; ++j) {
      cp.AddResidualBlock(new SmoothnessCost(options.smoothness_weight / max_speed, &regularisation), nullptr,
                          w[j].data(), w[j + 1].data());
    }
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = options.verbose;
  ProgressCallback callback(options.progress);
  if (options.progress) {
    so.callbacks.push_back(&callback);
    so.update_state_every_iteration = false;
  }
  so.use_nonmonotonic_steps = options.nonmonotonic_steps;
  ceres::Solver::Summary summary;
  const auto start = std::chrono::steady_clock::now();
  ceres::Solve(so, &cp, &summary);
  int iterations = static_cast<int>(summary.iterations.size()) - 1;
  if (options.polish_factor > 0.0 && options.polish_factor < 1.0 && options.polish_iterations > 0) {
    // Polish: the same problem with the effort and smoothness weights times
    // polish_factor, from the first solution. The regularisation has placed
    // the schedule in the null space of the targets; with it lowered, the
    // remaining defects and misses (of order the regularisation squared)
    // close in a few Gauss-Newton-like iterations.
    regularisation = options.polish_factor;
    so.max_num_iterations = options.polish_iterations;
    ceres::Solver::Summary polish;
    ceres::Solve(so, &cp, &polish);
    iterations += static_cast<int>(polish.iterations.size()) - 1;
    polish.initial_cost = summary.initial_cost;
    summary = polish;
  }
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;

  DesignReport r;
  r.solve_seconds = elapsed.count();
  r.iterations = iterations;
  r.termination = std::string(ceres::TerminationTypeToString(summary.termination_type)) + ": " + summary.message;
  r.initial_cost = summary.initial_cost;
  r.final_cost = summary.final_cost;
  r.schedule.vehicle = problem.vehicle.name;
  r.schedule.interpolation = options.interpolation;
  r.schedule.knots = knots;
  for (std::size_t j = 0; j < nc; ++j) r.schedule.speeds.emplace_back(w[j][0], w[j][1], w[j][2], w[j][3]);
  for (const ceres::ResidualBlockId id : defects) {
    Eigen::Matrix<double, kDefect, 1> d;
    double cost = 0.0;
    cp.EvaluateResidualBlock(id, false, &cost, d.data(), nullptr);
    r.max_defect = std::max(r.max_defect, d.cwiseAbs().maxCoeff() / options.defect_weight);
  }
  for (const Eigen::Vector4d& s : r.schedule.speeds) {
    for (int i = 0; i < 4; ++i) {
      if (std::abs(s(i)) >= max_speed * (1.0 - kActiveBoundRelTol)) ++r.knots_at_upper;
      if (std::abs(s(i)) <= min_speed + max_speed * kActiveBoundRelTol) ++r.knots_at_lower;
    }
  }
  r.effort = r.schedule.effort(hover);
  r.peak_speed = r.schedule.peakSpeed();

  // the honest answer: the schedule flown again, open loop
  VehicleParams fly_params = problem.vehicle;
  fly_params.max_rotor_speed = max_speed;
  const ScheduleFlight flight =
      simulateSchedule(fly_params, r.schedule, problem.start, options.step, options.integrator, T / n);
  r.final_state = flight.final_state;
  const Eigen::Vector4d miss = missOf(problem.target, r.final_state);
  r.attitude_miss = miss(0);
  r.position_miss = miss(1);
  r.velocity_miss = miss(2);
  r.angular_velocity_miss = miss(3);
  for (const Waypoint& wp : problem.waypoints) {
    const double tk = knots[nearestKnot(wp.time, T, n)];
    r.waypoint_knot_times.push_back(tk);
    const auto row = std::min_element(flight.log.rows.begin(), flight.log.rows.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.t - tk) < std::abs(b.t - tk);
    });
    if (row == flight.log.rows.end()) continue;
    // every component the waypoint targets, as missOf measures the target's
    // (the row's quaternion is the flown rotation's, unit to rounding)
    const StateTarget& aim = wp.target;
    if (aim.position) r.waypoint_miss = std::max(r.waypoint_miss, (row->s_E - *aim.position).norm());
    if (aim.attitude) {
      r.waypoint_attitude_miss = std::max(
          r.waypoint_attitude_miss, SO3d::fromQuaternionNormalizing(row->q_EB).rminus(*aim.attitude).norm());
    }
    if (aim.velocity) r.waypoint_velocity_miss = std::max(r.waypoint_velocity_miss, (row->v_E - *aim.velocity).norm());
    if (aim.angular_velocity) {
      r.waypoint_velocity_miss = std::max(r.waypoint_velocity_miss, (row->omega_B - *aim.angular_velocity).norm());
    }
  }
  if (!problem.path.empty()) {  // the path, flown open loop with rows at its times
    std::vector<PathPoint> pts = problem.path;
    std::sort(pts.begin(), pts.end(), [](const PathPoint& a, const PathPoint& b) { return a.time < b.time; });
    std::vector<double> times;
    for (const PathPoint& q : pts) times.push_back(q.time);
    const ScheduleFlight pf =
        simulateScheduleAt(fly_params, r.schedule, problem.start, options.step, options.integrator, times);
    double sum2 = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const double m = (pf.log.rows[i + 1].s_E - pts[i].position).norm();  // row 0 is t = 0
      r.path_miss = std::max(r.path_miss, m);
      sum2 += m * m;
    }
    r.path_rms = std::sqrt(sum2 / static_cast<double>(pts.size()));
  }
  const bool pos_ok = r.position_miss <= options.position_tolerance && r.waypoint_miss <= options.position_tolerance &&
                      (options.path_tolerance <= 0.0 || r.path_miss <= options.path_tolerance);
  const bool att_ok = r.attitude_miss <= options.attitude_tolerance &&
                      r.waypoint_attitude_miss <= options.attitude_tolerance;
  const bool vel_ok = r.velocity_miss <= options.velocity_tolerance &&
                      r.angular_velocity_miss <= options.velocity_tolerance &&
                      r.waypoint_velocity_miss <= options.velocity_tolerance;
  r.reachable = pos_ok && att_ok && vel_ok;
  if (!r.reachable) {
    const std::string what = detail::message(
        "open-loop miss: position ", r.position_miss, " m (waypoints ", r.waypoint_miss, " m, path ", r.path_miss,
        " m), attitude ", r.attitude_miss, " rad (waypoints ", r.waypoint_attitude_miss, " rad), velocity ",
        r.velocity_miss, " m/s, rate ", r.angular_velocity_miss, " rad/s (waypoints ", r.waypoint_velocity_miss,
        ")",
        " rad/s; tolerances ", options.position_tolerance, " m, ", options.attitude_tolerance, " rad, ",
        options.velocity_tolerance, " m/s and rad/s");
    if (r.knots_at_upper + r.knots_at_lower > 0) {
      r.limiting = detail::message("rotor speed limits: ", r.knots_at_upper, " of ", 4 * nc,
                                   " knot speeds at the upper bound ", max_speed, " rad/s and ", r.knots_at_lower,
                                   " at the lower bound ", min_speed, " rad/s; ", what);
    } else if (summary.termination_type == ceres::NO_CONVERGENCE) {
      r.limiting = detail::message("the optimiser stopped after ", r.iterations, " iterations without converging; ", what);
    } else if (r.max_defect > options.position_tolerance) {
      r.limiting = detail::message("the continuity defects did not close (largest ", r.max_defect, "); ", what);
    } else {
      r.limiting = detail::message("no rotor bound is active: the effort and smoothness weights or the knot grid ("
                                   , n, " intervals) limit the solution; ", what);
    }
  }
  return r;
}

std::vector<PathPoint> samplePath(const std::vector<PathPoint>& corners, int samples) {
  if (corners.size() < 2) detail::throwInvalid("samplePath: needs at least 2 corners, has ", corners.size());
  if (samples < 1) detail::throwInvalid("samplePath: samples ", samples, " per segment; at least 1");
  for (std::size_t i = 0; i < corners.size(); ++i) {
    if (!std::isfinite(corners[i].time) || !corners[i].position.allFinite()) {
      detail::throwInvalid("samplePath: corner ", i, " is not finite");
    }
    if (i > 0 && !(corners[i].time > corners[i - 1].time)) {
      detail::throwInvalid("samplePath: corner times must increase, but corner ", i, " at t = ", corners[i].time,
                           " s is not after corner ", i - 1, " at t = ", corners[i - 1].time, " s");
    }
  }
  std::vector<PathPoint> out;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const PathPoint& a = corners[i];
    const PathPoint& b = corners[i + 1];
    for (int j = 1; j <= samples; ++j) {
      const double u = static_cast<double>(j) / (samples + 1);
      out.push_back({a.time + u * (b.time - a.time), a.position + u * (b.position - a.position)});
    }
  }
  return out;
}

}  // namespace liedyn::design
