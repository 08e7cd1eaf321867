// so3_tour — the SO(3) core of liedyn in one run.
//
//   hat(w) v = w x v                               seed 001 eqs (21)-(24)
//   exp(hat(w)) = I + sin t/t hat(w) + (1 - cos t)/t^2 hat(w)^2    001 eq (55)
//   R_{t+h} = R_t exp(hat(w) h)                    001 eq (63), body update
//   exp(w + d) ~ exp(w) exp(Jr(w) d)               right Jacobian (dexp)
//   R = Rz(psi) Ry(theta) Rx(phi)                  000 eq (5.16), t13 corrected
//
// Prints each result beside an independent check, and exits non-zero if a
// check fails, so it doubles as a smoke test (ctest: example_so3_tour).
#include <cmath>
#include <cstdio>
#include <numbers>

#include <liedyn/liedyn.hpp>

using liedyn::SO3d;
using Vec3 = Eigen::Vector3d;

int main() {
  int failures = 0;
  const auto check = [&failures](const char* what, double error, double tolerance) {
    std::printf("  %-46s %.2e %s\n", what, error, error <= tolerance ? "ok" : "FAILED");
    failures += error <= tolerance ? 0 : 1;
  };

  std::printf("liedyn %s: SO(3) tour\n\n", LIEDYN_VERSION_STRING);

  const Vec3 w(0.3, -1.2, 2.0);
  const SO3d R = SO3d::exp(w);
  std::printf("exp(w), w = (%.1f, %.1f, %.1f), |w| = %.4f rad:\n", w.x(), w.y(), w.z(), w.norm());
  const Eigen::Matrix3d M = R.matrix();
  for (int i = 0; i < 3; ++i) std::printf("  [% .12f % .12f % .12f]\n", M(i, 0), M(i, 1), M(i, 2));
  const Eigen::Matrix3d Eigen_aa = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  check("|exp(w) - Eigen::AngleAxis|", (M - Eigen_aa).norm(), 1e-15);
  check("|R^T R - I|", (M.transpose() * M - Eigen::Matrix3d::Identity()).norm(), 2e-15);
  check("|log(exp(w)) - w|", (R.log() - w).norm(), 1e-15);

  // Near pi, where matrix logarithms lose digits.
  const Vec3 w_pi = (std::numbers::pi - 1e-8) * Vec3(1, 2, 2).normalized();
  check("|log(exp(w)) - w|, |w| = pi - 1e-8", (SO3d::exp(w_pi).log() - w_pi).norm(), 4e-15);

  std::printf("\nRight Jacobian Jr(w) against a central difference (h = 1e-6):\n");
  const Eigen::Matrix3d Jr = SO3d::rightJacobian(w);
  Eigen::Matrix3d J_fd;
  constexpr double h = 1e-6;
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = h * Vec3::Unit(i);
    J_fd.col(i) = SO3d::exp(w + d).rminus(SO3d::exp(w - d)) / (2 * h);
  }
  check("|Jr - finite difference|", (Jr - J_fd).norm(), 1e-8);
  check("|Jr^-1 Jr - I|",
        (SO3d::rightJacobianInverse(w) * Jr - Eigen::Matrix3d::Identity()).norm(), 1e-14);

  std::printf("\nBody update (seed 001 eq 63) with a constant rate, 1000 steps of 1 ms:\n");
  SO3d X;
  for (int k = 0; k < 1000; ++k) X = X.rplus(1e-3 * w);
  check("|R_1000 - exp(1 s * w)|", (X.matrix() - M).norm(), 1e-13);

  std::printf("\nZYX angles (seed 000 eq 5.16; its t13 carries a sign typo):\n");
  const double psi = 0.8, theta = -0.3, phi = 0.5;
  const Eigen::Matrix3d T = SO3d::fromYawPitchRoll(psi, theta, phi).matrix();
  const double t13 = std::cos(psi) * std::sin(theta) * std::cos(phi) + std::sin(psi) * std::sin(phi);
  const double t13_printed =
      std::cos(psi) * std::sin(theta) * std::cos(phi) - std::sin(psi) * std::sin(phi);
  std::printf("  t13 = %.6f; the seed's printed form would give %.6f\n", T(0, 2), t13_printed);
  check("|t13 - (c psi s theta c phi + s psi s phi)|", std::abs(T(0, 2) - t13), 1e-15);

  try {
    Eigen::Matrix3d bad = M;
    bad(0, 0) += 1e-3;
    (void)SO3d::fromMatrix(bad);
    ++failures;
  } catch (const liedyn::InvalidArgument& e) {
    std::printf("\nA non-orthonormal matrix is refused:\n  %s\n", e.what());
  }

  std::printf("\n%s\n", failures == 0 ? "all checks passed" : "SOME CHECKS FAILED");
  return failures == 0 ? 0 : 1;
}
