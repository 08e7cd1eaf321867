// The free rigid body and the Dzhanibekov flip (one system type, one unit).
#include "liedyn/problems/rigid_body.hpp"
#include "problem_impl.hpp"

namespace liedyn::compare::internal {
namespace {

using Body = problems::FreeRigidBody<>;
using Y = State<SO3d, 3>;

struct FreeBodyBase {
  static constexpr bool kConservative = true;
  static constexpr bool kHasTrajectory = false;
  static double energy(const Body& b, const Y& y) { return b.energy(y.x); }
  static double casimir(const Body& b, const Y& y) { return b.casimir(y.x); }
  static Eigen::Vector3d commanded(const Body&, double) { return Eigen::Vector3d::Zero(); }
};
struct FreeBodyTraits : FreeBodyBase {
  static Body make() { return problems::referenceFreeBody(); }
  static Y initial() { return problems::referenceFreeBodyState(); }
};
struct DzhanibekovTraits : FreeBodyBase {
  static Body make() { return problems::dzhanibekovBody(); }
  static Y initial() { return problems::dzhanibekovState(); }
};

}  // namespace

std::unique_ptr<Problem> makeFreeRigidBodyProblem(const ProblemInfo& info) {
  return std::make_unique<ProblemImpl<Body, FreeBodyTraits>>(info);
}
std::unique_ptr<Problem> makeDzhanibekovProblem(const ProblemInfo& info) {
  return std::make_unique<ProblemImpl<Body, DzhanibekovTraits>>(info);
}

}  // namespace liedyn::compare::internal
