// One property suite, run for every group (SO3, SE3, SO3xR3): the axioms and
// identities that the integrators and the Ceres manifolds rely on, each
// checked on random elements, and every analytic Jacobian against central
// finite differences in the tangent space.
#include <random>

#include <gtest/gtest.h>

#include "liedyn/lie/concept.hpp"
#include "liedyn/lie/se3.hpp"
#include "liedyn/lie/so3.hpp"
#include "liedyn/lie/so3xr3.hpp"
#include "support/numerics.hpp"

namespace liedyn {
namespace {

using test::grpMinus;
using test::grpPlus;
using test::kFdTolerance;
using test::tangentJacobian;
using test::vecMinus;
using test::vecPlus;

// Rotation angles up to 3 rad (log is the principal branch, |phi| <= pi).
constexpr double kMaxTestAngle = 3.0;
constexpr int kSamples = 50;

template <typename G>
typename G::Tangent randomTangent(std::mt19937& rng) {
  std::uniform_real_distribution<double> angle(0.0, kMaxTestAngle);
  std::normal_distribution<double> gauss(0.0, 1.0);
  typename G::Tangent u;
  u.template head<3>() = test::randomVectorOfNorm(rng, angle(rng));
  for (int i = 3; i < G::DoF; ++i) u(i) = gauss(rng);
  return u;
}

template <typename G>
class GroupProperties : public ::testing::Test {
 protected:
  std::mt19937 rng{20261213};
  typename G::Tangent tangent() { return randomTangent<G>(rng); }
  G element() { return G::exp(tangent()); }
};

using Groups = ::testing::Types<SO3d, SE3d, SO3xR3d>;
TYPED_TEST_SUITE(GroupProperties, Groups);

TYPED_TEST(GroupProperties, SatisfiesTheConcept) {
  static_assert(LieGroup<TypeParam>);
  static_assert(LieGroup<typename TypeParam::template Rebind<Jet4>>);
}

TYPED_TEST(GroupProperties, ExpOfLogAndLogOfExp) {
  for (int k = 0; k < kSamples; ++k) {
    const auto u = this->tangent();
    const TypeParam X = TypeParam::exp(u);
    EXPECT_LT((X.log() - u).norm(), 1e-13 * (1.0 + u.norm())) << u.transpose();
    EXPECT_TRUE(TypeParam::exp(X.log()).isApprox(X, 1e-14));
  }
}

TYPED_TEST(GroupProperties, GroupAxioms) {
  for (int k = 0; k < kSamples; ++k) {
    const TypeParam A = this->element(), B = this->element(), C = this->element();
    EXPECT_TRUE(((A * B) * C).isApprox(A * (B * C), 1e-13));
    EXPECT_TRUE((A * A.inverse()).isApprox(TypeParam::identity(), 1e-14));
    EXPECT_TRUE((A.inverse() * A).isApprox(TypeParam::identity(), 1e-14));
    EXPECT_TRUE((A * TypeParam::identity()).isApprox(A, 1e-15));
  }
}

TYPED_TEST(GroupProperties, PlusMinusRoundTrips) {
  for (int k = 0; k < kSamples; ++k) {
    const TypeParam X = this->element(), Y = this->element();
    EXPECT_TRUE(X.rplus(Y.rminus(X)).isApprox(Y, 1e-13));
    EXPECT_TRUE(X.lplus(Y.lminus(X)).isApprox(Y, 1e-13));
  }
}

TYPED_TEST(GroupProperties, AdjointConjugatesExp) {
  // X exp(u) X^-1 = exp(Ad(X) u)
  for (int k = 0; k < kSamples; ++k) {
    const TypeParam X = this->element();
    const auto u = this->tangent();
    const TypeParam lhs = X * TypeParam::exp(u) * X.inverse();
    EXPECT_TRUE(lhs.isApprox(TypeParam::exp(X.Adj() * u), 1e-12));
  }
}

TYPED_TEST(GroupProperties, BracketIsAd) {
  for (int k = 0; k < kSamples; ++k) {
    const auto u = this->tangent(), v = this->tangent();
    EXPECT_LT((TypeParam::bracket(u, v) - TypeParam::ad(u) * v).norm(), 1e-14);
    EXPECT_LT((TypeParam::bracket(u, v) + TypeParam::bracket(v, u)).norm(), 1e-14);
  }
}

TYPED_TEST(GroupProperties, RightAndLeftJacobiansMatchFiniteDifferences) {
  using Tangent = typename TypeParam::Tangent;
  constexpr int N = TypeParam::DoF;
  for (int k = 0; k < 10; ++k) {
    const Tangent u = this->tangent();
    const auto expf = [](const Tangent& w) { return TypeParam::exp(w); };
    // exp(u + d) = exp(u) exp(Jr d):  right minus of the outputs.
    const auto Jr = tangentJacobian<N, N>(expf, u, vecPlus, grpMinus);
    EXPECT_LT((Jr - TypeParam::rightJacobian(u)).norm(), kFdTolerance) << u.transpose();
    // exp(u + d) = exp(Jl d) exp(u):  left minus of the outputs.
    const auto lmin = [](const TypeParam& A, const TypeParam& B) { return A.lminus(B); };
    const auto Jl = tangentJacobian<N, N>(expf, u, vecPlus, lmin);
    EXPECT_LT((Jl - TypeParam::leftJacobian(u)).norm(), kFdTolerance) << u.transpose();
    const typename TypeParam::Jacobian I = TypeParam::Jacobian::Identity();
    EXPECT_LT((TypeParam::rightJacobianInverse(u) * TypeParam::rightJacobian(u) - I).norm(), 1e-13);
    EXPECT_LT((TypeParam::leftJacobianInverse(u) * TypeParam::leftJacobian(u) - I).norm(), 1e-13);
    // Jl = Ad(exp u) Jr
    EXPECT_LT((TypeParam::leftJacobian(u) - TypeParam::exp(u).Adj() * TypeParam::rightJacobian(u))
                  .norm(),
              1e-13);
  }
}

TYPED_TEST(GroupProperties, JacobiansOfComposeInverseExpLog) {
  using Tangent = typename TypeParam::Tangent;
  using Jacobian = typename TypeParam::Jacobian;
  constexpr int N = TypeParam::DoF;
  for (int k = 0; k < 10; ++k) {
    const TypeParam A = this->element(), B = this->element();
    Jacobian J_ab_a, J_ab_b, J_inv, J_exp, J_log;
    (void)A.compose(B, &J_ab_a, &J_ab_b);
    const auto fa = [&](const TypeParam& X) { return X.compose(B); };
    const auto fb = [&](const TypeParam& X) { return A.compose(X); };
    EXPECT_LT((tangentJacobian<N, N>(fa, A, grpPlus, grpMinus) - J_ab_a).norm(), kFdTolerance);
    EXPECT_LT((tangentJacobian<N, N>(fb, B, grpPlus, grpMinus) - J_ab_b).norm(), kFdTolerance);

    (void)A.inverse(&J_inv);
    const auto finv = [](const TypeParam& X) { return X.inverse(); };
    EXPECT_LT((tangentJacobian<N, N>(finv, A, grpPlus, grpMinus) - J_inv).norm(), kFdTolerance);

    const Tangent u = this->tangent();
    (void)TypeParam::exp(u, &J_exp);
    EXPECT_LT((J_exp - TypeParam::rightJacobian(u)).norm(), 1e-15);
    const TypeParam X = TypeParam::exp(u);
    (void)X.log(&J_log);
    const auto flog = [](const TypeParam& Y) { return Y.log(); };
    EXPECT_LT((tangentJacobian<N, N>(flog, X, grpPlus, vecMinus) - J_log).norm(), kFdTolerance);
  }
}

}  // namespace
}  // namespace liedyn
