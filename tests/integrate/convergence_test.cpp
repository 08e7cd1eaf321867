// Measured convergence order of every method: the least-squares slope of
// log(error) against log(h) over four step sizes, against a small-step
// reference, must equal the method's order within 0.1 — on the free rigid
// body of the issue and on a heavy top. The naive "RK4 without dexp^-1"
// is in the suite to show that the test catches it (its slope is 2).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "liedyn/integrate/adaptive.hpp"
#include "liedyn/integrate/commutator_free.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/problems/rigid_body.hpp"
#include "support/numerics.hpp"

namespace liedyn {
namespace {

constexpr double kFinalTime = 10.0;
constexpr double kOrderMargin = 0.1;

// Global error in the group (rotation angle) plus the vector part.
template <typename S>
double distance(const S& a, const S& b) {
  return a.X.rminus(b.X).norm() + (a.x - b.x).norm();
}

using test::logLogSlope;

// Step sizes in the asymptotic range of each order: errors between ~1e-3
// and ~1e-12, well above the reference's ~1e-15. (For order 5 on the free
// body, steps below ~0.03 reach errors of 1e-13, where an h^6 term and the
// reference bend the slope to 4.85: the range starts at 0.2 there.)
std::vector<double> stepSizes(int order) {
  const double h0 = order == 1 ? 0.01 : order == 2 ? 0.02 : order == 3 ? 0.05 : order == 4 ? 0.1 : 0.2;
  return {h0, h0 / 2, h0 / 4, h0 / 8};
}

// final_time and step_scale adapt the step sizes to the problem's time scale.
template <typename Method, typename Sys>
double measuredOrder(const Sys& sys, const StateOf<Sys>& y0, double final_time, double step_scale,
                     std::vector<double>* errors) {
  // Reference: the order-5 RKMK-DP5 at h = 1e-3 (step_scale-adjusted), error ~1e-15.
  RkmkDormandPrince5 ref;
  const StateOf<Sys> y_ref = ref.integrate(sys, y0, 0.0, final_time, step_scale * 1e-3);
  std::vector<double> hs = stepSizes(Method::kOrder), errs;
  for (double& h : hs) {
    h *= step_scale;
    Method method;
    errs.push_back(distance(method.integrate(sys, y0, 0.0, final_time, h), y_ref));
  }
  if (errors != nullptr) *errors = errs;
  return logLogSlope(hs, errs);
}

template <typename Method>
class Convergence : public ::testing::Test {};

using Methods = ::testing::Types<LieEuler, Rkmk2, Rkmk3, Rkmk4, RkmkMuntheKaasOwren4,
                                 CommutatorFree4, CrouchGrossman3, RkmkDormandPrince5>;
TYPED_TEST_SUITE(Convergence, Methods);

TYPED_TEST(Convergence, OrderOnTheFreeRigidBody) {
  std::vector<double> errs;
  const double p = measuredOrder<TypeParam>(problems::referenceFreeBody(),
                                            problems::referenceFreeBodyState(), kFinalTime, 1.0,
                                            &errs);
  std::printf("free body: %s of order %d, measured %.3f\n", TypeParam::kName, TypeParam::kOrder, p);
  EXPECT_NEAR(p, TypeParam::kOrder, kOrderMargin)
      << TypeParam::kName << " errors " << errs[0] << " .. " << errs[3];
}

TYPED_TEST(Convergence, OrderOnTheHeavyTop) {
  std::vector<double> errs;
  // The top spins at ~8 rad/s and nutates quickly: T = 2 s, steps 1/4 as long
  // (3/16 for order 5, whose largest step is otherwise pre-asymptotic: 5.12).
  const double scale = TypeParam::kOrder == 5 ? 0.1875 : 0.25;
  const double p = measuredOrder<TypeParam>(problems::referenceHeavyTop(),
                                            problems::referenceHeavyTopState(), 2.0, scale, &errs);
  std::printf("heavy top: %s of order %d, measured %.3f\n", TypeParam::kName, TypeParam::kOrder, p);
  EXPECT_NEAR(p, TypeParam::kOrder, kOrderMargin)
      << TypeParam::kName << " errors " << errs[0] << " .. " << errs[3];
}

TEST(Convergence, RungeKuttaWithoutTheDexpInverseCorrectionIsOnlySecondOrder) {
  // The classical RK4 tableau plugged into Y0 exp(sum a_ij k_j) without
  // dexp^-1: the suite above would report order 2 for it, not 4.
  std::vector<double> errs;
  const double p = measuredOrder<NaiveLieRk4>(problems::referenceFreeBody(),
                                              problems::referenceFreeBodyState(), kFinalTime, 1.0,
                                              &errs);
  std::printf("free body: RK4 without dexp^-1, measured %.3f\n", p);
  EXPECT_LT(p, 2.5) << "errors " << errs[0] << " .. " << errs[3];
  EXPECT_GT(p, 1.5);
}

}  // namespace
}  // namespace liedyn
