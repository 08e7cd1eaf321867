// The quadcopter: the Hummingbird preset tracking a 1 m circle at 0.5 rad/s
// under the geometric SE(3) controller (as examples/quad_flight.cpp), the
// dynamics of seed 000 eqs (5.15a-d) with the gyroscopic term, on SO(3) x R^3,
// started on the circle with its velocity.
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/dynamics.hpp"
#include "liedyn/quad/scenarios.hpp"
#include "problem_impl.hpp"

namespace liedyn::compare::internal {
namespace {

using Input = quad::ControlledThrusts<quad::GeometricController>;
using Quad = quad::QuadcopterSystem<Input>;
using Y = State<SO3xR3d, 6>;

/// The circle: centre 1 m up, r = 1 m, 0.5 rad/s (docs/cli.md, "compare").
const Eigen::Vector3d kCentre(0.0, 0.0, 1.0);
constexpr double kRadius = 1.0;
constexpr double kRate = 0.5;

quad::Trajectory circle() { return quad::scenarios::circle(kCentre, kRadius, kRate); }

struct QuadTraits {
  static constexpr bool kConservative = false;
  static constexpr bool kHasTrajectory = true;
  static Quad make() {
    const quad::VehicleParams p = quad::presets::hummingbird();
    return Quad(p, Input(p, quad::GeometricController(p), circle()), quad::Gyroscopic::kIncluded, quad::Wind());
  }
  // On the circle with its velocity, level and not rotating: the transient
  // from rest would saturate the mixer for ~10 ms, a kink in the right-hand
  // side that no method's order survives.
  static Y initial() {
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    x.head<3>() = circle()(0.0).v;
    return {SO3xR3d(SO3d(), circle()(0.0).s), x};
  }
  static double energy(const Quad&, const Y&) { return 0.0; }
  static double casimir(const Quad&, const Y&) { return 0.0; }
  static Eigen::Vector3d commanded(const Quad& q, double t) { return q.model().input().trajectory()(t).s; }
};

}  // namespace

std::unique_ptr<Problem> makeQuadcopterProblem(const ProblemInfo& info) {
  return std::make_unique<ProblemImpl<Quad, QuadTraits>>(info);
}

}  // namespace liedyn::compare::internal
