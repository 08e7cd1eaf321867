// liedyn/quad/linearization.hpp — hover equilibrium and the linear model
// about it (seed 000 §5.1.3, eqs 5.16-5.22), at any hover yaw psi*.
//
// State e = (s_E, v_E, eta, omega_B), eta = (phi, theta, psi) the ZYX angles
// (seed 000 eq 5.20a), input u = (dc_Sigma, n_1, n_2, n_3). About hover
// (v = 0, phi = theta = 0, psi = psi*, omega = 0, c_Sigma = m |g|):
//   ds/dt = v
//   dv/dt = |g| (c psi* theta + s psi* phi, s psi* theta - c psi* phi, 0)
//           + (0, 0, dc_Sigma/m) - Rz(psi*) D Rz(psi*)^T v / m
//   deta/dt = omega          (5.20b: W(eta) = I at phi = theta = 0, any psi)
//   domega/dt = J^-1 n       (the gyroscopic term is quadratic in omega)
// At psi* = 0 this is 5.21 and splits into the four systems of 5.22.
#pragma once

#include <Eigen/Core>

#include "liedyn/quad/params.hpp"

namespace liedyn::quad {

struct LinearModel {
  Eigen::Matrix<double, 12, 12> A;
  Eigen::Matrix<double, 12, 4> B;
};

/// Indices of e: s 0-2, v 3-5, (phi, theta, psi) 6-8, omega 9-11.
namespace index {
inline constexpr int kS = 0, kV = 3, kEta = 6, kOmega = 9;
inline constexpr int kPhi = 6, kTheta = 7, kPsi = 8;
}  // namespace index

/// (A, B) of the linearisation about hover at yaw psi_star.
LinearModel hoverLinearization(const VehicleParams& params, double psi_star = 0.0);

/// The nonlinear model in the coordinates of the linearisation, for checks:
/// de/dt = f(e, u) with the ZYX kinematics of 5.20a and u = (c_Sigma - m|g|, n).
Eigen::Matrix<double, 12, 1> eulerAngleDynamics(const VehicleParams& params,
                                                const Eigen::Matrix<double, 12, 1>& e,
                                                const Eigen::Vector4d& u);

}  // namespace liedyn::quad
