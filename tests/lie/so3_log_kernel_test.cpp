// SO3::log as one polynomial (issue 11): the kernel L(u) = theta/sin(theta/2)
// against long double on a dense grid, log of many random rotations against
// the long-double closed form 2 atan2(|v|, |w|) v/|v|, and the Newton
// rescaling of a quaternion whose norm is off by up to 1e-8.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "liedyn/core/random.hpp"
#include "liedyn/lie/so3.hpp"

namespace {

using liedyn::SO3d;
using LD = long double;

LD refL(LD u) {  // 2 acos(1 - u) / sqrt(u (2 - u)), u in [0, 1]
  if (u == 0) return 2;
  if (u < 1e-6L) return 2 + u * (2.0L / 3 + u * (4.0L / 15));  // next term 4u^3/35 < 1.2e-19
  return 2 * std::acos(1 - u) / std::sqrt(u * (2 - u));
}

Eigen::Matrix<LD, 3, 1> refLog(const Eigen::Quaterniond& q) {
  LD w = static_cast<LD>(q.w());
  Eigen::Matrix<LD, 3, 1> v = q.vec().cast<LD>();
  if (w < 0) {
    w = -w;
    v = -v;
  }
  const LD r = v.norm();
  if (r == 0) return Eigen::Matrix<LD, 3, 1>::Zero();
  return (2 * std::atan2(r, w) / r) * v;
}

double scaledError(const Eigen::Vector3d& ours, const Eigen::Matrix<LD, 3, 1>& ref) {
  const LD scale = std::max<LD>(1.0L, ref.cwiseAbs().maxCoeff());
  return static_cast<double>((ours.cast<LD>() - ref).cwiseAbs().maxCoeff() / scale);
}

TEST(SO3LogKernel, PolynomialMatchesLongDoubleOnADenseGrid) {
  double worst = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double u = i / 20000.0;
    const LD ref = refL(static_cast<LD>(u));
    const double ours = 2.0 + u * liedyn::detail::polynomial<1>(liedyn::detail::kLogCoeffs, u);  // as SO3::log
    worst = std::max(worst, static_cast<double>(std::abs(static_cast<LD>(ours) - ref) / ref));
  }
  std::printf("L(u): max relative error %.2e on 20001 points of [0, 1]\n", worst);
  EXPECT_LE(worst, 2.5e-16);  // fit 9e-18 relative, the rest is the rounding of 2 + u Q(u)
}

TEST(SO3LogKernel, LogOfRandomRotationsMatchesTheLongDoubleClosedForm) {
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst = 0;
  for (int k = 0; k < 100000; ++k) {
    // angles uniform in [0, pi], and every fourth one small (down to 1e-12)
    const double angle = (k % 4 == 3) ? std::pow(10.0, -12.0 * unit(rng)) : std::numbers::pi * unit(rng);
    const Eigen::Vector3d axis = liedyn::drawVector3(gauss, rng).normalized();
    const SO3d R = SO3d::exp(angle * axis);
    worst = std::max(worst, scaledError(R.log(), refLog(R.quaternion())));
    // the other hemisphere: -q is the same rotation
    const SO3d S = SO3d::fromQuaternionUnchecked(Eigen::Quaterniond(-R.quaternion().coeffs()));
    worst = std::max(worst, scaledError(S.log(), refLog(S.quaternion())));
  }
  std::printf("log: max scaled error %.2e over 2e5 quaternions\n", worst);
  EXPECT_LE(worst, 4e-16);
}

TEST(SO3LogKernel, NormErrorsUpTo1e8AreDividedOut) {
  // The closed form is invariant to the scale of q; the polynomial sees
  // q / |q| through one Newton step, whose error is 3 e^2 / 8 for
  // |q|^2 = 1 + e: below 1.5e-16 for | |q| - 1 | <= 1e-8.
  std::mt19937 rng(12);
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    const SO3d R = SO3d::sampleUniform(rng);
    for (double scale : {1.0 - 1e-8, 1.0 - 1e-12, 1.0 + 1e-12, 1.0 + 1e-8}) {
      const Eigen::Quaterniond q(scale * R.quaternion().coeffs());
      worst = std::max(worst, scaledError(SO3d::fromQuaternionUnchecked(q).log(), refLog(q)));
    }
  }
  std::printf("log of |q| = 1 +- 1e-8: max scaled error %.2e\n", worst);
  EXPECT_LE(worst, 5.5e-16);  // the 4e-16 of unit quaternions + the Newton step's 1.5e-16
}

}  // namespace
