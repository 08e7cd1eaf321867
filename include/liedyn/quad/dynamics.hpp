// liedyn/quad/dynamics.hpp — the quadcopter of both seeds as a body-form
// system on SO(3) x R^3 for every integrator (integrate/system.hpp).
//
// Configuration X = (R_EB, s_E) in SO3xR3 (seed 000 §5.1.2; seed 001's
// Q = R^3 x SO(3)); vector part x = (v_E, omega_B). With c_i the rotor
// thrusts, c_Sigma = sum c_i and n the body torque (mixer.hpp):
//   ds_E/dt  = v_E                                              (seed 000 eq 5.15a)
//   dv_E/dt  = (c_Sigma/m) R e3 - |g| e3 - R D R^T v_E / m      (5.15b, plus linear drag D)
//   dR/dt    = R hat(omega_B)                                   (5.15c, 001 eq 63)
//   domega_B/dt = J^-1 (n - omega_B x J omega_B)                (5.15d, Euler's law 5.5a)
// Seed 001's eqs (50)-(52) drop omega x J omega (docs/seed-errata.md);
// `Gyroscopic::kOmitted` reproduces them for comparison, nothing else.
//
// The input is a callable thrusts(t, X, x) -> rotor thrusts c (4); helpers
// turn signed rotor speeds (seed 001) or a wrench (c_Sigma, n) into thrusts.
#pragma once

#include <utility>

#include <Eigen/Core>

#include "liedyn/integrate/system.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "liedyn/quad/mixer.hpp"
#include "liedyn/quad/params.hpp"

namespace liedyn::quad {

enum class Gyroscopic { kIncluded, kOmitted };

/// Thrusts of signed rotor speeds phi_dot (rad/s, + counter-clockwise):
/// c_i = spin_i k2 |phi_dot_i| phi_dot_i (seed 001 eqs 3-6). A rotor turned
/// against its own direction pushes down, as the seed says.
template <typename Scalar>
Eigen::Matrix<Scalar, 4, 1> thrustsFromRotorSpeeds(const VehicleParams& p,
                                                   const Eigen::Matrix<Scalar, 4, 1>& phi_dot) {
  using std::abs;
  Eigen::Matrix<Scalar, 4, 1> c;
  for (int i = 0; i < 4; ++i) c(i) = (p.rotors[i].spin * p.k2) * abs(phi_dot(i)) * phi_dot(i);
  return c;
}

template <typename Input, typename Scalar = double>
class QuadcopterSystem {
 public:
  using Group = SO3xR3<Scalar>;
  static constexpr int kVectorDim = 6;  ///< (v_E, omega_B)
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  QuadcopterSystem(const VehicleParams& params, Input input,
                   Gyroscopic gyroscopic = Gyroscopic::kIncluded)
      : params_(params), mixer_(params), input_(std::move(input)), gyroscopic_(gyroscopic) {
    params_.validate();
  }

  Rates<Group, 6> rates(double t, const Group& X, const Vector6& x) const {
    const Eigen::Matrix<Scalar, 4, 1> c = input_(t, X, x);
    const Eigen::Matrix<Scalar, 4, 1> w = mixer_.allocation().template cast<Scalar>() * c;  // 5.12
    return ratesFromWrench(X, x, w(0), w.template tail<3>());
  }

  /// The right-hand side for a given collective thrust and body torque.
  Rates<Group, 6> ratesFromWrench(const Group& X, const Vector6& x, const Scalar& c_sigma,
                                  const Vector3& n) const {
    const SO3<Scalar>& R = X.rotation();
    const Vector3 v = x.template head<3>(), omega = x.template tail<3>();
    const Vector3 J = params_.inertia.template cast<Scalar>();
    const Scalar m(params_.mass);
    Vector3 accel = (c_sigma / m) * R.act(Vector3::UnitZ());                    // (c/m) R e3
    accel.z() -= Scalar(params_.gravity);                                       // - |g| e3
    if (!params_.linear_drag.isZero()) {
      const Vector3 v_B = R.inverse().act(v);
      accel -= R.act(params_.linear_drag.template cast<Scalar>().cwiseProduct(v_B)) / m;  // drag
    }
    Vector3 torque = n;
    if (gyroscopic_ == Gyroscopic::kIncluded) torque -= omega.cross(J.cwiseProduct(omega));
    Rates<Group, 6> r;
    r.xi << omega, v;                                   // dR/dt = R hat(omega), ds/dt = v
    r.xdot << accel, torque.cwiseQuotient(J);           // dv/dt, domega/dt
    return r;
  }

  const VehicleParams& params() const { return params_; }
  const Mixer& mixer() const { return mixer_; }

  /// For the LGVI (integrate/variational.hpp, RigidBodyModel): the external
  /// force in E (thrust, gravity, drag) and the body torque of the rotors,
  /// without the gyroscopic term, which the variational integrator carries.
  std::pair<Vector3, Vector3> forceAndTorque(double t, const Group& X, const Vector6& x) const {
    const Eigen::Matrix<Scalar, 4, 1> c = input_(t, X, x);
    const Eigen::Matrix<Scalar, 4, 1> w = mixer_.allocation().template cast<Scalar>() * c;
    const SO3<Scalar>& R = X.rotation();
    const Scalar m(params_.mass);
    Vector3 force = w(0) * R.act(Vector3::UnitZ());
    force.z() -= m * Scalar(params_.gravity);
    if (!params_.linear_drag.isZero()) {
      force -= R.act(params_.linear_drag.template cast<Scalar>().cwiseProduct(
          R.inverse().act(x.template head<3>().eval())));
    }
    return {force, w.template tail<3>()};
  }
  double mass() const { return params_.mass; }
  const Eigen::Vector3d& inertia() const { return params_.inertia; }

 private:
  VehicleParams params_;
  Mixer mixer_;
  Input input_;
  Gyroscopic gyroscopic_;
};

/// The rotor thrusts that hold hover: M^-1 (m |g|, 0, 0, 0) (seed 000 §5.1.3).
inline Eigen::Vector4d hoverThrusts(const VehicleParams& p) {
  return Mixer(p).thrusts(Eigen::Vector4d(p.mass * p.gravity, 0.0, 0.0, 0.0));
}

/// A constant-thrust input (hover, or any fixed c).
struct ConstantThrusts {
  Eigen::Vector4d c;
  template <typename G, typename V>
  Eigen::Vector4d operator()(double, const G&, const V&) const {
    return c;
  }
};

}  // namespace liedyn::quad
