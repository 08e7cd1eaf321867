// liedyn/integrate/variational.hpp — the Lie group variational integrator
// (LGVI) of the rigid body.
//
// Lee, Leok & McClamroch (2005), "A Lie group variational integrator for the
// attitude dynamics of a rigid body with applications to the 3D pendulum",
// IEEE CCA; (2007), "Lie group variational integrators for the full body
// problem", CMAME 196, eqs (29)-(32). With the nonstandard inertia
// J_d = tr(J)/2 I - J, a body torque M(t, R) (a potential's moment or an
// external torque; with external torques this is the discrete
// Lagrange-d'Alembert principle, the torque split half to each end of the
// step), and F_k = R_k^T R_{k+1}:
//   h hat(Pi_k + h/2 M_k) = F_k J_d - J_d F_k^T            (implicit in F_k)
//   R_{k+1} = R_k F_k
//   Pi_{k+1} = F_k^T Pi_k + h/2 F_k^T M_k + h/2 M_{k+1}.
// With F = exp(hat(f)) the implicit equation is, exactly,
//   a := h Pi_k + h^2/2 M_k = A(|f|) J f + B(|f|) f x J f,
//   A = sin t / t = S C,  B = (1 - cos t)/t^2 = S^2/2   (so3_kernels.hpp),
// since hat(f) J_d + J_d hat(f) = hat(J f) and
// hat(f)^2 J_d - J_d hat(f)^2 = hat(f x J f). It is solved by Newton's
// method with the analytic Jacobian
//   dr/df = A J + B (hat(f) J - hat(J f)) + 2 A'(z) (J f) f^T + 2 B'(z) (f x J f) f^T,
// z = |f|^2, from f = h J^-1 Pi_k; 2-3 iterations reach |r| <= 1e-14 |a|.
// Without torque the update of Pi is an exact rotation, so |Pi| is
// conserved to round-off; the energy error stays bounded (symplectic).
//
// The model provides: Eigen::Vector3d inertia (principal moments) and
//   Eigen::Vector3d torque(double t, const SO3d& R) const   (body frame).
#pragma once

#include <cmath>

#include <ceres/jet.h>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/integrator.hpp"
#include "liedyn/lie/so3.hpp"
#include "liedyn/lie/so3xr3.hpp"

namespace liedyn {

/// Newton tolerance of the LGVI's implicit equation, relative to |a|:
/// 50 eps, a few ulps above the round-off floor of evaluating the residual.
inline constexpr double kLgviNewtonTolerance = 1e-14;
inline constexpr int kLgviMaxNewtonIterations = 20;

template <typename M>
concept AttitudeModel = requires(const M& m, double t, const SO3d& R) {
  { m.inertia } -> std::convertible_to<Eigen::Vector3d>;
  { m.torque(t, R) } -> std::convertible_to<Eigen::Vector3d>;
};

class Lgvi {
 public:
  static constexpr int kOrder = 2;
  static constexpr bool kHasErrorEstimate = false;
  static constexpr const char* kName = "LGVI";
  using StateT = State<SO3d, 3>;  ///< (R_EB, Pi_B)

  /// The implicit part: F = exp(f) solving h hat(Pi + h/2 M) = F J_d - J_d F^T.
  struct AttitudeStepResult {
    SO3d F;
    int iterations;
  };
  AttitudeStepResult implicitF(const Eigen::Vector3d& J, const Eigen::Vector3d& Pi,
                               const Eigen::Vector3d& M0, double h, double t,
                               long long step_index) {
    const Eigen::Vector3d a = h * Pi + (0.5 * h * h) * M0;  // a ← h Pi_k + h²/2 M_k
    Eigen::Vector3d f = h * Pi.cwiseQuotient(J);             // f⁰ ← h J⁻¹ Pi_k
    const double a_norm = a.norm();
    int it = 0;
    for (;; ++it) {
      Eigen::Matrix3d jac;
      const Eigen::Vector3d r = residualAndJacobian(J, f, a, &jac);  // r(f) = A J f + B f×Jf − a
      const double residual = r.norm();
      if (residual <= kLgviNewtonTolerance * a_norm || residual == 0.0) break;
      if (it == kLgviMaxNewtonIterations || !std::isfinite(residual)) {
        detail::throwIntegration(kName, ": Newton's method did not converge at step ", step_index,
                                 " (t = ", t, ", h = ", h, "): |residual| = ", residual,
                                 " after ", it, " iterations, |a| = ", a_norm);
      }
      f -= jac.partialPivLu().solve(r);  // f ← f − (∂r/∂f)⁻¹ r
    }
    stats_.newton_iterations += it;
    return {SO3d::exp(f), it};
  }

  /// One step; `step_index` only labels the error message.
  template <AttitudeModel Model>
  StateT step(const Model& model, double t, const StateT& y, double h,
              long long step_index = -1) {
    const Eigen::Vector3d J = model.inertia;
    const Eigen::Vector3d M0 = model.torque(t, y.X);
    const SO3d F = implicitF(J, y.x, M0, h, t, step_index).F;    // F_k = exp(f)
    const SO3d R1 = y.X * F;                                      // R_{k+1} = R_k F_k
    const Eigen::Vector3d M1 = model.torque(t + h, R1);
    const SO3d Finv = F.inverse();
    const Eigen::Vector3d Pi1 = Finv.act(y.x + 0.5 * h * M0) + 0.5 * h * M1;  // Π_{k+1}
    ++stats_.steps;
    stats_.exps += 1;
    stats_.rhs_evaluations += 1;
    return {R1, Pi1};
  }

  /// From t0 to tf with steps of h; observer(t, y) at t0 and after each step.
  template <AttitudeModel Model, typename Observer>
  StateT integrate(const Model& model, StateT y, double t0, double tf, double h,
                   Observer&& observer) {
    if (!(h > 0.0) || !(tf >= t0)) {
      detail::throwInvalid(kName, ": need h > 0 and tf >= t0, got h = ", h, ", t0 = ", t0,
                           ", tf = ", tf);
    }
    observer(t0, y);
    detail::forEachStep(t0, tf, h, [&](long long k, double t, double t_next) {
      y = step(model, t, y, t_next - t, k);
      observer(t_next, y);
    });
    return y;
  }
  template <AttitudeModel Model>
  StateT integrate(const Model& model, const StateT& y, double t0, double tf, double h) {
    return integrate(model, y, t0, tf, h, [](double, const StateT&) {});
  }

  const StepStats& stats() const { return stats_; }

  /// r(f) = A J f + B f x J f - a and its Jacobian (see the header comment).
  static Eigen::Vector3d residualAndJacobian(const Eigen::Vector3d& J, const Eigen::Vector3d& f,
                                             const Eigen::Vector3d& a, Eigen::Matrix3d* jac) {
    // S, C and their derivatives in y = |f|^2/4 from the same kernels as exp:
    // a one-partial Jet through the polynomial gives dS/dy, dC/dy exactly.
    using D1 = ceres::Jet<double, 1>;
    const double z = f.squaredNorm();
    const detail::HalfAngle<D1> h = detail::halfAngle<D1>(D1(z, 0));  // derivative wrt z
    const double A = h.sinc.a * h.cos.a;
    const double B = 0.5 * h.sinc.a * h.sinc.a;
    const double dA = h.sinc.v[0] * h.cos.a + h.sinc.a * h.cos.v[0];  // dA/dz
    const double dB = h.sinc.a * h.sinc.v[0];                         // dB/dz
    const Eigen::Vector3d Jf = J.cwiseProduct(f);
    const Eigen::Vector3d fxJf = f.cross(Jf);
    if (jac != nullptr) {
      const Eigen::Matrix3d Jm = J.asDiagonal();
      *jac = A * Jm + B * (SO3d::hat(f) * Jm - SO3d::hat(Jf)) +
             (2.0 * dA) * Jf * f.transpose() + (2.0 * dB) * fxJf * f.transpose();
    }
    return A * Jf + B * fxJf - a;
  }

 private:
  StepStats stats_;
};

/// A rigid body with forces for LgviRigidBody: mass, principal inertia, and
/// forceAndTorque(t, X, x) -> (force in E, torque in B) at X = (R, s),
/// x = (v_E, omega_B), without the gyroscopic term.
template <typename M>
concept RigidBodyModel = requires(const M& m, double t, const SO3xR3d& X,
                                  const Eigen::Matrix<double, 6, 1>& x) {
  { m.mass() } -> std::convertible_to<double>;
  { m.inertia() } -> std::convertible_to<Eigen::Vector3d>;
  { m.forceAndTorque(t, X, x) };
};

/// The LGVI of a rigid body in SO(3) x R^3 (Lee, Leok & McClamroch 2007,
/// eqs (29)-(32)) with external forces by the discrete Lagrange-d'Alembert
/// principle: the attitude as in Lgvi, the translation by velocity Verlet
///   s_{k+1} = s_k + h v_k + h^2/(2m) f_k,
///   v_{k+1} = v_k + h/(2m) (f_k + f_{k+1}).
/// Forces that depend on the velocities (feedback control, drag) are
/// evaluated at the end of the step with the predicted velocities
/// v_k + h f_k/m and omega from Pi_k + h M_k, which keeps the method second
/// order (tested) at the cost of exact symplecticity for such forces.
/// State: (X = (R, s), x = (v_E, omega_B)), as the quadcopter's.
class LgviRigidBody {
 public:
  static constexpr int kOrder = 2;
  static constexpr bool kHasErrorEstimate = false;
  static constexpr const char* kName = "LGVI (rigid body, velocity Verlet)";
  using StateT = State<SO3xR3d, 6>;

  template <RigidBodyModel Model>
  StateT step(const Model& model, double t, const StateT& y, double h, long long k = -1) {
    const double m = model.mass();
    const Eigen::Vector3d J = model.inertia();
    const auto [f0, M0] = model.forceAndTorque(t, y.X, y.x);
    const Eigen::Vector3d Pi0 = J.cwiseProduct(y.x.tail<3>());
    // attitude: the implicit step of Lgvi with the torque M0 at the start
    const Lgvi::AttitudeStepResult att = attitude_.implicitF(J, Pi0, M0, h, t, k);
    const SO3d R1 = y.X.rotation() * att.F;                                        // R_{k+1} = R_k F_k
    const Eigen::Vector3d s1 = y.X.translation() + h * y.x.head<3>() + (0.5 * h * h / m) * f0;
    const StateT predicted{SO3xR3d(R1, s1),
                           (Eigen::Matrix<double, 6, 1>() << y.x.head<3>() + (h / m) * f0,
                            (att.F.inverse().act(Pi0 + h * M0)).cwiseQuotient(J))
                               .finished()};
    const auto [f1, M1] = model.forceAndTorque(t + h, predicted.X, predicted.x);
    const Eigen::Vector3d v1 = y.x.head<3>() + (0.5 * h / m) * (f0 + f1);           // velocity Verlet
    const Eigen::Vector3d Pi1 = att.F.inverse().act(Pi0 + 0.5 * h * M0) + 0.5 * h * M1;  // Π_{k+1}
    ++stats_.steps;
    stats_.rhs_evaluations += 2;
    stats_.exps += 1;
    stats_.newton_iterations = attitude_.stats().newton_iterations;
    StateT out{SO3xR3d(R1, s1), Eigen::Matrix<double, 6, 1>()};
    out.x << v1, Pi1.cwiseQuotient(J);
    return out;
  }

  template <RigidBodyModel Model, typename Observer>
  StateT integrate(const Model& model, StateT y, double t0, double tf, double h, Observer&& observer) {
    if (!(h > 0.0) || !(tf >= t0)) {
      detail::throwInvalid(kName, ": need h > 0 and tf >= t0, got h = ", h, ", t0 = ", t0, ", tf = ", tf);
    }
    observer(t0, y);
    detail::forEachStep(t0, tf, h, [&](long long k, double t, double t_next) {
      y = step(model, t, y, t_next - t, k);
      observer(t_next, y);
    });
    return y;
  }
  template <RigidBodyModel Model>
  StateT integrate(const Model& model, const StateT& y, double t0, double tf, double h) {
    return integrate(model, y, t0, tf, h, [](double, const StateT&) {});
  }

  const StepStats& stats() const { return stats_; }

 private:
  Lgvi attitude_;
  StepStats stats_;
};

}  // namespace liedyn
