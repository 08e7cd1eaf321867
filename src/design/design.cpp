// Open-loop design by direct multiple shooting (include/liedyn/design/design.hpp,
// docs/open-loop-design.md). The one translation unit of liedyn::design with
// ceres::Jet through the integrators: one Jet size, DefectJet (the 20
// partials that enter an interval's integration: the start pose's tangent 6,
// the velocities 6, the two knots 4 + 4), for the defects and for the
// single-shooting derivative check; the small target residual (13
// parameters) uses its own AutoDiff Jet, without an integrator.
#include "liedyn/design/design.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <string_view>
#include <type_traits>

#include <ceres/ceres.h>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/commutator_free.hpp"
#include "liedyn/integrate/registry.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/lie/ceres_manifold.hpp"
#include "liedyn/quad/detail/mixer_impl.hpp"
#include "liedyn/quad/detail/params_impl.hpp"
#include "liedyn/quad/shooting.hpp"

namespace liedyn::design {

namespace {

// Parameter blocks: the pose in SO3xR3Manifold's ambient order, the
// velocities (v_E, omega_B), the four knot speeds.
constexpr int kPose = 7, kPoseTangent = 6, kVel = 6, kKnot = 4, kDefect = 12;
/// The partials carried through the integrator (the next interval's state
/// does not enter it: its derivative is analytic, DefectJacobianCost).
constexpr int kFlowPartials = kPoseTangent + kVel + kKnot + kKnot;  // 20
using DefectJet = ceres::Jet<double, kFlowPartials>;

}  // namespace
}  // namespace liedyn::design

namespace liedyn::quad {
// The vehicle and its mixer in the defect Jet (detail/params_impl.hpp,
// detail/mixer_impl.hpp): the dynamics are built on VehicleParamsT<Scalar>.
template struct VehicleParamsT<design::DefectJet>;
template class MixerT<design::DefectJet>;
}  // namespace liedyn::quad

namespace liedyn::design {

namespace {

/// A knot speed at a bound counts as active within this fraction of max_speed.
constexpr double kActiveBoundRelTol = 1e-6;

/// Calls f(method) with the design method of that name.
template <typename F>
decltype(auto) withDesignMethod(std::string_view name, F&& f) {
  if (name == "lie-euler") return f(LieEuler{});
  if (name == "rkmk4") return f(Rkmk4{});
  if (name == "cf4") return f(CommutatorFree4{});
  methodInfo(name);  // an unknown name: the registry's message with every name
  std::string names;
  for (const std::string& n : designIntegrators()) names += (names.empty() ? "" : ", ") + n;
  detail::throwInvalid("design: integrator '", name, "' cannot be used for design (", toString(methodInfo(name).kind),
                       methodInfo(name).adaptive ? ", adaptive" : "",
                       "; the design differentiates the integrator with ceres::Jet); the design integrators are: ",
                       names);
}

/// The vehicle in both scalars of a cost function.
struct Vehicle {
  VehicleParams d;
  quad::VehicleParamsT<DefectJet> j;
  explicit Vehicle(const VehicleParams& p) : d(p), j(p.cast<DefectJet>()) {}
  template <typename T>
  const quad::VehicleParamsT<T>& get() const {
    if constexpr (std::is_same_v<T, double>) {
      return d;
    } else {
      static_assert(std::is_same_v<T, DefectJet>, "the defect residual is differentiated in DefectJet");
      return j;
    }
  }
};

/// weight (y_k+1 (-) Phi_k(y_k; w_k, w_k+1)): the continuity defect of
/// shooting interval k (quad/shooting.hpp), in double: the residual of
/// DefectJacobianCost and the functor of the NumericDiff path.
template <typename Method>
struct DefectCost {
  const Vehicle* vehicle;
  double t0, t1, h, weight;

  template <typename T>
  bool operator()(const T* pose0, const T* vel0, const T* w0, const T* w1, const T* pose1, const T* vel1,
                  T* residual) const {
    quad::QuadState<T> y = quad::stateFromBlocks(pose0, vel0);
    quad::LinearRotorSpeeds<T> input;
    input.t0 = t0;
    input.t1 = t1;
    input.w0 = Eigen::Map<const Eigen::Matrix<T, 4, 1>>(w0);
    input.w1 = Eigen::Map<const Eigen::Matrix<T, 4, 1>>(w1);
    Method method;
    if (!quad::shootInterval(method, vehicle->get<T>(), input, y, t0, t1, h)) return false;
    Eigen::Map<Eigen::Matrix<T, kDefect, 1>> out(residual);
    out = quad::stateDefect(y, quad::stateFromBlocks(pose1, vel1)) * T(weight);
    return true;
  }
};

/// The same defect with its Jacobians assembled by hand (the AutoDiff path).
/// d = (log(R_1^-1 R_Phi), s_Phi - s_1, x_Phi - x_1), Phi = Phi_k(y_0; w_0, w_1).
///  - w.r.t. y_0, w_0, w_1: ceres::Jet<double, 20> through the integrator,
///    the start pose as X_0 exp(delta) with delta = 0 carrying partials 0..5
///    (the right-plus tangent of SO3xR3Manifold), the velocities 6..11, the
///    knots 12..19;
///  - w.r.t. y_1 (right perturbation Y_1 exp(e)): analytic, d log(exp(-e_R)
///    R_1^-1 R_Phi)/de_R = -Jl^-1(d_R) (SO3::rminus's J_out_x), -I for the
///    translation and the velocities.
/// Ceres wants the Jacobian of a pose block in its 7 ambient parameters; it
/// multiplies it by the manifold's PlusJacobian, and J_delta MinusJacobian(x)
/// PlusJacobian(x) = J_delta (MinusJacobian is PlusJacobian's left inverse,
/// lie/ceres_manifold.hpp), so the block's ambient Jacobian is J_delta
/// MinusJacobian(x). Residual-only evaluations integrate in double.
template <typename Method>
class DefectJacobianCost final : public ceres::SizedCostFunction<kDefect, kPose, kVel, kKnot, kKnot, kPose, kVel> {
 public:
  DefectJacobianCost(const Vehicle* vehicle, double t0, double t1, double h, double weight)
      : vehicle_(vehicle), t0_(t0), t1_(t1), h_(h), weight_(weight) {}

  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    const quad::QuadState<double> y0 = quad::stateFromBlocks(p[0], p[1]);
    const quad::QuadState<double> y1 = quad::stateFromBlocks(p[4], p[5]);
    Eigen::Map<Eigen::Matrix<double, kDefect, 1>> out(residual);
    const bool flow = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr ||
                                               jacobians[2] != nullptr || jacobians[3] != nullptr);
    Eigen::Matrix<double, kDefect, kFlowPartials> J_flow;
    if (!flow) {
      DefectCost<Method> f{vehicle_, t0_, t1_, h_, weight_};
      if (!f(p[0], p[1], p[2], p[3], p[4], p[5], residual)) return false;
      if (jacobians == nullptr) return true;
    } else {
      using J = DefectJet;
      Eigen::Quaternion<J> dq(J(1.0), J(0.0, 0), J(0.0, 1), J(0.0, 2));  // exp(delta_R) to first order
      dq.vec() *= J(0.5);
      const Eigen::Quaternion<J> q = y0.X.rotation().quaternion().template cast<J>() * dq;
      Eigen::Matrix<J, 3, 1> s;
      for (int i = 0; i < 3; ++i) s(i) = J(y0.X.translation()(i), 3 + i);
      quad::QuadState<J> y;
      y.X = SO3xR3<J>::fromRotationTranslationUnchecked(SO3<J>::fromQuaternionUnchecked(q), s);
      for (int i = 0; i < kVel; ++i) y.x(i) = J(y0.x(i), kPoseTangent + i);
      quad::LinearRotorSpeeds<J> input;
      input.t0 = t0_;
      input.t1 = t1_;
      for (int i = 0; i < kKnot; ++i) {
        input.w0(i) = J(p[2][i], kPoseTangent + kVel + i);
        input.w1(i) = J(p[3][i], kPoseTangent + kVel + kKnot + i);
      }
      Method method;
      if (!quad::shootInterval(method, vehicle_->j, input, y, t0_, t1_, h_)) return false;
      const quad::QuadState<J> Y1{y1.X.template cast<J>(), y1.x.template cast<J>()};
      const Eigen::Matrix<J, kDefect, 1> d = quad::stateDefect(y, Y1);
      for (int i = 0; i < kDefect; ++i) {
        out(i) = weight_ * d(i).a;
        J_flow.row(i) = weight_ * d(i).v.transpose();
      }
      if (!out.allFinite() || !J_flow.allFinite()) return false;
    }
    using Rows = Eigen::Matrix<double, kDefect, Eigen::Dynamic, Eigen::RowMajor>;
    const auto put = [&](int block, int cols, const Eigen::MatrixXd& M) {
      if (jacobians[block] != nullptr) Eigen::Map<Rows>(jacobians[block], kDefect, cols) = M;
    };
    if (flow) {
      put(0, kPose, J_flow.leftCols<kPoseTangent>() * liedyn::detail::CeresAmbient<SO3xR3d>::minusJacobian(y0.X));
      put(1, kVel, J_flow.middleCols<kVel>(kPoseTangent));
      put(2, kKnot, J_flow.middleCols<kKnot>(kPoseTangent + kVel));
      put(3, kKnot, J_flow.rightCols<kKnot>());
    }
    if (jacobians[4] != nullptr || jacobians[5] != nullptr) {
      const Eigen::Vector3d d_R = out.head<3>() / weight_;
      Eigen::Matrix<double, kDefect, kPoseTangent> J_pose1 = Eigen::Matrix<double, kDefect, kPoseTangent>::Zero();
      J_pose1.topLeftCorner<3, 3>() = -weight_ * SO3d::leftJacobianInverseUnchecked(d_R);
      J_pose1.block<3, 3>(3, 3) = -weight_ * Eigen::Matrix3d::Identity();
      Eigen::Matrix<double, kDefect, kVel> J_vel1 = Eigen::Matrix<double, kDefect, kVel>::Zero();
      J_vel1.bottomRows<kVel>() = -weight_ * Eigen::Matrix<double, kVel, kVel>::Identity();
      put(4, kPose, J_pose1 * liedyn::detail::CeresAmbient<SO3xR3d>::minusJacobian(y1.X));
      put(5, kVel, J_vel1);
    }
    return true;
  }

 private:
  const Vehicle* vehicle_;
  double t0_, t1_, h_, weight_;
};

/// The weighted terms of a StateTarget at a state (12; absent parts 0):
/// attitude log(R_target^-1 R) [rad], position [m], velocity, angular velocity.
struct TargetCost {
  StateTarget target;
  template <typename T>
  bool operator()(const T* pose, const T* vel, T* r) const {
    const quad::QuadState<T> y = quad::stateFromBlocks(pose, vel);
    Eigen::Map<Eigen::Matrix<T, 12, 1>> out(r);
    out.setZero();
    if (target.attitude) {
      out.template segment<3>(0) = y.X.rotation().rminus(target.attitude->cast<T>()) * T(target.attitude_weight);
    }
    if (target.position) {
      out.template segment<3>(3) =
          (y.X.translation() - target.position->cast<T>()) * T(target.position_weight);
    }
    if (target.velocity) {
      out.template segment<3>(6) = (y.x.template head<3>() - target.velocity->cast<T>()) * T(target.velocity_weight);
    }
    if (target.angular_velocity) {
      out.template segment<3>(9) =
          (y.x.template tail<3>() - target.angular_velocity->cast<T>()) * T(target.angular_velocity_weight);
    }
    return true;
  }
};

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

void validateProblem(const DesignProblem& p, const DesignOptions& o) {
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

}  // namespace

const std::vector<std::string>& designIntegrators() {
  static const std::vector<std::string> names{"lie-euler", "rkmk4", "cf4"};
  return names;
}

DesignReport designSchedule(const DesignProblem& problem, const DesignOptions& options) {
  validateProblem(problem, options);
  const double max_speed = maxSpeedOf(problem);
  const double min_speed = problem.min_speed;
  const int n = options.intervals;
  const double T = problem.duration;
  const std::vector<double> knots = knotTimes(T, n);
  const std::size_t nk = knots.size();
  const Eigen::Vector4d hover = hoverSpeeds(problem.vehicle);
  const Vehicle vehicle(problem.vehicle);

  // the unknowns, initialised from the guess path and the chosen speeds
  const std::vector<quad::QuadState<double>> path = guessPath(problem, knots);
  std::vector<std::array<double, kPose>> pose(nk);
  std::vector<std::array<double, kVel>> vel(nk);
  std::vector<std::array<double, kKnot>> w(nk);
  for (std::size_t k = 0; k < nk; ++k) quad::stateToBlocks(k == 0 ? problem.start : path[k], pose[k].data(), vel[k].data());
  const std::vector<Eigen::Vector4d> w0 = options.initial_guess == InitialGuess::kLinear
                                              ? linearGuess(problem, knots, path, min_speed, max_speed)
                                              : std::vector<Eigen::Vector4d>(nk, hover);
  for (std::size_t k = 0; k < nk; ++k) {
    const Eigen::Vector4d& src = (problem.end_in_hover && k + 1 == nk) ? hover : w0[k];
    for (int i = 0; i < 4; ++i) w[k][static_cast<std::size_t>(i)] = src(i);
  }

  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem cp(po);
  SO3xR3Manifold manifold;
  for (std::size_t k = 0; k < nk; ++k) {
    cp.AddParameterBlock(pose[k].data(), kPose, &manifold);
    cp.AddParameterBlock(vel[k].data(), kVel);
    cp.AddParameterBlock(w[k].data(), kKnot);
    for (int i = 0; i < 4; ++i) {
      const int spin = problem.vehicle.rotors[static_cast<std::size_t>(i)].spin;
      cp.SetParameterLowerBound(w[k].data(), i, spin > 0 ? min_speed : -max_speed);
      cp.SetParameterUpperBound(w[k].data(), i, spin > 0 ? max_speed : -min_speed);
    }
  }
  cp.SetParameterBlockConstant(pose[0].data());
  cp.SetParameterBlockConstant(vel[0].data());
  if (problem.end_in_hover) cp.SetParameterBlockConstant(w[nk - 1].data());

  std::vector<ceres::ResidualBlockId> defects;
  double regularisation = 1.0;  // the scale of the effort and smoothness weights (polish: lower)
  withDesignMethod(options.integrator, [&](auto method) {
    using M = decltype(method);
    for (std::size_t k = 0; k + 1 < nk; ++k) {
      ceres::CostFunction* cost = nullptr;
      if (options.numeric_diff) {
        cost = new ceres::NumericDiffCostFunction<DefectCost<M>, ceres::CENTRAL, kDefect, kPose, kVel, kKnot, kKnot,
                                                  kPose, kVel>(
            new DefectCost<M>{&vehicle, knots[k], knots[k + 1], options.step, options.defect_weight});
      } else {
        cost = new DefectJacobianCost<M>(&vehicle, knots[k], knots[k + 1], options.step, options.defect_weight);
      }
      defects.push_back(cp.AddResidualBlock(cost, nullptr, pose[k].data(), vel[k].data(), w[k].data(),
                                            w[k + 1].data(), pose[k + 1].data(), vel[k + 1].data()));
    }
  });
  cp.AddResidualBlock(new ceres::AutoDiffCostFunction<TargetCost, 12, kPose, kVel>(new TargetCost{problem.target}),
                      nullptr, pose[nk - 1].data(), vel[nk - 1].data());
  for (const Waypoint& wp : problem.waypoints) {
    const std::size_t k = nearestKnot(wp.time, T, n);
    cp.AddResidualBlock(new ceres::AutoDiffCostFunction<TargetCost, 12, kPose, kVel>(new TargetCost{wp.target}),
                        nullptr, pose[k].data(), vel[k].data());
  }
  if (options.effort_weight > 0.0) {
    for (std::size_t k = 0; k < nk; ++k) {
      // trapezoidal weights of int (w - hover)^2 dt / T
      const double dt = (k == 0 || k + 1 == nk) ? 0.5 * T / n : T / n;
      cp.AddResidualBlock(new EffortCost(options.effort_weight * std::sqrt(dt / T) / max_speed, hover, &regularisation), nullptr,
                          w[k].data());
    }
  }
  if (options.smoothness_weight > 0.0) {
    for (std::size_t k = 0; k + 1 < nk; ++k) {
      cp.AddResidualBlock(new SmoothnessCost(options.smoothness_weight / max_speed, &regularisation), nullptr, w[k].data(),
                          w[k + 1].data());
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
  r.schedule.interpolation = Interpolation::kLinear;
  r.schedule.knots = knots;
  for (std::size_t k = 0; k < nk; ++k) r.schedule.speeds.emplace_back(w[k][0], w[k][1], w[k][2], w[k][3]);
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
    const auto row = std::min_element(flight.log.rows.begin(), flight.log.rows.end(), [&](const auto& a, const auto& b) {
      return std::abs(a.t - tk) < std::abs(b.t - tk);
    });
    if (row != flight.log.rows.end() && wp.target.position) {
      r.waypoint_miss = std::max(r.waypoint_miss, (row->s_E - *wp.target.position).norm());
    }
  }
  const bool pos_ok = r.position_miss <= options.position_tolerance && r.waypoint_miss <= options.position_tolerance;
  const bool att_ok = r.attitude_miss <= options.attitude_tolerance;
  const bool vel_ok = r.velocity_miss <= options.velocity_tolerance && r.angular_velocity_miss <= options.velocity_tolerance;
  r.reachable = pos_ok && att_ok && vel_ok;
  if (!r.reachable) {
    const std::string what = detail::message(
        "open-loop miss: position ", r.position_miss, " m (waypoints ", r.waypoint_miss, " m), attitude ",
        r.attitude_miss, " rad, velocity ", r.velocity_miss, " m/s, rate ", r.angular_velocity_miss,
        " rad/s; tolerances ", options.position_tolerance, " m, ", options.attitude_tolerance, " rad, ",
        options.velocity_tolerance, " m/s and rad/s");
    if (r.knots_at_upper + r.knots_at_lower > 0) {
      r.limiting = detail::message("rotor speed limits: ", r.knots_at_upper, " of ", 4 * nk,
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

TerminalJacobian terminalResidual(const DesignProblem& problem, const DesignOptions& options,
                                  const std::vector<Eigen::Vector4d>& speeds, int knot) {
  validateProblem(problem, options);
  const int n = options.intervals;
  const std::vector<double> knots = knotTimes(problem.duration, n);
  if (speeds.size() != knots.size()) {
    detail::throwInvalid("terminalResidual: ", speeds.size(), " rows of speeds for ", knots.size(), " knots");
  }
  if (knot < 0 || knot > n) detail::throwInvalid("terminalResidual: knot ", knot, " is not in 0 .. ", n);
  const Vehicle vehicle(problem.vehicle);
  TargetCost target{problem.target};
  target.target.position_weight = target.target.velocity_weight = target.target.attitude_weight =
      target.target.angular_velocity_weight = 1.0;
  TerminalJacobian out;
  withDesignMethod(options.integrator, [&](auto method) {
    using J = DefectJet;
    std::vector<Eigen::Matrix<J, 4, 1>> wj(speeds.size());
    for (std::size_t k = 0; k < speeds.size(); ++k) {
      for (int i = 0; i < 4; ++i) {
        wj[k](i) = J(speeds[k](i));
        if (static_cast<int>(k) == knot) wj[k](i).v(i) = 1.0;  // partials 0..3: this knot's speeds
      }
    }
    quad::QuadState<J> y{problem.start.X.template cast<J>(), problem.start.x.template cast<J>()};
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      quad::LinearRotorSpeeds<J> in;
      in.t0 = knots[k];
      in.t1 = knots[k + 1];
      in.w0 = wj[k];
      in.w1 = wj[k + 1];
      if (!quad::shootInterval(method, vehicle.j, in, y, knots[k], knots[k + 1], options.step)) {
        detail::throwInvalid("terminalResidual: the flight failed in interval ", k);
      }
    }
    J pose[kPose], vel[kVel], res[12];
    y.X.toParameters(pose);
    for (int i = 0; i < kVel; ++i) vel[i] = y.x(i);
    target(pose, vel, res);
    for (int i = 0; i < 12; ++i) {
      out.residual(i) = res[i].a;
      for (int j = 0; j < 4; ++j) out.d_knot(i, j) = res[i].v(j);
    }
  });
  return out;
}

DefectJacobian intervalDefect(const DesignProblem& problem, const DesignOptions& options, double t0, double t1,
                              const QuadState<double>& y0, const Eigen::Vector4d& w0, const Eigen::Vector4d& w1,
                              const QuadState<double>& y1) {
  validateProblem(problem, options);
  if (!(t1 > t0) || !std::isfinite(t0) || !std::isfinite(t1)) {
    detail::throwInvalid("intervalDefect: interval [", t0, ", ", t1, "] s is empty or not finite");
  }
  const Vehicle vehicle(problem.vehicle);
  std::array<double, kPose> pose0{}, pose1{};
  std::array<double, kVel> vel0{}, vel1{};
  quad::stateToBlocks(y0, pose0.data(), vel0.data());
  quad::stateToBlocks(y1, pose1.data(), vel1.data());
  const double* p[6] = {pose0.data(), vel0.data(), w0.data(), w1.data(), pose1.data(), vel1.data()};
  Eigen::Matrix<double, kDefect, kPose, Eigen::RowMajor> J0, J4;
  Eigen::Matrix<double, kDefect, kVel, Eigen::RowMajor> J1, J5;
  Eigen::Matrix<double, kDefect, kKnot, Eigen::RowMajor> J2, J3;
  double* jac[6] = {J0.data(), J1.data(), J2.data(), J3.data(), J4.data(), J5.data()};
  DefectJacobian out;
  withDesignMethod(options.integrator, [&](auto method) {
    const DefectJacobianCost<decltype(method)> cost(&vehicle, t0, t1, options.step, options.defect_weight);
    if (!cost.Evaluate(p, out.residual.data(), jac)) detail::throwInvalid("intervalDefect: the flight failed");
  });
  using Ambient = liedyn::detail::CeresAmbient<SO3xR3d>;
  out.d_tangent << J0 * Ambient::plusJacobian(y0.X), J1, J2, J3, J4 * Ambient::plusJacobian(y1.X), J5;
  return out;
}

}  // namespace liedyn::design
