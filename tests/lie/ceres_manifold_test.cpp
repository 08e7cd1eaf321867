// The Ceres manifolds of SO3, SE3 and SO3xR3: Ceres' own invariant checks
// (ceres/manifold_test_utils.h), and a rotation-averaging problem solved with
// AutoDiff through liedyn's templated log.
#include <random>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold_test_utils.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include "liedyn/lie/ceres_manifold.hpp"
#include "support/numerics.hpp"

namespace liedyn {
namespace {

using ceres::Vector;
// Ceres' invariant checks use Ridders' differences, good to ~1e-9.
constexpr double kInvariantTolerance = 1e-8;

template <typename G>
Vector ambient(const G& X) {
  Vector p(G::RepSize);
  X.toParameters(p.data());
  return p;
}

template <typename G>
typename G::Tangent randomTangent(std::mt19937& rng, double angle) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  typename G::Tangent u;
  u.template head<3>() = test::randomVectorOfNorm(rng, angle);
  for (int i = 3; i < G::DoF; ++i) u(i) = gauss(rng);
  return u;
}

template <typename G>
void checkInvariants() {
  using namespace ceres;  // NOLINT: the invariant macro names its matchers unqualified
  const LieGroupManifold<G> manifold;
  std::mt19937 rng(37);
  for (double angle : {0.0, 1e-7, 0.5, 2.0, 3.0}) {
    const Vector x = ambient(G::exp(randomTangent<G>(rng, angle)));
    Vector y = ambient(G::exp(randomTangent<G>(rng, 2.5)));
    // q and -q are one rotation, but Ceres compares ambient vectors: Plus(x, d)
    // stays in x's hemisphere (x exp(d) has q_x . q = cos(|d|/2) > 0), so take
    // the representative of y in that hemisphere.
    if (x.head<4>().dot(y.head<4>()) < 0) y.head<4>() *= -1.0;
    const Vector delta = randomTangent<G>(rng, 1.0);
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kInvariantTolerance);
  }
}

TEST(CeresManifold, SO3SatisfiesCeresInvariants) { checkInvariants<SO3d>(); }
TEST(CeresManifold, SE3SatisfiesCeresInvariants) { checkInvariants<SE3d>(); }
TEST(CeresManifold, SO3xR3SatisfiesCeresInvariants) { checkInvariants<SO3xR3d>(); }

// r_i = log(R_i^-1 R): at the minimiser of sum |r_i|^2 the gradient
// sum Jr^-1(r_i)^T r_i = sum r_i vanishes (Jr^-1(r)^T r = r), so the solution
// is the Karcher mean of the R_i.
struct RotationResidual {
  SO3d measured_inverse;
  template <typename T>
  bool operator()(const T* q, T* residual) const {
    const SO3<T> R =
        SO3<T>::fromQuaternionUnchecked(Eigen::Quaternion<T>(q[3], q[0], q[1], q[2]));
    Eigen::Map<Eigen::Matrix<T, 3, 1>>{residual} =
        measured_inverse.template cast<T>().compose(R).log();
    return true;
  }
};

TEST(CeresManifold, RotationAveragingWithAutoDiffConvergesToTheKarcherMean) {
  std::mt19937 rng(41);
  const SO3d truth = SO3d::exp(Eigen::Vector3d(0.4, -2.2, 1.0));
  std::vector<SO3d> measurements;
  for (int i = 0; i < 30; ++i) measurements.push_back(truth.rplus(test::randomVectorOfNorm(rng, 0.2)));

  double q[4];
  SO3d().toParameters(q);  // start at the identity, 2.5 rad away
  ceres::Problem problem;
  for (const SO3d& Ri : measurements) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RotationResidual, 3, 4>(new RotationResidual{Ri.inverse()}),
        nullptr, q);
  }
  problem.SetManifold(q, new SO3Manifold);
  ceres::Solver::Options options;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();

  const SO3d estimate = SO3d::fromQuaternion(Eigen::Quaterniond(q[3], q[0], q[1], q[2]));
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  for (const SO3d& Ri : measurements) gradient += estimate.rminus(Ri);
  // Ceres stops on a relative cost change of 1e-16; near the minimum the cost
  // changes by ~|g|^2/N, so the gradient left is ~sqrt(1e-16 * cost * N) ~ 1e-7.
  EXPECT_LT(gradient.norm(), 1e-6) << summary.FullReport();

  // The same mean by the classical fixed-point iteration R <- R exp(mean_i log(R^-1 R_i)).
  SO3d karcher = measurements.front();
  for (int it = 0; it < 50; ++it) {
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (const SO3d& Ri : measurements) step += Ri.rminus(karcher) / measurements.size();
    karcher = karcher.rplus(step);
  }
  EXPECT_LT(SO3d::angularDistance(estimate, karcher), 1e-7);
  // and the mean of 30 samples of spread 0.2 rad lies near the truth
  EXPECT_LT(SO3d::angularDistance(estimate, truth), 0.1);
}

}  // namespace
}  // namespace liedyn
