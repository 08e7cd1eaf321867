// The heavy top (problems/rigid_body.hpp).
#include "liedyn/problems/rigid_body.hpp"
#include "problem_impl.hpp"

namespace liedyn::compare::internal {
namespace {

using Top = problems::HeavyTop<>;
using Y = State<SO3d, 3>;

struct HeavyTopTraits {
  static constexpr bool kConservative = true;
  static constexpr bool kHasTrajectory = false;
  static Top make() { return problems::referenceHeavyTop(); }
  static Y initial() { return problems::referenceHeavyTopState(); }
  static double energy(const Top& top, const Y& y) { return top.energy(y.X, y.x); }
  static double casimir(const Top& top, const Y& y) { return top.casimir(y.X, y.x); }
  static Eigen::Vector3d commanded(const Top&, double) { return Eigen::Vector3d::Zero(); }
};

}  // namespace

std::unique_ptr<Problem> makeHeavyTopProblem(const ProblemInfo& info) {
  return std::make_unique<ProblemImpl<Top, HeavyTopTraits>>(info);
}

}  // namespace liedyn::compare::internal
