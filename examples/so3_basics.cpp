// so3_basics — the SO(3) operations of seed 001, each checked independently.
//
//   hat(W) = [0 -a b; a 0 -t; -b t 0], W = (t, b, a)       seed 001 eqs (21), (22)
//   hat(u) v = u x v, vee(hat(u)) = u                      001 eqs (23), (24)
//   hat(Omega) = R^T dR/dt                                 001 eq (20) (body rate)
//   exp(A) = sum A^k / k!                                  001 eq (54)
//   exp(hat(w)) = I + sin|w|/|w| hat(w) + (1 - cos|w|)/|w|^2 hat(w)^2   001 eq (55)
//   log(exp(w)) = w for |w| < pi                           (inverse of (55))
//   R_{t+h} = R_t exp(hat(w) h)                            001 eq (63), SO3::rplus
//   Jacobians J_out_in, out (+) J d ~ f(in (+) d):         docs/conventions.md
//     compose: J_ab_a = R_b^T, J_ab_b = I;  act: J_Rv_R = -R hat(v);  exp: Jr(w)
//
// Each line prints a measured error beside its bound; the exit code is
// non-zero if any bound fails (ctest: example_so3_basics). so3_tour covers
// the same ground from another side (Eigen::AngleAxis, near pi, ZYX angles).
#include <cmath>
#include <cstdio>

#include <liedyn/liedyn.hpp>

using liedyn::SO3d;
using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

int main() {
  int failures = 0;
  const auto check = [&failures](const char* what, double error, double bound) {
    const bool ok = error <= bound;
    std::printf("  %-52s %.2e (bound %.0e) %s\n", what, error, bound, ok ? "ok" : "FAILED");
    failures += ok ? 0 : 1;
  };
  // Central differences with step 1e-6 err by O(1e-12) truncation plus
  // O(eps/1e-6) ~ 1e-10 round-off: 1e-8 is a bound that only a wrong formula breaks.
  constexpr double kFd = 1e-6, kFdBound = 1e-8;

  std::printf("hat and vee (seed 001 eqs 21-24):\n");
  const Vec3 u(0.3, -1.2, 2.0), v(-0.7, 0.4, 1.1);
  const Mat3 U = SO3d::hat(u);
  std::printf("  hat(%.1f, %.1f, %.1f) =\n", u.x(), u.y(), u.z());
  for (int i = 0; i < 3; ++i) std::printf("    [% .1f % .1f % .1f]\n", U(i, 0), U(i, 1), U(i, 2));
  check("|hat(u) + hat(u)^T| (skew)", (U + U.transpose()).norm(), 0.0);
  check("|hat(u) v - u x v|", (U * v - u.cross(v)).norm(), 1e-15);
  check("|vee(hat(u)) - u|", (SO3d::vee(U) - u).norm(), 0.0);

  std::printf("exp (seed 001 eqs 54, 55) and log:\n");
  const double t = u.norm();
  const Mat3 rodrigues = Mat3::Identity() + std::sin(t) / t * U + (1 - std::cos(t)) / (t * t) * U * U;
  Mat3 series = Mat3::Identity(), term = Mat3::Identity();
  for (int k = 1; k <= 40; ++k) {  // |w| = 2.35: the 40th term is 2.35^40/40! ~ 1e-33
    term = term * U / k;
    series += term;
  }
  const SO3d R = SO3d::exp(u);
  check("|SO3::exp(u) - Rodrigues (55)|", (R.matrix() - rodrigues).norm(), 4e-15);
  check("|SO3::exp(u) - series (54)|", (R.matrix() - series).norm(), 1e-14);
  check("|R^T R - I|, det R - 1",
        (R.matrix().transpose() * R.matrix() - Mat3::Identity()).norm() + std::abs(R.matrix().determinant() - 1),
        4e-15);
  check("|log(exp(u)) - u|", (R.log() - u).norm(), 1e-15);

  std::printf("compose, act and their Jacobians against central differences:\n");
  const SO3d A = SO3d::exp(Vec3(0.5, 0.1, -0.4)), B = SO3d::exp(Vec3(-0.2, 0.9, 0.3));
  check("|(A B).matrix() - A.matrix() B.matrix()|", ((A * B).matrix() - A.matrix() * B.matrix()).norm(), 2e-15);
  Mat3 J_ab_a, J_ab_b, J_Rv_R, J_fd_a, J_fd_b, J_fd_act, J_fd_exp;
  (void)A.compose(B, &J_ab_a, &J_ab_b);
  (void)A.act(v, &J_Rv_R);
  const Mat3 Jr = SO3d::rightJacobian(u);
  for (int i = 0; i < 3; ++i) {
    const Vec3 d = kFd * Vec3::Unit(i);
    J_fd_a.col(i) = (A.rplus(d) * B).rminus(A.rplus(-d) * B) / (2 * kFd);
    J_fd_b.col(i) = (A * B.rplus(d)).rminus(A * B.rplus(-d)) / (2 * kFd);
    J_fd_act.col(i) = (A.rplus(d).act(v) - A.rplus(-d).act(v)) / (2 * kFd);
    J_fd_exp.col(i) = SO3d::exp(u + d).rminus(SO3d::exp(u - d)) / (2 * kFd);
  }
  check("|J_ab_a - fd|, J_ab_a = B^T", (J_ab_a - J_fd_a).norm(), kFdBound);
  check("|J_ab_b - fd|, J_ab_b = I", (J_ab_b - J_fd_b).norm(), kFdBound);
  check("|J_Rv_R - fd|, J_Rv_R = -R hat(v)", (J_Rv_R - J_fd_act).norm(), kFdBound);
  check("|Jr(u) - fd|, exp(u + d) ~ exp(u) exp(Jr d)", (Jr - J_fd_exp).norm(), kFdBound);

  std::printf("the body update (seed 001 eqs 20, 63):\n");
  // R(t) = R0 exp(t w): its body rate R^T dR/dt is hat(w) (eq 20), and
  // N updates of eq (63) with that constant rate land on exp(T w) exactly.
  const Vec3 w(0.4, -0.3, 1.5);
  const auto Rt = [&](double s) { return (A * SO3d::exp(s * w)).matrix(); };
  const Mat3 body_rate = Rt(0.7).transpose() * (Rt(0.7 + kFd) - Rt(0.7 - kFd)) / (2 * kFd);
  check("|R^T dR/dt - hat(w)| (eq 20)", (body_rate - SO3d::hat(w)).norm(), kFdBound);
  SO3d X = A;
  constexpr int kSteps = 1000;
  constexpr double h = 2.0 / kSteps;
  for (int k = 0; k < kSteps; ++k) X = X.rplus(h * w);  // eq (63)
  check("|R_N - R_0 exp(T w)|, 1000 steps (eq 63)", (X.matrix() - Rt(2.0)).norm(), 1e-13);

  std::printf("%s\n", failures == 0 ? "all checks passed" : "SOME CHECKS FAILED");
  return failures == 0 ? 0 : 1;
}
