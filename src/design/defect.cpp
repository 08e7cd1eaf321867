// The Jet part of open-loop design (docs/open-loop-design.md, design.hpp):
// the one translation unit of liedyn::design with ceres::Jet through the
// integrators. One Jet size, DefectJet (the 14 partials that enter an
// interval's integration non-trivially: the start attitude's tangent 3, the
// start rate 3, two control blocks 4 + 4), for the defects (one flight for a
// linear interval, two for a bspline one or with drag) and for the
// single-shooting derivative check. The vehicle parameters stay double
// (QuadcopterSystem<Input, Jet, double>).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <ceres/ceres.h>

#include "internal.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/integrate/commutator_free.hpp"
#include "liedyn/integrate/registry.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/lie/ceres_manifold.hpp"
#include "liedyn/quad/shooting.hpp"

namespace liedyn::design {

using namespace internal;

namespace {

/// The partials carried through the integrator: the start attitude's
/// tangent 3 and rate 3 and two control blocks 4 + 4 (the start position and,
/// without drag, velocity enter analytically, and the next interval's state
/// does not enter it; DefectJacobianCost). Slots in the Jet:
constexpr int kSlotRotation = 0, kSlotVelocity = 0 /* second flight, with drag */, kSlotRate = 3, kSlotControls = 6;
constexpr int kFlowPartials = 3 + 3 + kKnot + kKnot;  // 14
using DefectJet = ceres::Jet<double, kFlowPartials>;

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

/// Phi in DefectJet: the model with double vehicle parameters (every
/// parameter product Jet x double, no drag term when D = 0;
/// QuadcopterSystem's third template parameter) integrated as
/// quad::shootInterval does, from y at t0 to t1 in equal steps of at most h.
template <typename Method>
bool shootJet(Method& method, const VehicleParams& params, PieceSpeeds<DefectJet> input,
              quad::QuadState<DefectJet>& y, double t0, double t1, double h) {
  const double step = (t1 - t0) / static_cast<double>(quad::shootingSteps(t0, t1, h));
  try {
    const quad::QuadcopterSystem<PieceSpeeds<DefectJet>, DefectJet, double> sys(params, std::move(input));
    return method.solve(sys, y, t0, t1, step).ok();
  } catch (...) {  // an invalid vehicle: reported by the caller's own validation
    return false;
  }
}

/// weight (y_b (-) Phi(y_a; w_k, w_k+1)): the continuity defect of a
/// linear shooting interval [ta, tb] in knot interval [t0, t1]
/// (quad/shooting.hpp) in double: the functor of the NumericDiff path.
template <typename Method>
struct DefectCost {
  const VehicleParams* vehicle;
  double t0, t1, ta, tb, h, weight;

  bool operator()(const double* pose0, const double* vel0, const double* w0, const double* w1, const double* pose1,
                  const double* vel1, double* residual) const {
    quad::QuadState<double> y = quad::stateFromBlocks(pose0, vel0);
    PieceSpeeds<double> input;
    input.t0 = t0;
    input.t1 = t1;
    input.c[0] = Eigen::Map<const Eigen::Vector4d>(w0);
    input.c[1] = Eigen::Map<const Eigen::Vector4d>(w1);
    Method method;
    if (!quad::shootInterval(method, *vehicle, input, y, ta, tb, h)) return false;
    Eigen::Map<Eigen::Matrix<double, kDefect, 1>> out(residual);
    out = quad::stateDefect(y, quad::stateFromBlocks(pose1, vel1)) * weight;
    return true;
  }
};

/// The defect of one shooting interval with its Jacobians assembled by hand
/// (the AutoDiff path), for a schedule whose interval reads nc control
/// values (linear: w_k, w_k+1; bspline: P_k .. P_k+3). Parameter blocks:
/// y_a's pose and velocities, the nc control blocks, y_b's pose and
/// velocities. d = (log(R_b^-1 R_Phi), s_Phi - s_b, v_Phi - v_b,
/// omega_Phi - omega_b), Phi = Phi(y_a) over [ta, tb].
///  - w.r.t. the start attitude (R_a exp(delta), delta = 0), omega_a and two
///    control blocks: ceres::Jet<double, 14> through the integrator
///    (partials 0..2, 3..5, 6..13). One flight for a linear interval, two
///    for a bspline one (the second for P_k+2, P_k+3).
///  - w.r.t. the start position and velocity: analytic. The model is
///    invariant under translation (no load depends on s_E), so d Phi/d s_a
///    moves s_Phi by the same amount and nothing else; without drag (D = 0,
///    and the design has no wind) no load depends on v_E either, and every
///    design method advances s additively on SO3xR3 (s_n+1 = s_n + h sum_i
///    b_i v_i, v_i = v_n + ...: the R^3 factor is abelian), so d s_Phi/d v_a
///    = (tb - ta) I, d v_Phi/d v_a = I, and R, omega do not depend on v_a.
///    With drag, v_a's three partials go through the integrator in a second
///    flight (slots 0..2).
///  - w.r.t. y_b (right perturbation Y_b exp(e)): analytic, d log(exp(-e_R)
///    R_b^-1 R_Phi)/de_R = -Jl^-1(d_R) (SO3::rminus's J_out_x), -I for the
///    translation and the velocities.
/// Ceres wants the Jacobian of a pose block in its 7 ambient parameters; it
/// multiplies it by the manifold's PlusJacobian, and J_delta MinusJacobian(x)
/// PlusJacobian(x) = J_delta (MinusJacobian is PlusJacobian's left inverse,
/// lie/ceres_manifold.hpp), so the block's ambient Jacobian is J_delta
/// MinusJacobian(x). Residual-only evaluations integrate in double.
/// Checked column by column against central differences by the tests
/// (intervalDefect), with and without drag.
template <typename Method>
class DefectJacobianCost final : public ceres::CostFunction {
 public:
  DefectJacobianCost(const VehicleParams* vehicle, Interpolation interpolation, double t0, double t1, double ta,
                     double tb, double h, double weight)
      : vehicle_(vehicle), interpolation_(interpolation), nc_(PieceSpeeds<double>::controls(interpolation)),
        drag_(vehicle->linear_drag.cwiseAbs().maxCoeff() > 0.0), t0_(t0), t1_(t1), ta_(ta), tb_(tb), h_(h),
        weight_(weight) {
    set_num_residuals(kDefect);
    std::vector<int32_t>& sizes = *mutable_parameter_block_sizes();
    sizes = {kPose, kVel};
    for (int j = 0; j < nc_; ++j) sizes.push_back(kKnot);
    sizes.push_back(kPose);
    sizes.push_back(kVel);
  }

  bool Evaluate(double const* const* p, double* residual, double** jacobians) const override {
    const int b_pose1 = 2 + nc_, b_vel1 = 3 + nc_;
    const quad::QuadState<double> y0 = quad::stateFromBlocks(p[0], p[1]);
    const quad::QuadState<double> y1 = quad::stateFromBlocks(p[b_pose1], p[b_vel1]);
    Eigen::Map<Eigen::Matrix<double, kDefect, 1>> out(residual);
    bool flow = false;
    for (int b = 0; jacobians != nullptr && b < b_pose1; ++b) flow = flow || jacobians[b] != nullptr;
    // columns: the start's tangent (rotation 0..2, position 3..5, velocity 6..8, rate 9..11)
    Eigen::Matrix<double, kDefect, kPoseTangent + kVel> J_state = Eigen::Matrix<double, kDefect, 12>::Zero();
    Eigen::Matrix<double, kDefect, Eigen::Dynamic> J_ctrl(kDefect, kKnot * nc_);
    if (!flow) {
      quad::QuadState<double> y = y0;
      Method method;
      if (!quad::shootInterval(method, *vehicle_, pieceOf<double>(p, -1), y, ta_, tb_, h_)) return false;
      out = quad::stateDefect(y, y1) * weight_;
      if (jacobians == nullptr) return true;
    } else {
      using J = DefectJet;
      const quad::QuadState<J> Y1{y1.X.template cast<J>(), y1.x.template cast<J>()};
      const int passes = std::max((nc_ + 1) / 2, drag_ ? 2 : 1);
      for (int pass = 0; pass < passes; ++pass) {
        quad::QuadState<J> y{y0.X.template cast<J>(), y0.x.template cast<J>()};
        if (pass == 0) {
          Eigen::Quaternion<J> dq(J(1.0), J(0.0, 0), J(0.0, 1), J(0.0, 2));  // exp(delta_R) to first order
          dq.vec() *= J(0.5);
          const Eigen::Quaternion<J> q = y0.X.rotation().quaternion().template cast<J>() * dq;
          y.X = SO3xR3<J>::fromRotationTranslationUnchecked(SO3<J>::fromQuaternionUnchecked(q),
                                                            y0.X.translation().template cast<J>());
          for (int i = 0; i < 3; ++i) y.x(3 + i) = J(y0.x(3 + i), kSlotRate + i);
        } else if (drag_) {
          for (int i = 0; i < 3; ++i) y.x(i) = J(y0.x(i), kSlotVelocity + i);
        }
        Method method;
        if (!shootJet(method, *vehicle_, pieceOf<J>(p, pass), y, ta_, tb_, h_)) return false;
        const Eigen::Matrix<J, kDefect, 1> d = quad::stateDefect(y, Y1);
        const int cols = std::max(0, std::min(2, nc_ - 2 * pass)) * kKnot;
        for (int i = 0; i < kDefect; ++i) {
          if (pass == 0) {
            out(i) = weight_ * d(i).a;
            J_state.row(i).segment<3>(0) = weight_ * d(i).v.template segment<3>(kSlotRotation).transpose();
            J_state.row(i).segment<3>(9) = weight_ * d(i).v.template segment<3>(kSlotRate).transpose();
          } else if (pass == 1 && drag_) {
            J_state.row(i).segment<3>(6) = weight_ * d(i).v.template segment<3>(kSlotVelocity).transpose();
          }
          if (cols > 0) {
            J_ctrl.row(i).segment(2 * pass * kKnot, cols) = weight_ * d(i).v.segment(kSlotControls, cols).transpose();
          }
        }
      }
      // the translation-invariant and (without drag) velocity-linear part
      J_state.block<3, 3>(3, 3) = weight_ * Eigen::Matrix3d::Identity();
      if (!drag_) {
        J_state.block<3, 3>(3, 6) = weight_ * (tb_ - ta_) * Eigen::Matrix3d::Identity();
        J_state.block<3, 3>(6, 6) = weight_ * Eigen::Matrix3d::Identity();
      }
      if (!out.allFinite() || !J_state.allFinite() || !J_ctrl.allFinite()) return false;
    }
    using Rows = Eigen::Matrix<double, kDefect, Eigen::Dynamic, Eigen::RowMajor>;
    const auto put = [&](int block, int cols, const Eigen::MatrixXd& M) {
      if (jacobians[block] != nullptr) Eigen::Map<Rows>(jacobians[block], kDefect, cols) = M;
    };
    if (flow) {
      put(0, kPose, J_state.leftCols<kPoseTangent>() * liedyn::detail::CeresAmbient<SO3xR3d>::minusJacobian(y0.X));
      put(1, kVel, J_state.rightCols<kVel>());
      for (int j = 0; j < nc_; ++j) put(2 + j, kKnot, J_ctrl.middleCols(kKnot * j, kKnot));
    }
    if (jacobians[b_pose1] != nullptr || jacobians[b_vel1] != nullptr) {
      const Eigen::Vector3d d_R = out.head<3>() / weight_;
      Eigen::Matrix<double, kDefect, kPoseTangent> J_pose1 = Eigen::Matrix<double, kDefect, kPoseTangent>::Zero();
      J_pose1.topLeftCorner<3, 3>() = -weight_ * SO3d::leftJacobianInverseUnchecked(d_R);
      J_pose1.block<3, 3>(3, 3) = -weight_ * Eigen::Matrix3d::Identity();
      Eigen::Matrix<double, kDefect, kVel> J_vel1 = Eigen::Matrix<double, kDefect, kVel>::Zero();
      J_vel1.bottomRows<kVel>() = -weight_ * Eigen::Matrix<double, kVel, kVel>::Identity();
      put(b_pose1, kPose, J_pose1 * liedyn::detail::CeresAmbient<SO3xR3d>::minusJacobian(y1.X));
      put(b_vel1, kVel, J_vel1);
    }
    return true;
  }

 private:
  /// The interval's input; in DefectJet (pass >= 0) control blocks 2 pass
  /// and 2 pass + 1 carry partials kSlotControls + 0..3 and + 4..7, the others none.
  template <typename T>
  PieceSpeeds<T> pieceOf(double const* const* p, int pass) const {
    PieceSpeeds<T> in;
    in.t0 = t0_;
    in.t1 = t1_;
    in.interpolation = interpolation_;
    for (int j = 0; j < nc_; ++j) {
      for (int i = 0; i < kKnot; ++i) {
        if constexpr (std::is_same_v<T, double>) {
          in.c[static_cast<std::size_t>(j)](i) = p[2 + j][i];
        } else {
          const int slot = j - 2 * pass;
          in.c[static_cast<std::size_t>(j)](i) =
              slot == 0 || slot == 1 ? T(p[2 + j][i], kSlotControls + kKnot * slot + i) : T(p[2 + j][i]);
        }
      }
    }
    return in;
  }

  const VehicleParams* vehicle_;
  Interpolation interpolation_;
  int nc_;
  bool drag_;
  double t0_, t1_, ta_, tb_, h_, weight_;
};

}  // namespace

const std::vector<std::string>& designIntegrators() {
  static const std::vector<std::string> names{"lie-euler", "rkmk4", "cf4"};
  return names;
}

ceres::CostFunction* internal::makeDefectCost(const VehicleParams* vehicle, std::string_view method,
                                              Interpolation interpolation, double t0, double t1, double ta, double tb,
                                              double h, double weight, bool numeric) {
  return withDesignMethod(method, [&](auto m) -> ceres::CostFunction* {
    using M = decltype(m);
    if (numeric) {
      if (interpolation != Interpolation::kLinear) {
        detail::throwInvalid("design: numeric_diff supports linear schedules only, not ", toString(interpolation));
      }
      return new ceres::NumericDiffCostFunction<DefectCost<M>, ceres::CENTRAL, kDefect, kPose, kVel, kKnot, kKnot,
                                                kPose, kVel>(new DefectCost<M>{vehicle, t0, t1, ta, tb, h, weight});
    }
    return new DefectJacobianCost<M>(vehicle, interpolation, t0, t1, ta, tb, h, weight);
  });
}

TerminalJacobian terminalResidual(const DesignProblem& problem, const DesignOptions& options,
                                  const std::vector<Eigen::Vector4d>& speeds, int knot) {
  validateProblem(problem, options);
  const int n = options.intervals;
  if (speeds.size() != static_cast<std::size_t>(n) + 1) {
    detail::throwInvalid("terminalResidual: ", speeds.size(), " rows of speeds for ", n + 1, " knots");
  }
  if (knot < 0 || knot > n) detail::throwInvalid("terminalResidual: knot ", knot, " is not in 0 .. ", n);
  const auto knotTime = [&](int k) { return k == n ? problem.duration : problem.duration * k / n; };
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
    for (int k = 0; k < n; ++k) {
      PieceSpeeds<J> in;
      in.t0 = knotTime(k);
      in.t1 = knotTime(k + 1);
      in.c[0] = wj[static_cast<std::size_t>(k)];
      in.c[1] = wj[static_cast<std::size_t>(k) + 1];
      if (!shootJet(method, problem.vehicle, in, y, in.t0, in.t1, options.step)) {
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

DefectJacobianN intervalDefect(const DesignProblem& problem, const DesignOptions& options, double t0, double t1,
                               double ta, double tb, const QuadState<double>& y0,
                               const std::vector<Eigen::Vector4d>& controls, const QuadState<double>& y1) {
  validateProblem(problem, options);
  if (!(t1 > t0) || !std::isfinite(t0) || !std::isfinite(t1)) {
    detail::throwInvalid("intervalDefect: interval [", t0, ", ", t1, "] s is empty or not finite");
  }
  if (!(ta >= t0 && tb > ta && tb <= t1)) {
    detail::throwInvalid("intervalDefect: [", ta, ", ", tb, "] s is not a nonempty part of [", t0, ", ", t1, "] s");
  }
  const int nc = PieceSpeeds<double>::controls(options.interpolation);
  if (static_cast<int>(controls.size()) != nc) {
    detail::throwInvalid("intervalDefect: ", toString(options.interpolation), " reads ", nc, " control blocks, given ",
                         controls.size());
  }
  std::array<double, kPose> pose0{}, pose1{};
  std::array<double, kVel> vel0{}, vel1{};
  quad::stateToBlocks(y0, pose0.data(), vel0.data());
  quad::stateToBlocks(y1, pose1.data(), vel1.data());
  std::vector<const double*> p{pose0.data(), vel0.data()};
  for (const Eigen::Vector4d& c : controls) p.push_back(c.data());
  p.push_back(pose1.data());
  p.push_back(vel1.data());
  using Rows = Eigen::Matrix<double, kDefect, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<Rows> J;
  J.emplace_back(kDefect, kPose);
  J.emplace_back(kDefect, kVel);
  for (int j = 0; j < nc; ++j) J.emplace_back(kDefect, kKnot);
  J.emplace_back(kDefect, kPose);
  J.emplace_back(kDefect, kVel);
  std::vector<double*> jac;
  for (Rows& m : J) jac.push_back(m.data());
  DefectJacobianN out;
  withDesignMethod(options.integrator, [&](auto method) {
    const DefectJacobianCost<decltype(method)> cost(&problem.vehicle, options.interpolation, t0, t1, ta, tb,
                                                    options.step, options.defect_weight);
    if (!cost.Evaluate(p.data(), out.residual.data(), jac.data())) {
      detail::throwInvalid("intervalDefect: the flight failed");
    }
  });
  using Ambient = liedyn::detail::CeresAmbient<SO3xR3d>;
  out.d_tangent.resize(kDefect, kPoseTangent + kVel + kKnot * nc + kPoseTangent + kVel);
  out.d_tangent.leftCols<kPoseTangent>() = J[0] * Ambient::plusJacobian(y0.X);
  out.d_tangent.middleCols<kVel>(kPoseTangent) = J[1];
  for (int j = 0; j < nc; ++j) out.d_tangent.middleCols<kKnot>(kPoseTangent + kVel + kKnot * j) = J[2 + j];
  out.d_tangent.middleCols<kPoseTangent>(kPoseTangent + kVel + kKnot * nc) =
      J[2 + nc] * Ambient::plusJacobian(y1.X);
  out.d_tangent.rightCols<kVel>() = J[3 + nc];
  return out;
}

DefectJacobian intervalDefect(const DesignProblem& problem, const DesignOptions& options, double t0, double t1,
                              const QuadState<double>& y0, const Eigen::Vector4d& w0, const Eigen::Vector4d& w1,
                              const QuadState<double>& y1) {
  DesignOptions linear = options;
  linear.interpolation = Interpolation::kLinear;
  const DefectJacobianN j = intervalDefect(problem, linear, t0, t1, t0, t1, y0, {w0, w1}, y1);
  DefectJacobian out;
  out.residual = j.residual;
  out.d_tangent = j.d_tangent;
  return out;
}

}  // namespace liedyn::design
