// liedyn/quad/shooting.hpp — one shooting interval of the quadcopter model:
// the reusable piece of every multiple-shooting problem on the vehicle
// (open-loop design, docs/open-loop-design.md; parameter identification).
//
// Direct multiple shooting (Bock & Plitt 1984, "A multiple shooting algorithm
// for direct solution of optimal control problems", IFAC Proc. 17(2); Diehl
// et al. 2006, "Fast direct multiple shooting algorithms for optimal robot
// control", LNCIS 340) splits [0, T] at t_0 < t_1 < ... < t_N, gives every
// interval its own start state y_k as an unknown, and asks for continuity
// y_{k+1} = Phi_k(y_k, u) as residuals (the defects). This header is Phi_k:
// the quadcopter model (quad/dynamics.hpp, on SO(3) x R^3) integrated from a
// start state given as Ceres parameter blocks — the pose in the ambient
// parameters of SO3xR3Manifold (lie/ceres_manifold.hpp: quaternion (x, y, z,
// w), then s_E) and the velocities (v_E, omega_B) — over [t0, t1], driven by
// any input functor with rotorSpeeds(t) (or thrusts(t, X, x)), by any method
// of the common interface (integrate/integrator.hpp), in any Scalar: double
// or ceres::Jet, so that AutoDiffCostFunction differentiates through the
// integrator. The defect is the right minus of the library's manifolds,
// log(Y_{k+1}^-1 Phi_k) on SO3xR3 (docs/conventions.md: right perturbation,
// body frame), and the plain difference of the velocities.
//
// The step: the interval is split into ceil((t1 - t0)/h) equal steps, so
// that the method lands on t1 exactly and the step grid restarts at every
// interval start (a kink of a piecewise-linear input at a knot is then never
// inside a step: the method keeps its order).
#pragma once

#include <cmath>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "liedyn/integrate/integrator.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "liedyn/quad/dynamics.hpp"

namespace liedyn::quad {

/// The quadcopter state in Scalar T.
template <typename T>
using QuadState = State<SO3xR3<T>, 6>;

/// The state from Ceres parameter blocks: pose[7] = (q_x, q_y, q_z, q_w, s_E)
/// (SO3xR3Manifold's ambient order; the quaternion normalised, as the
/// manifold's Minus does) and vel[6] = (v_E, omega_B).
template <typename T>
QuadState<T> stateFromBlocks(const T* pose, const T* vel) {
  using std::sqrt;
  Eigen::Quaternion<T> q(pose[3], pose[0], pose[1], pose[2]);
  const T n = sqrt(q.squaredNorm());
  q.coeffs() /= n;
  QuadState<T> y;
  y.X = SO3xR3<T>::fromRotationTranslationUnchecked(SO3<T>::fromQuaternionUnchecked(q),
                                                    Eigen::Matrix<T, 3, 1>(pose[4], pose[5], pose[6]));
  for (int i = 0; i < 6; ++i) y.x(i) = vel[i];
  return y;
}

/// The inverse of stateFromBlocks (double): pose[7], vel[6].
inline void stateToBlocks(const QuadState<double>& y, double* pose, double* vel) {
  y.X.toParameters(pose);
  for (int i = 0; i < 6; ++i) vel[i] = y.x(i);
}

/// The 12 defect components of a reached state against a parameter-block
/// state: (log(Y^-1 reached) on SO3xR3 — rotation [rad], translation [m] —,
/// reached velocities minus Y's).
template <typename T>
Eigen::Matrix<T, 12, 1> stateDefect(const QuadState<T>& reached, const QuadState<T>& Y) {
  Eigen::Matrix<T, 12, 1> d;
  d.template head<6>() = reached.X.rminus(Y.X);
  d.template tail<6>() = reached.x - Y.x;
  return d;
}

/// Steps of at most h over [t0, t1], at least one.
inline long shootingSteps(double t0, double t1, double h) {
  return std::max(1L, static_cast<long>(std::ceil((t1 - t0) / h - 1e-9)));
}

/// Phi: the model (instant rotors, gyroscopic term included, no wind)
/// integrated from y0 at t0 to t1 with equal steps of at most h by `method`,
/// the vehicle `params` and the input in Scalar T. Returns false (y left at
/// the last good state) when the method stops early (a non-finite state) —
/// never throws, for Ceres' cost functions.
template <typename Method, typename Input, typename T>
bool shootInterval(Method& method, const VehicleParamsT<T>& params, Input input, QuadState<T>& y, double t0,
                   double t1, double h) {
  const double step = (t1 - t0) / static_cast<double>(shootingSteps(t0, t1, h));
  try {
    const QuadcopterSystem<Input, T> sys(params, std::move(input));
    const IntegrationSummary s = method.solve(sys, y, t0, t1, step);
    return s.ok();
  } catch (...) {  // an invalid vehicle: reported by the caller's own validation
    return false;
  }
}

/// Rotor speeds linear in time between two knots: (t0, w0) and (t1, w1),
/// signed [rad/s]. The input of one shooting interval of a piecewise-linear
/// schedule; w0, w1 may be Jets (the knots are the unknowns).
template <typename T>
struct LinearRotorSpeeds {
  double t0 = 0.0, t1 = 1.0;
  Eigen::Matrix<T, 4, 1> w0 = Eigen::Matrix<T, 4, 1>::Zero(), w1 = Eigen::Matrix<T, 4, 1>::Zero();
  Eigen::Matrix<T, 4, 1> rotorSpeeds(double t) const {
    const double s = (t - t0) / (t1 - t0);
    return w0 + (w1 - w0) * T(s);
  }
};

}  // namespace liedyn::quad
