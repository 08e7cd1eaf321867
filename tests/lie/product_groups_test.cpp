// SE3 and SO3xR3: the two ways to pair an attitude with a position. Both are
// groups on the same set; they compose differently (semidirect vs direct
// product), and their exp differ by the left Jacobian of SO(3).
#include <random>

#include <gtest/gtest.h>

#include "liedyn/lie/se3.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "support/numerics.hpp"

namespace liedyn {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;

TEST(ProductGroups, SE3AndSO3xR3ComposeDifferently) {
  const SO3d R1 = SO3d::exp(Vec3(0, 0, 1.2)), R2 = SO3d::exp(Vec3(0.3, -0.1, 0.4));
  const Vec3 t1(1, 2, 3), t2(-0.5, 0.25, 2);
  const SE3d a(R1, t1), b(R2, t2);
  const SO3xR3d c(R1, t1), d(R2, t2);
  // rotations compose alike ...
  EXPECT_TRUE((a * b).rotation().isApprox((c * d).rotation(), 1e-15));
  // ... translations do not: t1 + R1 t2 versus t1 + t2
  EXPECT_LT(((a * b).translation() - (t1 + R1.matrix() * t2)).norm(), 1e-15);
  EXPECT_LT(((c * d).translation() - (t1 + t2)).norm(), 1e-15);
  EXPECT_GT(((a * b).translation() - (c * d).translation()).norm(), 0.5);
  // and agree when the first rotation is the identity
  const SE3d a0(SO3d(), t1);
  const SO3xR3d c0(SO3d(), t1);
  EXPECT_LT(((a0 * b).translation() - (c0 * d).translation()).norm(), 1e-15);
  // inverse: (R^T, -R^T t) versus (R^T, -t)
  EXPECT_LT((a.inverse().translation() + R1.matrix().transpose() * t1).norm(), 1e-15);
  EXPECT_LT((c.inverse().translation() + t1).norm(), 1e-15);
}

TEST(ProductGroups, ExpOfSE3IsTheScrewMotionAndOfSO3xR3TheStraightLine) {
  Vec6 u;
  u << 0, 0, 1.5, 1.0, 0.0, 0.2;  // rotation about z while moving along x, z
  const SE3d X = SE3d::exp(u);
  const SO3xR3d Y = SO3xR3d::exp(u);
  EXPECT_LT((X.translation() - SO3d::leftJacobian(u.head<3>()) * u.tail<3>()).norm(), 1e-15);
  EXPECT_EQ(Y.translation(), u.tail<3>().eval());
  // SE3: the constant body twist integrated; check against many small steps
  SE3d Z;
  constexpr int kSteps = 4000;
  for (int k = 0; k < kSteps; ++k) Z = Z * SE3d::exp(u / kSteps);
  EXPECT_TRUE(Z.isApprox(X, 1e-12));
}

TEST(ProductGroups, SE3MatrixIsAHomogeneousTransform) {
  std::mt19937 rng(29);
  for (int k = 0; k < 20; ++k) {
    Vec6 u, v;
    u << test::randomVectorOfNorm(rng, 2.0), test::randomVectorOfNorm(rng, 1.0);
    v << test::randomVectorOfNorm(rng, 1.0), test::randomVectorOfNorm(rng, 3.0);
    const SE3d A = SE3d::exp(u), B = SE3d::exp(v);
    EXPECT_LT(((A * B).matrix() - A.matrix() * B.matrix()).norm(), 1e-14);
    const Vec3 p(0.1, -2, 0.7);
    EXPECT_LT((A.act(p) - (A.matrix() * p.homogeneous()).head<3>()).norm(), 1e-14);
  }
}

TEST(ProductGroups, SE3ActJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(31);
  for (int k = 0; k < 10; ++k) {
    Vec6 u;
    u << test::randomVectorOfNorm(rng, 2.0), test::randomVectorOfNorm(rng, 1.0);
    const SE3d X = SE3d::exp(u);
    const Vec3 p = test::randomVectorOfNorm(rng, 1.5);
    Eigen::Matrix<double, 3, 6> J_X;
    Eigen::Matrix3d J_p;
    (void)X.act(p, &J_X, &J_p);
    const auto fX = [&](const SE3d& Y) { return Y.act(p); };
    const auto fp = [&](const Vec3& q) { return X.act(q); };
    EXPECT_LT((test::tangentJacobian<3, 6>(fX, X, test::grpPlus, test::vecMinus) - J_X).norm(),
              test::kFdTolerance);
    EXPECT_LT((test::tangentJacobian<3, 3>(fp, p, test::vecPlus, test::vecMinus) - J_p).norm(),
              test::kFdTolerance);
  }
}

TEST(ProductGroups, SE3JacobiansAcrossTheSeriesThreshold) {
  // Q(phi, rho) switches to its Taylor series below |phi|^2 = kSe3SeriesMaxAngleSq.
  const double t = std::sqrt(kSe3SeriesMaxAngleSq);
  for (double angle : {0.0, 1e-8, t * (1 - 1e-6), t * (1 + 1e-6), 0.5}) {
    Vec6 u;
    u << angle * Vec3(0.6, -0.8, 0.0), Vec3(1.0, 2.0, -0.5);
    const auto f = [](const Vec6& w) { return SE3d::exp(w); };
    const auto Jr = test::tangentJacobian<6, 6>(f, u, test::vecPlus, test::grpMinus);
    EXPECT_LT((Jr - SE3d::rightJacobian(u)).norm(), test::kFdTolerance) << angle;
  }
}

}  // namespace
}  // namespace liedyn
