// hover_lqr — seed 000's hover equilibrium and linearisation, and an LQR on it.
//
//   hover: v* = 0, omega* = 0, n* = 0, t13 = t23 = 0, c_Sigma* = m |g|      seed 000 §5.1.3
//   [T]^EB = Rz(psi) Ry(theta) Rx(phi), t13 = c psi s theta c phi + s psi s phi   (5.16), (5.17a)
//            (the seed prints "- s psi s phi": docs/seed-errata.md)
//   d(phi, theta, psi)/dt = W(eta) omega, W = I at hover                    (5.20a), (5.20b)
//   ds/dt = v, dv/dt = (|g| theta, -|g| phi, dc_Sigma/m),
//   deta/dt = omega, domega/dt = J^-1 n                                     (5.21a-d), (5.22)
//   at hover yaw psi*: dv_xy/dt = |g| (c psi* theta + s psi* phi, s psi* theta - c psi* phi)
//   LQR: A^T P + P A - P B R^-1 B^T P + Q = 0, K = R^-1 B^T P, u = -K e     (quad/riccati.hpp)
//
// Checks, each printed; the exit code is non-zero if one fails:
//  1. the hover thrusts M^-1 (m|g|, 0, 0, 0) are m|g|/4 each and the
//     nonlinear model is at rest there;
//  2. hoverLinearization at psi* = 0 is (5.21) entry for entry;
//  3. at psi* = 0.7 it matches a central-difference Jacobian of the
//     nonlinear model; the printed t13 would flip the sign of dv_x/dphi;
//  4. the Riccati residual is small and A - B K is Hurwitz;
//  5. from a 0.3 m / 0.3 rad perturbation the closed loop flown on SO(3) x R^3
//     (LGVI) returns to hover: |s - s*| and the attitude angle below 1e-5
//     (m, rad) at 5 s (measured 1.1e-7 m, 5.6e-7 rad; 4 rows of 1001 saturate);
//  6. for small perturbations the nonlinear flight departs from the linear
//     prediction exp((A - B K) t) e0 quadratically: halving e0 quarters the gap
//     (measured ratio 3.98; bound 4 +- 0.2).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include <liedyn/integrate/variational.hpp>
#include <liedyn/quad/controllers.hpp>
#include <liedyn/quad/dynamics.hpp>
#include <liedyn/quad/linearization.hpp>
#include <liedyn/quad/riccati.hpp>
#include <liedyn/quad/scenarios.hpp>
#include <liedyn/quad/simulator.hpp>

using namespace liedyn;
using namespace liedyn::quad;
using namespace liedyn::quad::index;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

namespace {

int failures = 0;
void check(const char* what, double value, double bound) {
  const bool ok = value <= bound;
  std::printf("  %-58s %.2e (bound %.0e) %s\n", what, value, bound, ok ? "ok" : "FAILED");
  failures += ok ? 0 : 1;
}

/// e = (s, v, (phi, theta, psi), omega) of a state, as the linearisation has it.
Vec12 coordinates(const State<SO3xR3d, 6>& y) {
  const YawPitchRoll<double> a = y.X.rotation().toYawPitchRoll();
  Vec12 e;
  e << y.X.translation(), y.x.head<3>(), a.roll, a.pitch, a.yaw, y.x.tail<3>();
  return e;
}
State<SO3xR3d, 6> stateOf(const Vec12& e) {
  const SO3d R = SO3d::fromYawPitchRoll(e(kPsi), e(kTheta), e(kPhi));
  Vector6 x;
  x << e.segment<3>(kV), e.segment<3>(kOmega);
  return {SO3xR3d(R, e.segment<3>(kS)), x};
}

}  // namespace

int main() {
  const VehicleParams p = presets::seedGeneric();  // X layout, m = 1 kg, J = diag(0.01, 0.01, 0.02)
  const double g = p.gravity;
  std::printf("%s: m = %g kg, J = diag(%g, %g, %g) kg m^2, |g| = %g m/s^2\n", p.name.c_str(), p.mass,
              p.inertia.x(), p.inertia.y(), p.inertia.z(), g);

  std::printf("1. hover (seed 000 §5.1.3):\n");
  const Eigen::Vector4d c_hover = hoverThrusts(p);
  std::printf("  rotor thrusts %.6f %.6f %.6f %.6f N\n", c_hover(0), c_hover(1), c_hover(2), c_hover(3));
  check("max |c_i - m|g|/4|", (c_hover.array() - p.mass * g / 4).abs().maxCoeff(), 1e-15);
  const Vec12 at_hover = Vec12::Zero();
  check("|f(e*, u*)|, the nonlinear model at hover", eulerAngleDynamics(p, at_hover, Eigen::Vector4d::Zero()).norm(), 0.0);

  std::printf("2. the linearisation at psi* = 0 against (5.21) written out:\n");
  const LinearModel lin = hoverLinearization(p, 0.0);
  Mat12 A521 = Mat12::Zero();
  Eigen::Matrix<double, 12, 4> B521 = Eigen::Matrix<double, 12, 4>::Zero();
  A521.block<3, 3>(kS, kV).setIdentity();                    // (5.21a)
  A521(kV + 0, kTheta) = g;                                  // (5.21b)
  A521(kV + 1, kPhi) = -g;
  B521(kV + 2, 0) = 1 / p.mass;
  A521.block<3, 3>(kEta, kOmega).setIdentity();              // (5.21c)
  for (int i = 0; i < 3; ++i) B521(kOmega + i, 1 + i) = 1 / p.inertia(i);  // (5.21d)
  check("|A - A(5.21)| + |B - B(5.21)|", (lin.A - A521).norm() + (lin.B - B521).norm(), 0.0);

  std::printf("3. at psi* = 0.7 against a central-difference Jacobian of the nonlinear model:\n");
  constexpr double kPsiStar = 0.7, kFd = 1e-6;
  const LinearModel lin_yaw = hoverLinearization(p, kPsiStar);
  Vec12 e_star = Vec12::Zero();
  e_star(kPsi) = kPsiStar;
  Mat12 A_fd;
  for (int j = 0; j < 12; ++j) {
    const Vec12 d = kFd * Vec12::Unit(j);
    A_fd.col(j) = (eulerAngleDynamics(p, e_star + d, Eigen::Vector4d::Zero()) -
                   eulerAngleDynamics(p, e_star - d, Eigen::Vector4d::Zero())) / (2 * kFd);
  }
  check("|A(psi*) - finite difference|", (lin_yaw.A - A_fd).norm(), 1e-7);
  std::printf("  dv_x/dphi = %+.6f (corrected t13: +|g| sin psi* = %+.6f; printed t13: %+.6f)\n",
              lin_yaw.A(kV, kPhi), g * std::sin(kPsiStar), -g * std::sin(kPsiStar));
  check("|dv_x/dphi - |g| sin psi*|", std::abs(lin_yaw.A(kV, kPhi) - g * std::sin(kPsiStar)), 1e-14);

  std::printf("4. LQR (Bryson weights: 0.1 m, 0.5 m/s, 0.2 rad, 1 rad/s; half the weight, a quarter at the arm):\n");
  Vec12 q;
  q << Eigen::Vector3d::Constant(1 / 0.01), Eigen::Vector3d::Constant(1 / 0.25), Eigen::Vector3d::Constant(1 / 0.04),
      Eigen::Vector3d::Constant(1.0);
  const double arm = p.rotors[0].position_B.head<2>().norm(), quarter = p.mass * g / 4;
  const Eigen::Vector4d r(1 / std::pow(p.mass * g / 2, 2), 1 / std::pow(arm * quarter, 2),
                          1 / std::pow(arm * quarter, 2), 1 / std::pow(p.kappa() * quarter, 2));
  const Mat12 Q = q.asDiagonal();
  const Eigen::Matrix4d R = r.asDiagonal();
  const RiccatiSolution care = solveCare(lin.A, lin.B, Q, R);
  const LqrController lqr(p, Q, R);
  check("Riccati residual / |Q|", care.residual / Q.norm(), 1e-10);
  const Mat12 A_cl = lin.A - lin.B * lqr.gain();
  const Eigen::VectorXcd poles = A_cl.eigenvalues();
  double slowest = -1e300;
  for (int i = 0; i < poles.size(); ++i) slowest = std::max(slowest, poles(i).real());
  std::printf("  %d sign iterations; slowest closed-loop pole Re = %.3f 1/s\n", care.iterations, slowest);
  check("max Re(pole) + 0.1 (Hurwitz, margin 0.1/s)", std::max(0.0, slowest + 0.1), 0.0);

  std::printf("5. recovery from a perturbation, LGVI, h = 2 ms:\n");
  const Eigen::Vector3d hover_point(0, 0, 1);
  Vec12 e0 = Vec12::Zero();
  e0.segment<3>(kS) << 0.3, -0.2, 0.1;  // m from the hover point
  e0.segment<3>(kV) << 0.2, 0.0, -0.1;
  e0.segment<3>(kEta) << 0.3, -0.2, 0.4;  // roll, pitch, yaw [rad]
  e0.segment<3>(kOmega) << 0.5, -0.5, 0.2;
  Vec12 start = e0;
  start.segment<3>(kS) += hover_point;
  const FlightLog log = simulate<Lgvi>(p, lqr, scenarios::hover(hover_point), stateOf(start), 10.0, 2e-3, 0.01);
  long saturated = 0;
  for (const LogRow& row : log.rows) saturated += row.saturated ? 1 : 0;
  for (const double t : {0.0, 0.5, 1.0, 2.0, 5.0, 10.0}) {
    const LogRow& row = log.rows[static_cast<std::size_t>(std::lround(t / 0.01))];
    std::printf("  t = %4.1f s: |s - s*| = %.2e m, attitude %.2e rad, |omega| = %.2e rad/s\n", row.t,
                (row.s_E - hover_point).norm(), Eigen::AngleAxisd(row.q_EB).angle(), row.omega_B.norm());
  }
  std::printf("  %ld of %zu rows with the mixer saturated\n", saturated, log.rows.size());
  const LogRow& at5 = log.rows[500];  // t = 5 s
  check("|s - s*| at 5 s [m]", (at5.s_E - hover_point).norm(), 1e-5);
  check("attitude angle at 5 s [rad]", Eigen::AngleAxisd(at5.q_EB).angle(), 1e-5);

  std::printf("6. nonlinear flight against the linear prediction exp((A - BK) t) e0:\n");
  double gap[2];
  for (int k = 0; k < 2; ++k) {
    const double scale = 0.05 / (1 << k);  // of e0
    Vec12 s0 = scale * e0;
    s0.segment<3>(kS) += hover_point;
    const FlightLog small = simulate<Lgvi>(p, lqr, scenarios::hover(hover_point), stateOf(s0), 3.0, 1e-3, 0.05);
    gap[k] = 0;
    for (const LogRow& row : small.rows) {
      State<SO3xR3d, 6> y{SO3xR3d(SO3d::fromQuaternion(row.q_EB), row.s_E), Vector6::Zero()};
      y.x << row.v_E, row.omega_B;
      Vec12 e = coordinates(y);
      e.segment<3>(kS) -= hover_point;
      const Vec12 e_lin = (A_cl * row.t).exp() * (scale * e0);
      gap[k] = std::max(gap[k], (e - e_lin).norm());
    }
    std::printf("  |e0| = %.3e: max |e(t) - e_lin(t)| over 3 s = %.3e\n", scale * e0.norm(), gap[k]);
  }
  // second order: the ratio is 4 up to O(|e0|) (and the LGVI's O(h^2), far smaller)
  check("|gap(e0) / gap(e0/2) - 4|", std::abs(gap[0] / gap[1] - 4.0), 0.2);

  std::printf("%s\n", failures == 0 ? "all checks passed" : "SOME CHECKS FAILED");
  return failures == 0 ? 0 : 1;
}
