// liedyn/integrate/baselines/odeint.hpp — Boost.Odeint on the quaternion
// state, the off-the-shelf peer a user would otherwise pick: runge_kutta4
// with a fixed step, and runge_kutta_dopri5 with Odeint's own error control
// (make_controlled, integrate_adaptive). State: (q_x, q_y, q_z, q_w, x) in a
// std::array; dq/dt = q (x) (0, omega)/2, no renormalisation (Odeint has none).
#pragma once

#include <array>

#include <boost/numeric/odeint.hpp>

#include "liedyn/integrate/integrator.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn {

template <BodySystem Sys>
class OdeintQuaternion {
 public:
  static constexpr int N = Sys::kVectorDim;
  using Array = std::array<double, 4 + N>;

  explicit OdeintQuaternion(const Sys& sys) : sys_(sys) {}

  void operator()(const Array& z, Array& dzdt, double t) const {
    ++evaluations_;
    const Eigen::Quaterniond q(z[3], z[0], z[1], z[2]);
    const Eigen::Map<const Eigen::Matrix<double, N, 1>> x(z.data() + 4);
    const auto r = sys_.rates(t, SO3d::fromQuaternionUnchecked(q), x);
    const Eigen::Quaterniond omega(0.0, r.xi.x(), r.xi.y(), r.xi.z());
    Eigen::Map<Eigen::Vector4d>(dzdt.data()) = 0.5 * (q * omega).coeffs();
    Eigen::Map<Eigen::Matrix<double, N, 1>>(dzdt.data() + 4) = r.xdot;
  }

  static Array pack(const StateOf<Sys>& y) {
    Array z;
    Eigen::Map<Eigen::Vector4d>(z.data()) = y.X.quaternion().coeffs();
    Eigen::Map<Eigen::Matrix<double, N, 1>>(z.data() + 4) = y.x;
    return z;
  }
  static StateOf<Sys> unpack(const Array& z) {
    return {SO3d::fromQuaternionUnchecked(Eigen::Quaterniond(z[3], z[0], z[1], z[2])),
            Eigen::Map<const Eigen::Matrix<double, N, 1>>(z.data() + 4)};
  }

  /// boost::numeric::odeint::runge_kutta4, n fixed steps of h from t0.
  StateOf<Sys> rk4(const StateOf<Sys>& y0, double t0, double tf, double h) const {
    namespace odeint = boost::numeric::odeint;
    Array z = pack(y0);
    odeint::runge_kutta4<Array> stepper;
    detail::forEachStep(t0, tf, h, [&](long long, double t, double t_next) {
      stepper.do_step(std::cref(*this), z, t, t_next - t);
    });
    return unpack(z);
  }

  /// boost::numeric::odeint::runge_kutta_dopri5 under make_controlled(atol, rtol).
  StateOf<Sys> dopri5(const StateOf<Sys>& y0, double t0, double tf, double atol, double rtol,
                      std::size_t* steps = nullptr) const {
    namespace odeint = boost::numeric::odeint;
    Array z = pack(y0);
    const std::size_t n = odeint::integrate_adaptive(
        odeint::make_controlled(atol, rtol, odeint::runge_kutta_dopri5<Array>()), std::cref(*this),
        z, t0, tf, (tf - t0) / 1000.0);
    if (steps != nullptr) *steps = n;
    return unpack(z);
  }

  long long evaluations() const { return evaluations_; }

 private:
  const Sys& sys_;
  mutable long long evaluations_ = 0;
};

}  // namespace liedyn
