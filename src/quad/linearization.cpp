#include "liedyn/quad/linearization.hpp"

#include <cmath>

#include "liedyn/lie/so3.hpp"

namespace liedyn::quad {

using namespace index;

LinearModel hoverLinearization(const VehicleParams& p, double psi_star) {
  p.validate();
  LinearModel lm;
  lm.A.setZero();
  lm.B.setZero();
  const double g = p.gravity, c = std::cos(psi_star), s = std::sin(psi_star);
  lm.A.block<3, 3>(kS, kV).setIdentity();  // ds/dt = v
  // dv/dt from (c_Sigma/m) R e3 at R = Rz(psi*) Ry(theta) Rx(phi), to first order
  lm.A(kV + 0, kTheta) = g * c;
  lm.A(kV + 0, kPhi) = g * s;
  lm.A(kV + 1, kTheta) = g * s;
  lm.A(kV + 1, kPhi) = -g * c;
  const Eigen::Matrix3d Rz = SO3d::exp(Eigen::Vector3d(0, 0, psi_star)).matrix();
  lm.A.block<3, 3>(kV, kV) = -Rz * p.linear_drag.asDiagonal() * Rz.transpose() / p.mass;
  lm.A.block<3, 3>(kEta, kOmega).setIdentity();  // deta/dt = omega (5.20b)
  lm.B(kV + 2, 0) = 1.0 / p.mass;                // dc_Sigma / m
  for (int i = 0; i < 3; ++i) lm.B(kOmega + i, 1 + i) = 1.0 / p.inertia(i);  // J^-1 n
  return lm;
}

Eigen::Matrix<double, 12, 1> eulerAngleDynamics(const VehicleParams& p,
                                                const Eigen::Matrix<double, 12, 1>& e,
                                                const Eigen::Vector4d& u) {
  const Eigen::Vector3d v = e.segment<3>(kV), omega = e.segment<3>(kOmega);
  const double phi = e(kPhi), theta = e(kTheta), psi = e(kPsi);
  const Eigen::Matrix3d R = SO3d::fromYawPitchRoll(psi, theta, phi).matrix();
  const double c_sigma = p.mass * p.gravity + u(0);
  Eigen::Matrix<double, 12, 1> f;
  f.segment<3>(kS) = v;
  f.segment<3>(kV) = (c_sigma / p.mass) * R.col(2) - p.gravity * Eigen::Vector3d::UnitZ() -
                     R * p.linear_drag.asDiagonal() * R.transpose() * v / p.mass;
  Eigen::Matrix3d W;  // seed 000 eq (5.20a)
  W << 1, std::sin(phi) * std::tan(theta), std::cos(phi) * std::tan(theta), 0, std::cos(phi),
      -std::sin(phi), 0, std::sin(phi) / std::cos(theta), std::cos(phi) / std::cos(theta);
  f.segment<3>(kEta) = W * omega;
  const Eigen::Vector3d J = p.inertia;
  f.segment<3>(kOmega) = (u.tail<3>() - omega.cross(J.cwiseProduct(omega))).cwiseQuotient(J);
  return f;
}

}  // namespace liedyn::quad
