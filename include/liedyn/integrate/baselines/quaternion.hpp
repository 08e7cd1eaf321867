// liedyn/integrate/baselines/quaternion.hpp — classical RK4 on the unit
// quaternion, the scheme most simulators use (seed 000's footnote to eq 5.15c
// recommends the quaternion over the matrix).
//
//   dq/dt = q (x) (0, omega_B) / 2,   dx/dt = g(t, q, x),
// integrated as an ODE in R^4 x R^N by the classical RK4 tableau. Without
// renormalisation |q| drifts (the ODE preserves |q| but RK4 does not); with
// it q is divided by |q| after every step — a projection, not a Lie-group
// method. The system sees SO3::fromQuaternionUnchecked(q): its matrix() is
// invariant to |q|, but act() is not, so a drifting |q| reaches the dynamics.
#pragma once

#include "liedyn/integrate/integrator.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn {

template <bool Renormalize>
class QuaternionRk4 : public FixedStepIntegrator<QuaternionRk4<Renormalize>> {
 public:
  static constexpr int kOrder = 4;
  static constexpr bool kHasErrorEstimate = false;
  static constexpr const char* kName =
      Renormalize ? "quaternion RK4 (renormalised)" : "quaternion RK4";

  template <BodySystem Sys>
  StateOf<Sys> doStep(const Sys& sys, double t, const StateOf<Sys>& y, double h,
                      StepStats& stats) const {
    static_assert(std::is_same_v<typename Sys::Group, SO3d>, "quaternion RK4 integrates SO(3)");
    constexpr int N = Sys::kVectorDim;
    using V = Eigen::Matrix<double, 4 + N, 1>;
    const auto rhs = [&](double ti, const V& z) {  // (dq/dt, dx/dt) at (ti, z)
      ++stats.rhs_evaluations;
      const Eigen::Quaterniond q(z(3), z(0), z(1), z(2));
      const auto r = sys.rates(ti, SO3d::fromQuaternionUnchecked(q), z.template tail<N>().eval());
      const Eigen::Quaterniond omega(0.0, r.xi.x(), r.xi.y(), r.xi.z());
      V out;
      out.template head<4>() = 0.5 * (q * omega).coeffs();  // dq/dt = q (x) (0, omega)/2
      out.template tail<N>() = r.xdot;
      return out;
    };
    V z;
    z << y.X.quaternion().coeffs(), y.x;
    const V k1 = rhs(t, z);                          // classical RK4
    const V k2 = rhs(t + 0.5 * h, z + 0.5 * h * k1);
    const V k3 = rhs(t + 0.5 * h, z + 0.5 * h * k2);
    const V k4 = rhs(t + h, z + h * k3);
    V z1 = z + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if constexpr (Renormalize) z1.template head<4>().normalize();
    return {SO3d::fromQuaternionUnchecked(Eigen::Quaterniond(z1(3), z1(0), z1(1), z1(2))),
            z1.template tail<N>()};
  }
};

}  // namespace liedyn
