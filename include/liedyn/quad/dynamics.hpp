// liedyn/quad/dynamics.hpp — the quadcopter of both seeds as a mechanical
// model (integrate/mechanical.hpp) on SO(3) x R^3, for every integrator.
//
// Configuration X = (R_EB, s_E) in SO3xR3 (seed 000 §5.1.2; seed 001's
// Q = R^3 x SO(3)); vector part x = (v_E, omega_B). With c_i the rotor
// thrusts, c_Sigma = sum c_i and n the body torque (mixer.hpp, eq 5.12), the
// model's loads are
//   force_E  = c_Sigma R e3 - m |g| e3 - R D R^T (v_E - wind_E(t))   (5.15b: thrust, gravity, linear drag D)
//   torque_B = n                                                      (5.15d without omega x J omega)
// and MechanicalSystem adds the gyroscopic term once:
//   ds_E/dt  = v_E                                              (seed 000 eq 5.15a)
//   dv_E/dt  = force_E / m                                      (5.15b)
//   dR/dt    = R hat(omega_B)                                   (5.15c, 001 eq 63)
//   domega_B/dt = J^-1 (n - omega_B x J omega_B)                (5.15d, Euler's law 5.5a)
// Seed 001's eqs (50)-(52) drop omega x J omega (docs/seed-errata.md);
// `Gyroscopic::kOmitted` reproduces them for comparison, nothing else, by
// adding the term to the torque so that it cancels the one MechanicalSystem
// (or the LGVI's discrete equations) carry.
//
// The input is a callable thrusts(t, X, x) -> rotor thrusts c (4), or an
// object with rotorSpeeds(t) -> signed rotor speeds (a RotorSpeedSchedule,
// open_loop.hpp), whose thrusts the model computes with its own k2 (so that
// derivatives with respect to k2 flow). QuadcopterSystem's rotors follow their
// commands at once; QuadcopterWithMotors adds the first-order motor lag, its
// state carrying the rotor speeds. Wind (wind.hpp) acts through the drag.
// Everything is a template on Scalar: ceres::Jet flows through the states and
// the vehicle parameters. The last template parameter P (defaulted to the
// state's Scalar) is the scalar of the vehicle parameters:
// QuadcopterSystem<Input, Jet, double> differentiates with respect to the
// states and inputs only. Most parameter products are then Jet x double (the
// drag is skipped when D = 0, as in double); the rotor thrust converts k2 to
// Scalar (a Jet with zero partials) before rotorThrust, so that one function
// serves both cases. With the default, nothing changes.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "liedyn/integrate/mechanical.hpp"
#include "liedyn/integrate/system.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "liedyn/quad/mixer.hpp"
#include "liedyn/quad/params.hpp"
#include "liedyn/quad/rotor.hpp"
#include "liedyn/quad/wind.hpp"

namespace liedyn::quad {

enum class Gyroscopic { kIncluded, kOmitted };

/// Thrusts of signed rotor speeds phi_dot (rad/s, + counter-clockwise):
/// c_i = spin_i k2 |phi_dot_i| phi_dot_i (seed 001 eqs 3-6, rotor.hpp). A
/// rotor turned against its own direction pushes down, as the seed says.
template <typename P, typename Scalar>
Eigen::Matrix<ProductScalar<P, Scalar>, 4, 1> thrustsFromRotorSpeeds(
    const VehicleParamsT<P>& p, const Eigen::Matrix<Scalar, 4, 1>& phi_dot) {
  return rotorThrusts(p, phi_dot);
}

/// The rigid-body part shared by both quadcopter models: the loads of a
/// given collective thrust and body torque. S: the states' scalar; P: the
/// vehicle parameters' scalar (S, or double when only the states and inputs
/// carry derivatives).
template <typename S, typename P = S>
class QuadcopterBody {
 public:
  using Scalar = S;
  using ParamScalar = P;
  using Group = SO3xR3<Scalar>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Params = VehicleParamsT<P>;  ///< the vehicle parameters, differentiable when P is a Jet
  using Allocation = Eigen::Matrix<P, 4, 4>;

  QuadcopterBody(const Params& params, Gyroscopic gyroscopic, Wind wind)
      : params_(params), gyroscopic_(gyroscopic), wind_(std::move(wind)) {
    params_.validate();
    allocation_ = MixerT<P>(params_).allocation();
    for (int i = 0; i < 3; ++i) has_drag_ = has_drag_ || value(params_.linear_drag(i)) != 0.0;
  }

  Scalar mass() const { return Scalar(params_.mass); }
  Vector3 inertia() const { return params_.inertia.template cast<Scalar>(); }
  const Params& params() const { return params_; }
  /// M of seed 000 eq (5.12): (c_Sigma, n) = M c.
  const Allocation& allocation() const { return allocation_; }

  /// The loads of a collective thrust c_sigma and body torque n at (t, X, x).
  template <typename V>
  BodyLoads<Scalar, 0> loadsFromWrench(double t, const Group& X, const V& x, const Scalar& c_sigma,
                                       const Vector3& n) const {
    const SO3<Scalar>& R = X.rotation();
    BodyLoads<Scalar, 0> l;
    l.force_E = c_sigma * R.act(Vector3::UnitZ()) + dragForce(t, R, x.template head<3>().eval());  // thrust + drag
    l.force_E.z() -= params_.mass * params_.gravity;                                        // - m |g| e3
    l.torque_B = n;
    if (gyroscopic_ == Gyroscopic::kOmitted) {
      // seed 001 (50)-(52): cancel the omega x J omega that the integrators add
      const Vector3 omega = x.template segment<3>(3);
      l.torque_B += omega.cross(inertia().cwiseProduct(omega));
    }
    return l;
  }

  /// What an accelerometer measures, in B: R^T (a - g) = R^T (thrust + drag)/m.
  template <typename V>
  Vector3 specificForce(double t, const Group& X, const V& x, const Scalar& c_sigma) const {
    const SO3<Scalar>& R = X.rotation();
    const Vector3 drag_B = R.inverse().act(dragForce(t, R, x.template head<3>().eval()));
    return (c_sigma * Vector3::UnitZ() + drag_B) / mass();
  }

 private:
  /// Linear body drag on the air-relative velocity, in E: -R D R^T (v - wind(t)).
  Vector3 dragForce(double t, const SO3<Scalar>& R, const Vector3& v_E) const {
    // Skipped only with double parameters: with Jet parameters a zero drag
    // still has a derivative (identification starts from D = 0).
    if (!IsJet<P>::value && !has_drag_) return Vector3::Zero();
    const Vector3 v_air_B = R.inverse().act((v_E - wind_.at(t).template cast<Scalar>()).eval());
    return -R.act(params_.linear_drag.cwiseProduct(v_air_B));
  }

  Params params_;
  Gyroscopic gyroscopic_;
  Wind wind_;
  Allocation allocation_;
  bool has_drag_ = false;
};

namespace internal {

/// The rotor thrusts an input asks for at (t, X, x): its own thrusts, or the
/// thrusts of its rotor speeds under the model's k2.
template <typename Scalar, typename Input, typename Params, typename G, typename V>
Eigen::Matrix<Scalar, 4, 1> commandedThrusts(const Input& input, const Params& p, double t, const G& X,
                                             const V& x) {
  if constexpr (requires { input.rotorSpeeds(t); }) {
    const auto w = input.rotorSpeeds(t);
    Eigen::Matrix<Scalar, 4, 1> c;
    for (int i = 0; i < 4; ++i) c(i) = rotorThrust<Scalar>(p.rotors[i].spin, Scalar(p.k2), Scalar(w(i)));
    return c;
  } else {
    return input(t, X, x).template cast<Scalar>();
  }
}

}  // namespace internal

/// The quadcopter with instant rotors: x = (v_E, omega_B).
template <typename Input, typename S = double, typename P = S>
class QuadcopterModel : public QuadcopterBody<S, P> {
  using Body = QuadcopterBody<S, P>;

 public:
  using Scalar = S;
  using typename Body::Group;
  using typename Body::Vector3;
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  static constexpr int kExtraDim = 0;

  QuadcopterModel(const typename Body::Params& params, Input input, Gyroscopic gyroscopic, Wind wind)
      : Body(params, gyroscopic, std::move(wind)), input_(std::move(input)) {}

  BodyLoads<Scalar, 0> loads(double t, const Group& X, const Vector6& x) const {
    const Eigen::Matrix<Scalar, 4, 1> w = this->allocation() * thrustCommand(t, X, x);  // (5.12)
    return this->loadsFromWrench(t, X, x, w(0), w.template tail<3>().eval());
  }
  /// The commanded rotor thrusts at (t, X, x).
  Eigen::Matrix<Scalar, 4, 1> thrustCommand(double t, const Group& X, const Vector6& x) const {
    return internal::commandedThrusts<Scalar>(input_, this->params(), t, X, x);
  }
  const Input& input() const { return input_; }

 private:
  Input input_;
};

/// P: the vehicle parameters' scalar (default Scalar; double with Jet states
/// when no derivative with respect to the vehicle is wanted).
template <typename Input, typename Scalar = double, typename P = Scalar>
class QuadcopterSystem : public MechanicalSystem<QuadcopterModel<Input, Scalar, P>> {
  using Base = MechanicalSystem<QuadcopterModel<Input, Scalar, P>>;

 public:
  QuadcopterSystem(const VehicleParamsT<P>& params, Input input,
                   Gyroscopic gyroscopic = Gyroscopic::kIncluded, Wind wind = Wind())
      : Base(QuadcopterModel<Input, Scalar, P>(params, std::move(input), gyroscopic, std::move(wind))) {}
  const VehicleParamsT<P>& params() const { return this->model().params(); }
};

/// The quadcopter with first-order motors: x = (v_E, omega_B, phi_dot) with
/// the signed rotor speeds phi_dot following their commands,
///   dphi_dot_i/dt = (phi_dot_cmd_i - phi_dot_i) / tau,
///   phi_dot_cmd_i = spin_i sqrt(c_cmd_i / k2), clamped to max_rotor_speed,
/// and the thrusts of the actual speeds (seed 001 eqs 3-6) driving the body.
template <typename Input, typename S = double, typename P = S>
class QuadcopterWithMotorsModel : public QuadcopterBody<S, P> {
  using Body = QuadcopterBody<S, P>;

 public:
  using Scalar = S;
  using typename Body::Group;
  using typename Body::Vector3;
  using Vector10 = Eigen::Matrix<Scalar, 10, 1>;
  static constexpr int kExtraDim = 4;

  QuadcopterWithMotorsModel(const typename Body::Params& params, Input input, Wind wind)
      : Body(params, Gyroscopic::kIncluded, std::move(wind)), input_(std::move(input)) {
    if (!(value(params.motor_time_constant) > 0.0)) {
      liedyn::detail::throwInvalid("QuadcopterWithMotors: '", params.name,
                                   "' needs a positive motor_time_constant (it is ",
                                   value(params.motor_time_constant),
                                   "); use QuadcopterSystem for instant motors");
    }
  }

  BodyLoads<Scalar, 4> loads(double t, const Group& X, const Vector10& x) const {
    const auto& p = this->params();
    const Eigen::Matrix<Scalar, 4, 1> c_cmd = internal::commandedThrusts<Scalar>(input_, p, t, X, x.template head<6>().eval());
    const Eigen::Matrix<Scalar, 4, 1> speed = x.template tail<4>();
    Eigen::Matrix<Scalar, 4, 1> speed_cmd, c;
    for (int i = 0; i < 4; ++i) {
      speed_cmd(i) = rotorSpeedForThrust<Scalar>(p.rotors[i].spin, Scalar(p.k2), c_cmd(i), Scalar(p.max_rotor_speed));
      c(i) = rotorThrust<Scalar>(p.rotors[i].spin, Scalar(p.k2), speed(i));
    }
    const Eigen::Matrix<Scalar, 4, 1> w = this->allocation() * c;  // (5.12) of the actual speeds
    const BodyLoads<Scalar, 0> body = this->loadsFromWrench(t, X, x, w(0), w.template tail<3>().eval());
    BodyLoads<Scalar, 4> l;
    l.force_E = body.force_E;
    l.torque_B = body.torque_B;
    l.extra_rates = (speed_cmd - speed) / Scalar(p.motor_time_constant);  // first-order lag
    return l;
  }

 private:
  Input input_;
};

template <typename Input, typename Scalar = double, typename P = Scalar>
class QuadcopterWithMotors : public MechanicalSystem<QuadcopterWithMotorsModel<Input, Scalar, P>> {
  using Base = MechanicalSystem<QuadcopterWithMotorsModel<Input, Scalar, P>>;

 public:
  QuadcopterWithMotors(const VehicleParamsT<P>& params, Input input, Wind wind = Wind())
      : Base(QuadcopterWithMotorsModel<Input, Scalar, P>(params, std::move(input), std::move(wind))) {}
  const VehicleParamsT<P>& params() const { return this->model().params(); }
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
