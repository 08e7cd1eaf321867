// SO3 beyond the shared property suite: the algebra of seed 001, Jacobians of
// act / rplus / rminus, ceres::Jet derivatives on both sides of every branch,
// checked conversions and their errors, ZYX angles (seed 000 eq 5.16 and its
// erratum), interpolation, uniform sampling and long products.
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "liedyn/lie/so3.hpp"
#include "support/numerics.hpp"

namespace liedyn {
namespace {

using ::testing::HasSubstr;
using test::grpMinus;
using test::grpPlus;
using test::kFdTolerance;
using test::tangentJacobian;
using test::vecMinus;
using test::vecPlus;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
constexpr double kPi = std::numbers::pi;
// Not INFINITY and NAN: those are float, which Clang's -Wdouble-promotion flags.
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Message of the InvalidArgument that f throws ("" if it does not throw).
template <typename F>
std::string errorOf(const F& f) {
  return test::messageOf<InvalidArgument>(f);
}

TEST(SO3Algebra, HatIsTheCrossProductOfSeed001Eq24) {
  const Vec3 u(0.3, -1.2, 2.0), v(-0.7, 0.4, 1.5);
  EXPECT_LT((SO3d::hat(u) * v - u.cross(v)).norm(), 1e-15);
  EXPECT_EQ(SO3d::vee(SO3d::hat(u)), u);  // exact for skew input
  EXPECT_EQ(SO3d::hat(u) + SO3d::hat(u).transpose(), Mat3::Zero());
  // seed 001 eq (21)-(22): Omega = (theta, beta, alpha) -> [[0,-a,b],[a,0,-t],[-b,t,0]]
  const Mat3 W = SO3d::hat(Vec3(1, 2, 3));
  EXPECT_EQ(W(0, 1), -3);
  EXPECT_EQ(W(0, 2), 2);
  EXPECT_EQ(W(1, 2), -1);
}

TEST(SO3Algebra, BodyUpdateOfSeed001Eq63IntegratesConstantRatesExactly) {
  // R_{t+h} = R_t exp(hat(w) h) with constant w: after N steps R = exp(N h w).
  const Vec3 w(0.4, -1.1, 0.8);
  constexpr double h = 1e-3;
  constexpr int kSteps = 2000;
  SO3d R;
  for (int k = 0; k < kSteps; ++k) R = R.rplus(h * w);
  EXPECT_LT((R.matrix() - SO3d::exp(kSteps * h * w).matrix()).norm(), 2e-13);
}

TEST(SO3Algebra, LongProductsStayUnitNorm) {
  // compose renormalises: after 10^6 products |q| - 1 stays at round-off,
  // where an unnormalised product would random-walk to ~1e-13.
  std::mt19937 rng(3);
  SO3d R;
  const SO3d a = SO3d::sampleUniform(rng), b = SO3d::sampleUniform(rng);
  for (int k = 0; k < 1000000; ++k) R = R * ((k % 2) ? a : b);
  EXPECT_LT(std::abs(R.quaternion().norm() - 1.0), 4e-16);
}

TEST(SO3Algebra, ComposeMatchesTheHamiltonProductInLongDouble) {
  // compose's double kernel (SSE2 packets, detail::renormalizedProduct) against
  // the same formula, (a (x) b)(2 - (|a|^2 + |b|^2)/2), in long double through
  // Eigen's product; inputs unit to round-off and off by up to 1e-8 (which
  // the factor must pull back to |p| - 1 = O(1e-16)).
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> off(-1e-8, 1e-8);
  using QL = Eigen::Quaternion<long double>;
  double worst = 0.0, worst_norm = 0.0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Quaterniond a = SO3d::sampleUniform(rng).quaternion(), b = SO3d::sampleUniform(rng).quaternion();
    if (k % 2 == 1) {
      a.coeffs() *= 1.0 + off(rng);
      b.coeffs() *= 1.0 + off(rng);
    }
    const Eigen::Quaterniond p = detail::renormalizedProduct(a, b);
    const QL pl = detail::renormalizedProduct<long double>(a.cast<long double>(), b.cast<long double>());
    worst = std::max(worst, static_cast<double>((p.coeffs().cast<long double>() - pl.coeffs()).norm()));
    worst_norm = std::max(worst_norm, std::abs(p.norm() - 1.0));
    if (k % 2 == 0) {  // and compose is this kernel
      const SO3d c = SO3d::fromQuaternionUnchecked(a) * SO3d::fromQuaternionUnchecked(b);
      ASSERT_EQ(c.quaternion().coeffs(), p.coeffs());
    }
  }
  EXPECT_LT(worst, 5e-16);
  // |f (a (x) b)|^2 = 1 + e_a e_b - (3/4)(e_a + e_b)^2 + O(e^3) for |a|^2 = 1 + e_a,
  // |b|^2 = 1 + e_b; with |e| <= 2e-8 that is >= 1 - 8e-16, |p| - 1 >= -4e-16,
  // plus round-off. Without the factor |p| - 1 would reach 2e-8.
  EXPECT_LT(worst_norm, 1e-15);
}

TEST(SO3Jacobians, ActRplusRminusMatchFiniteDifferences) {
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const SO3d R = SO3d::sampleUniform(rng), S = SO3d::sampleUniform(rng);
    const Vec3 v = test::randomVectorOfNorm(rng, 2.0), d = test::randomVectorOfNorm(rng, 1.3);
    Mat3 J_R, J_v;
    (void)R.act(v, &J_R, &J_v);
    const auto actR = [&](const SO3d& X) { return X.act(v); };
    const auto actv = [&](const Vec3& p) { return R.act(p); };
    EXPECT_LT((tangentJacobian<3, 3>(actR, R, grpPlus, vecMinus) - J_R).norm(), kFdTolerance);
    EXPECT_LT((tangentJacobian<3, 3>(actv, v, vecPlus, vecMinus) - J_v).norm(), kFdTolerance);

    Mat3 J_out_R, J_out_d;
    (void)R.rplus(d, &J_out_R, &J_out_d);
    const auto plusR = [&](const SO3d& X) { return X.rplus(d); };
    const auto plusd = [&](const Vec3& e) { return R.rplus(e); };
    EXPECT_LT((tangentJacobian<3, 3>(plusR, R, grpPlus, grpMinus) - J_out_R).norm(), kFdTolerance);
    EXPECT_LT((tangentJacobian<3, 3>(plusd, d, vecPlus, grpMinus) - J_out_d).norm(), kFdTolerance);

    Mat3 J_m_R, J_m_S;
    (void)R.rminus(S, &J_m_R, &J_m_S);
    const auto minR = [&](const SO3d& X) { return X.rminus(S); };
    const auto minS = [&](const SO3d& X) { return R.rminus(X); };
    EXPECT_LT((tangentJacobian<3, 3>(minR, R, grpPlus, vecMinus) - J_m_R).norm(), 1e-6);
    EXPECT_LT((tangentJacobian<3, 3>(minS, S, grpPlus, vecMinus) - J_m_S).norm(), 1e-6);
  }
}

// ---------------------------------------------------------------- ceres::Jet

using J3 = ceres::Jet<double, 3>;
using J4 = ceres::Jet<double, 4>;

// Jet derivative of f: R^n -> R^m against central differences of f<double>.
template <int N, int M, typename F>
void expectJetMatchesFiniteDifferences(const F& f, const Eigen::Matrix<double, N, 1>& x,
                                       double tol, const std::string& what) {
  using Jet = ceres::Jet<double, N>;
  Eigen::Matrix<Jet, N, 1> xj;
  for (int i = 0; i < N; ++i) xj(i) = Jet(x(i), i);
  const Eigen::Matrix<Jet, M, 1> yj = f(xj);
  const auto fd = [&](const Eigen::Matrix<double, N, 1>& p) { return f(p); };
  const Eigen::Matrix<double, M, N> J_fd = tangentJacobian<M, N>(fd, x, vecPlus, vecMinus);
  for (int r = 0; r < M; ++r) {
    for (int c = 0; c < N; ++c) {
      EXPECT_NEAR(yj(r).v(c), J_fd(r, c), tol) << what << " d out(" << r << ")/d in(" << c << ")";
    }
  }
}

template <typename T>
Eigen::Matrix<T, 4, 1> expCoeffs(const Eigen::Matrix<T, 3, 1>& w) {
  return SO3<T>::exp(w).quaternion().coeffs();
}
template <typename T>
Eigen::Matrix<T, 3, 1> logOfQuaternion(const Eigen::Matrix<T, 4, 1>& p) {
  Eigen::Quaternion<T> q(p(3), p(0), p(1), p(2));
  return SO3<T>::fromQuaternionUnchecked(q.normalized()).log();
}
template <typename T>
Eigen::Matrix<T, 9, 1> jrInvEntries(const Eigen::Matrix<T, 3, 1>& w) {
  const Eigen::Matrix<T, 3, 3> J = SO3<T>::rightJacobianInverse(w);
  return Eigen::Map<const Eigen::Matrix<T, 9, 1>>(J.data());
}
template <typename T>
Eigen::Matrix<T, 9, 1> jrEntries(const Eigen::Matrix<T, 3, 1>& w) {
  const Eigen::Matrix<T, 3, 3> J = SO3<T>::rightJacobian(w);
  return Eigen::Map<const Eigen::Matrix<T, 9, 1>>(J.data());
}

TEST(SO3Jets, ExpDerivativeIsExactAtTheIdentity) {
  // No sqrt(|w|^2): d q / d w at w = 0 is exactly (I/2 ; 0).
  Eigen::Matrix<J3, 3, 1> w;
  for (int i = 0; i < 3; ++i) w(i) = J3(0.0, i);
  const auto q = SO3<J3>::exp(w).quaternion();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(q.vec()(i).v(j), i == j ? 0.5 : 0.0);
    EXPECT_EQ(q.w().v(i), 0.0);
    EXPECT_TRUE(std::isfinite(q.w().a));
  }
  // and log(exp(w)) has derivative I there, through the log's series branch
  const auto u = SO3<J3>::exp(w).log();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_EQ(u(i).v(j), i == j ? 1.0 : 0.0);
  }
}

TEST(SO3Jets, DerivativesMatchFiniteDifferencesOnBothSidesOfEveryBranch) {
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  // exp: short Taylor kernels up to theta = 1/4, Chebyshev up to pi, sin/cos beyond.
  for (double t : {0.1, 0.25 * (1 - 1e-6), 0.25 * (1 + 1e-6), 2.0, kPi * (1 - 1e-6),
                   kPi * (1 + 1e-6), 4.0}) {
    expectJetMatchesFiniteDifferences<3, 4>([](const auto& w) { return expCoeffs(w); },
                                            Vec3(t * axis), 1e-8, "exp at " + std::to_string(t));
    expectJetMatchesFiniteDifferences<3, 9>([](const auto& w) { return jrEntries(w); },
                                            Vec3(t * axis), 1e-8, "Jr at " + std::to_string(t));
  }
  // Jr^-1: Taylor polynomial up to theta = 1/4, Chebyshev up to pi, closed
  // form (S - C)/(z S) beyond.
  for (double t : {0.0, 1e-3, 0.25 * (1 - 1e-6), 0.25 * (1 + 1e-6), 0.5, kPi * (1 - 1e-6),
                   kPi * (1 + 1e-6), 4.0}) {
    expectJetMatchesFiniteDifferences<3, 9>([](const auto& w) { return jrInvEntries(w); },
                                            Vec3(t * axis), 1e-8, "Jr^-1 at " + std::to_string(t));
  }
  // log: series below sin^2(theta/2) = kLogSeriesMaxSinHalfSq, atan2 above,
  // and w < 0 (theta > pi as a quaternion) flips to the other hemisphere.
  const double t_log = 2 * std::asin(std::sqrt(kLogSeriesMaxSinHalfSq));
  for (double t : {0.0, t_log * (1 - 1e-4), t_log * (1 + 1e-4), 1.0, kPi - 1e-3, kPi + 1e-3}) {
    const Eigen::Vector4d p(std::sin(t / 2) * axis.x(), std::sin(t / 2) * axis.y(),
                            std::sin(t / 2) * axis.z(), std::cos(t / 2));
    expectJetMatchesFiniteDifferences<4, 3>([](const auto& q) { return logOfQuaternion(q); }, p,
                                            1e-7, "log at " + std::to_string(t));
  }
}

// D(z) = (1 - (theta/2) cot(theta/2))/theta^2 and dD/dz in long double from
// the Bernoulli series D = sum_{k>=1} |B_2k| z^(k-1)/(2k)! (Abramowitz &
// Stegun 4.3.70) to k = 10, four terms beyond the kernel's six: the first
// omitted term, |B_22|/22! z^10, is below 1e-29 for z <= 0.1.
struct LongDoubleD {
  long double value, derivative;
};
LongDoubleD bernoulliSeriesD(long double z) {
  // |B_2k| / (2k)!, k = 1..10, as exact fractions in long double
  const long double c[10] = {1.0L / 12,
                             1.0L / 720,
                             1.0L / 30240,
                             1.0L / 1209600,
                             1.0L / 47900160,
                             691.0L / 1307674368000.0L,
                             (7.0L / 6) / 87178291200.0L,
                             (3617.0L / 510) / 20922789888000.0L,
                             (43867.0L / 798) / 6402373705728000.0L,
                             (174611.0L / 330) / 2432902008176640000.0L};
  long double v = 0, d = 0;
  for (int k = 9; k >= 0; --k) {
    v = v * z + c[k];
    if (k >= 1) d = d * z + k * c[k];
  }
  return {v, d};
}

TEST(SO3Kernels, JrInvQuadraticJetDerivativeOnBothSidesOfTheTaylorSwitch) {
  // jrInvQuadratic takes a Taylor polynomial up to z = kShortKernelMaxAngleSq
  // and a Chebyshev fit above: value and Jet derivative must be those of D on
  // both sides, and continuous across the switch to round-off.
  using J1 = ceres::Jet<double, 1>;
  // the reference series against the closed form, where that loses no digits
  for (long double z : {0.04L, 0.0625L, 0.09L}) {
    const long double x = std::sqrt(z) / 2;
    EXPECT_NEAR(static_cast<double>(bernoulliSeriesD(z).value),
                static_cast<double>((1 - x * std::cos(x) / std::sin(x)) / z), 1e-17);
  }
  const double zs = detail::kShortKernelMaxAngleSq;
  double worst_value = 0, worst_derivative = 0;
  for (double z : {0.0, 1e-6, 1e-3, 0.03, zs * (1 - 1e-12), zs, zs * (1 + 1e-12), zs * (1 + 1e-6),
                   0.07, 0.1}) {
    const J1 d = detail::jrInvQuadratic(J1(z, 0));
    const LongDoubleD ref = bernoulliSeriesD(static_cast<long double>(z));
    worst_value = std::max<double>(worst_value, std::abs(static_cast<long double>(d.a) - ref.value));
    worst_derivative =
        std::max<double>(worst_derivative, std::abs(static_cast<long double>(d.v(0)) - ref.derivative));
    EXPECT_EQ(d.a, detail::jrInvQuadratic(z)) << z;  // the Jet's value is the double's
  }
  // Measured: value 1.0e-17 (D ~ 1/12, ulp 1.4e-17), derivative 9.3e-18 (the
  // Chebyshev side; 1.5e-19 on the Taylor side). A Taylor polynomial one term
  // shorter is off by 7.7e-17 in the derivative at the switch and fails here.
  EXPECT_LE(worst_value, 2e-17);
  EXPECT_LE(worst_derivative, 2e-17);
  // no jump at the switch beyond round-off (the next double up is 1.4e-17 away)
  const J1 below = detail::jrInvQuadratic(J1(zs, 0));
  const J1 above = detail::jrInvQuadratic(J1(std::nextafter(zs, 1.0), 0));
  EXPECT_LE(std::abs(above.a - below.a), 2e-17);
  EXPECT_LE(std::abs(above.v(0) - below.v(0)), 2e-17);
}

// ------------------------------------------------------------- conversions

TEST(SO3Conversions, MatrixRoundTripAndShepperdBranches) {
  std::mt19937 rng(9);
  for (int k = 0; k < 1000; ++k) {
    const SO3d R = SO3d::sampleUniform(rng);
    EXPECT_TRUE(SO3d::fromMatrix(R.matrix()).isApprox(R, 1e-15));
  }
  // one rotation per Shepperd branch: identity (w), pi about x, y, z
  for (const Vec3& w : {Vec3(0, 0, 0), Vec3(kPi, 0, 0), Vec3(0, kPi, 0), Vec3(0, 0, kPi)}) {
    const SO3d R = SO3d::exp(w);
    EXPECT_TRUE(SO3d::fromMatrix(R.matrix()).isApprox(R, 1e-15)) << w.transpose();
  }
}

TEST(SO3Conversions, BadMatricesAreRejectedWithAMessageThatNamesTheProblem) {
  Mat3 M = SO3d::exp(Vec3(0.1, 0.2, 0.3)).matrix();
  Mat3 nan = M;
  nan(0, 1) = std::nan("");
  EXPECT_THAT(errorOf([&] { SO3d::fromMatrix(nan); }), HasSubstr("entry (0, 1) is nan"));
  Mat3 inf = M;
  inf(2, 2) = kInf;
  EXPECT_THAT(errorOf([&] { SO3d::fromMatrix(inf); }), HasSubstr("not a finite number"));
  EXPECT_THAT(errorOf([&] { SO3d::fromMatrix(1.01 * M); }), HasSubstr("not orthonormal"));
  Mat3 sheared = M;
  sheared(0, 1) += 1e-6;
  EXPECT_THAT(errorOf([&] { SO3d::fromMatrix(sheared); }), HasSubstr("not orthonormal"));
  EXPECT_THAT(errorOf([&] { SO3d::fromMatrix(-M); }), HasSubstr("reflection"));
  // within tolerance is accepted and comes out exactly orthonormal
  Mat3 close = M;
  close(0, 0) += 1e-11;
  const Mat3 R = SO3d::fromMatrix(close).matrix();
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-15);
}

TEST(SO3Conversions, QuaternionsAreChecked) {
  using Q = Eigen::Quaterniond;
  EXPECT_THAT(errorOf([] { SO3d::fromQuaternion(Q(2, 0, 0, 0)); }), HasSubstr("|q| = 2"));
  EXPECT_THAT(errorOf([] { SO3d::fromQuaternion(Q(1, std::nan(""), 0, 0)); }),
              HasSubstr("component x is nan"));
  EXPECT_THAT(errorOf([] { SO3d::fromQuaternionNormalizing(Q(0, 0, 0, 0)); }),
              HasSubstr("zero norm"));
  EXPECT_THAT(errorOf([] { SO3d::fromQuaternionNormalizing(Q(0, 0, kInf, 0)); }),
              HasSubstr("component y is inf"));
  const SO3d R = SO3d::fromQuaternionNormalizing(Q(2, 0, 0, 2));
  EXPECT_TRUE(R.isApprox(SO3d::exp(Vec3(0, 0, kPi / 2)), 1e-15));
  EXPECT_EQ(errorOf([] { SO3d::fromQuaternion(Q(1 + 1e-12, 0, 0, 0)); }), "");
}

TEST(SO3Conversions, AxisAngle) {
  const SO3d R = SO3d::fromAxisAngle(Vec3(0, 0, 2), kPi / 3);
  EXPECT_TRUE(R.isApprox(SO3d::exp(Vec3(0, 0, kPi / 3)), 1e-15));
  const AxisAngle<double> aa = R.toAxisAngle();
  EXPECT_NEAR(aa.angle, kPi / 3, 1e-15);
  EXPECT_LT((aa.axis - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_EQ(SO3d().toAxisAngle().axis, Vec3::UnitX());  // documented convention
  EXPECT_THAT(errorOf([] { SO3d::fromAxisAngle(Vec3::Zero(), 1.0); }), HasSubstr("zero length"));
  EXPECT_THAT(errorOf([] { SO3d::fromAxisAngle(Vec3::UnitX(), std::nan("")); }),
              HasSubstr("not finite"));
}

// seed 000 eq (5.16) written out, with the corrected (1,3) entry.
Mat3 seedYawPitchRollMatrix(double psi, double theta, double phi, bool as_printed) {
  const double cps = std::cos(psi), sps = std::sin(psi), ct = std::cos(theta),
               st = std::sin(theta), cph = std::cos(phi), sph = std::sin(phi);
  Mat3 T;
  T << cps * ct, cps * st * sph - sps * cph,
      as_printed ? cps * st * cph - sps * sph : cps * st * cph + sps * sph,  //
      sps * ct, sps * st * sph + cps * cph, sps * st * cph - cps * sph,      //
      -st, ct * sph, ct * cph;
  return T;
}

TEST(SO3Conversions, YawPitchRollIsSeed000Eq516WithTheT13TypoCorrected) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), pitch(-1.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    const double psi = ang(rng), theta = pitch(rng), phi = ang(rng);
    const Mat3 R = SO3d::fromYawPitchRoll(psi, theta, phi).matrix();
    EXPECT_LT((R - seedYawPitchRollMatrix(psi, theta, phi, false)).norm(), 1e-14);
    // the printed t13 (with "-") is not a rotation's entry unless s(psi) s(phi) = 0
    if (std::abs(std::sin(psi) * std::sin(phi)) > 0.1) {
      EXPECT_GT(std::abs(R(0, 2) - seedYawPitchRollMatrix(psi, theta, phi, true)(0, 2)), 0.2);
    }
    const YawPitchRoll<double> ypr = SO3d::fromYawPitchRoll(psi, theta, phi).toYawPitchRoll();
    EXPECT_NEAR(ypr.yaw, psi, 1e-12);
    EXPECT_NEAR(ypr.pitch, theta, 1e-12);
    EXPECT_NEAR(ypr.roll, phi, 1e-12);
  }
}

TEST(SO3Conversions, YawPitchRollAtGimbalLockIsDefinedAndRoundTrips) {
  for (double pitch : {kPi / 2, -kPi / 2}) {
    for (double delta : {0.0, 1e-12, -1e-10, 1e-7, -1e-4}) {
      const SO3d R = SO3d::fromYawPitchRoll(0.7, pitch + delta, -0.4);
      const YawPitchRoll<double> ypr = R.toYawPitchRoll();
      const SO3d back = SO3d::fromYawPitchRoll(ypr.yaw, ypr.pitch, ypr.roll);
      EXPECT_LT((back.matrix() - R.matrix()).norm(), 3e-15) << pitch << " " << delta;
      EXPECT_LE(std::abs(ypr.pitch), kPi / 2);
      // beyond +-90 deg the same rotation has pitch +-pi - (pitch + delta)
      const double folded = std::abs(pitch + delta) <= kPi / 2
                                ? pitch + delta
                                : std::copysign(kPi, pitch) - (pitch + delta);
      EXPECT_NEAR(ypr.pitch, folded, 1e-9);
    }
  }
  // Exactly at the lock (r21 = r22 = 0): roll is 0 and yaw carries psi - phi.
  const double c = std::cos(-1.1), s = std::sin(-1.1);  // phi - psi = -1.1
  Mat3 lock;
  lock << 0, s, c, 0, c, -s, -1, 0, 0;
  const YawPitchRoll<double> ypr = SO3d::fromMatrix(lock).toYawPitchRoll();
  EXPECT_EQ(ypr.roll, 0.0);
  EXPECT_NEAR(ypr.pitch, kPi / 2, 1e-15);
  EXPECT_NEAR(ypr.yaw, 1.1, 1e-15);
  EXPECT_LT((SO3d::fromYawPitchRoll(ypr.yaw, ypr.pitch, ypr.roll).matrix() - lock).norm(), 3e-15);
  EXPECT_THAT(errorOf([] { SO3d::fromYawPitchRoll(0.0, kNaN, 0.0); }), HasSubstr("finite"));
}

TEST(SO3Conversions, NearestRotationProjects) {
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 1e-4);
  for (int k = 0; k < 50; ++k) {
    const Mat3 R = SO3d::sampleUniform(rng).matrix();
    Mat3 M = R;
    for (int i = 0; i < 9; ++i) M.data()[i] += noise(rng);
    const Mat3 P = nearestRotation(M);
    EXPECT_LT((P.transpose() * P - Mat3::Identity()).norm(), 5e-15);  // U D V^T in double
    EXPECT_GT(P.determinant(), 0.0);
    EXPECT_LT((P - R).norm(), 1e-3);
    EXPECT_LE((P - M).norm(), (R - M).norm() + 1e-15);  // nearer than the original
    EXPECT_LT((nearestRotation(P) - P).norm(), 1e-14);   // idempotent
  }
  EXPECT_GT(nearestRotation(-Mat3::Identity()).determinant(), 0.0);
  EXPECT_THAT(errorOf([] { nearestRotation(Vec3(1, 0, 0) * Vec3(1, 0, 0).transpose()); }),
              HasSubstr("rank < 2"));
  Mat3 nan = Mat3::Identity();
  nan(1, 1) = kNaN;
  EXPECT_THAT(errorOf([&] { nearestRotation(nan); }), HasSubstr("NaN"));
}

// ----------------------------------------------- interpolation and sampling

TEST(SO3Geodesics, InterpolationFollowsTheShorterArcAtConstantRate) {
  std::mt19937 rng(19);
  for (int k = 0; k < 50; ++k) {
    const SO3d a = SO3d::sampleUniform(rng), b = SO3d::sampleUniform(rng);
    EXPECT_TRUE(SO3d::interpolate(a, b, 0.0).isApprox(a, 1e-15));
    EXPECT_TRUE(SO3d::interpolate(a, b, 1.0).isApprox(b, 1e-13));
    const double total = SO3d::angularDistance(a, b);
    EXPECT_LE(total, kPi);
    for (double t : {0.25, 0.5, 0.8}) {
      const SO3d m = SO3d::interpolate(a, b, t);
      EXPECT_NEAR(SO3d::angularDistance(a, m), t * total, 1e-12);
      EXPECT_NEAR(SO3d::angularDistance(m, b), (1 - t) * total, 1e-12);
    }
  }
}

TEST(SO3Geodesics, UniformSamplesHaveTheHaarAngleDistribution) {
  // Haar measure: E[R] = 0 and P(angle <= t) = (t - sin t)/pi.
  std::mt19937 rng(23);
  constexpr int kN = 20000;
  Mat3 mean = Mat3::Zero();
  const double ts[] = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0};
  int below[6] = {};
  for (int k = 0; k < kN; ++k) {
    const SO3d R = SO3d::sampleUniform(rng);
    mean += R.matrix() / kN;
    const double angle = R.log().norm();
    for (int i = 0; i < 6; ++i) below[i] += angle <= ts[i];
  }
  // 4 sigma of the sample mean (entries have variance 1/3): 4/sqrt(3 kN) = 0.016
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 0.017);
  for (int i = 0; i < 6; ++i) {
    const double p = (ts[i] - std::sin(ts[i])) / kPi;
    const double sigma = std::sqrt(p * (1 - p) / kN);
    EXPECT_NEAR(static_cast<double>(below[i]) / kN, p, 4 * sigma + 1e-12) << ts[i];
  }
}

}  // namespace
}  // namespace liedyn
