// liedyn/problems/rigid_body.hpp — reference problems for the integrators.
//
// State: (R_EB in SO(3), Pi_B), Pi_B = J omega_B the body angular momentum.
// Body form (system.hpp): dR/dt = R hat(omega), omega = J^-1 Pi, and
//   free rigid body:  dPi/dt = Pi x omega                      (Euler, seed 000 eq 5.5a)
//   heavy top:        dPi/dt = Pi x omega + m g (R^T e3) x chi (fixed point at the origin,
//                                                              centre of mass at chi_B)
// with their invariants: energy, and the Casimir |Pi| (free body) or
// Pi . (R^T e3) (heavy top, the vertical angular momentum).
#pragma once

#include <Eigen/Core>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/system.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn::problems {

namespace detail {
inline void requirePositiveInertia(const Eigen::Vector3d& J, const char* who) {
  for (int i = 0; i < 3; ++i) {
    if (!(J(i) > 0.0) || !std::isfinite(J(i))) {
      liedyn::detail::throwInvalid(who, ": principal inertia J", i + 1, " = ", J(i),
                                   " must be positive and finite");
    }
  }
}
}  // namespace detail

/// Torque-free rigid body with principal inertia J (body frame).
template <typename Scalar = double>
struct FreeRigidBody {
  using Group = SO3<Scalar>;
  static constexpr int kVectorDim = 3;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  explicit FreeRigidBody(const Eigen::Vector3d& principal_inertia)
      : inertia(principal_inertia), inverse_inertia(principal_inertia.cwiseInverse()) {
    detail::requirePositiveInertia(principal_inertia, "FreeRigidBody");
  }

  Rates<Group, 3> rates(double /*t*/, const Group& /*R*/, const Vector3& Pi) const {
    const Vector3 omega = inverse_inertia.template cast<Scalar>().cwiseProduct(Pi);
    return {omega, Pi.cross(omega)};  // dR/dt = R hat(omega), dPi/dt = Pi x omega
  }

  /// No torque (the AttitudeModel interface of the LGVI, variational.hpp).
  Vector3 torque(double /*t*/, const Group& /*R*/) const { return Vector3::Zero(); }

  Scalar energy(const Vector3& Pi) const {
    return Scalar(0.5) * Pi.dot(inverse_inertia.template cast<Scalar>().cwiseProduct(Pi));
  }
  Scalar casimir(const Vector3& Pi) const { return Pi.norm(); }

  Eigen::Vector3d inertia;
  Eigen::Vector3d inverse_inertia;
};

/// Heavy top: rigid body with a fixed point, mass m, centre of mass at chi_B
/// from that point, in gravity g along -e3 of E.
template <typename Scalar = double>
struct HeavyTop {
  using Group = SO3<Scalar>;
  static constexpr int kVectorDim = 3;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  HeavyTop(const Eigen::Vector3d& principal_inertia, double mass, const Eigen::Vector3d& chi_B,
           double gravity)
      : inertia(principal_inertia),
        inverse_inertia(principal_inertia.cwiseInverse()),
        weight_arm(mass * gravity * chi_B) {
    detail::requirePositiveInertia(principal_inertia, "HeavyTop");
    if (!(mass > 0.0) || !(gravity >= 0.0) || !chi_B.allFinite()) {
      liedyn::detail::throwInvalid("HeavyTop: mass ", mass, " must be positive, gravity ", gravity,
                                   " non-negative and chi finite");
    }
  }

  /// Gravity torque in B: chi x (R^T (-m g e3)) = m g (R^T e3) x chi.
  Vector3 gravityTorque(const Group& R) const {
    const Vector3 up_B = R.inverse().act(Vector3::UnitZ());
    return up_B.cross(weight_arm.template cast<Scalar>());
  }

  Rates<Group, 3> rates(double /*t*/, const Group& R, const Vector3& Pi) const {
    const Vector3 omega = inverse_inertia.template cast<Scalar>().cwiseProduct(Pi);
    return {omega, Pi.cross(omega) + gravityTorque(R)};
  }

  /// The potential's moment (AttitudeModel interface of the LGVI).
  Vector3 torque(double /*t*/, const Group& R) const { return gravityTorque(R); }

  Scalar energy(const Group& R, const Vector3& Pi) const {
    const Vector3 omega = inverse_inertia.template cast<Scalar>().cwiseProduct(Pi);
    return Scalar(0.5) * Pi.dot(omega) + R.act(weight_arm.template cast<Scalar>()).z();
  }
  /// Pi . (R^T e3): the angular momentum about the vertical.
  Scalar casimir(const Group& R, const Vector3& Pi) const {
    return Pi.dot(R.inverse().act(Vector3::UnitZ()));
  }

  Eigen::Vector3d inertia;
  Eigen::Vector3d inverse_inertia;
  Eigen::Vector3d weight_arm;  ///< m g chi_B
};

/// The free-rigid-body test case: J = diag(2, 1, 2/3),
/// Pi0 = (cos 1.1, 0, sin 1.1), R0 = I.
inline FreeRigidBody<> referenceFreeBody() { return FreeRigidBody<>(Eigen::Vector3d(2.0, 1.0, 2.0 / 3.0)); }
inline State<SO3d, 3> referenceFreeBodyState() {
  return {SO3d(), Eigen::Vector3d(std::cos(1.1), 0.0, std::sin(1.1))};
}

/// A heavy top (J = diag(1, 1, 0.4) kg m^2, m = 1 kg, chi = 0.5 e3 m, g = 9.81)
/// started tilted 0.3 rad and spinning about its axis (Pi3 = 3).
inline HeavyTop<> referenceHeavyTop() {
  return HeavyTop<>(Eigen::Vector3d(1.0, 1.0, 0.4), 1.0, Eigen::Vector3d(0.0, 0.0, 0.5), 9.81);
}
inline State<SO3d, 3> referenceHeavyTopState() {
  return {SO3d::exp(Eigen::Vector3d(0.3, 0.0, 0.0)), Eigen::Vector3d(0.0, 0.5, 3.0)};
}

/// The intermediate-axis (Dzhanibekov) instability: rotation about the axis of
/// the middle principal moment, perturbed by 1e-3 on the others. Pi flips
/// sign roughly periodically; energy and |Pi| are conserved.
inline FreeRigidBody<> dzhanibekovBody() { return FreeRigidBody<>(Eigen::Vector3d(1.0, 2.0, 3.0)); }
inline State<SO3d, 3> dzhanibekovState() {
  return {SO3d(), Eigen::Vector3d(1e-3, 2.0, 1e-3)};
}

}  // namespace liedyn::problems
