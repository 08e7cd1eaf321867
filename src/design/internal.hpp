// src/design/internal.hpp — what src/design/design.cpp (the problem, the
// solve, the report) and src/design/defect.cpp (the one translation unit
// with ceres::Jet through the integrators) share. Private to liedyn::design.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include <ceres/cost_function.h>

#include "liedyn/design/design.hpp"
#include "liedyn/quad/shooting.hpp"

namespace liedyn::design::internal {

// Parameter blocks: the pose in SO3xR3Manifold's ambient order, the
// velocities (v_E, omega_B), the four knot speeds (or control points).
constexpr int kPose = 7, kPoseTangent = 6, kVel = 6, kKnot = 4, kDefect = 12;

/// Throws InvalidArgument naming the first problem of the problem or options.
void validateProblem(const DesignProblem& p, const DesignOptions& o);

/// The continuity defect weight (y_b (-) Phi(y_a)) of one shooting interval
/// [ta, tb] inside the knot interval [t0, t1] of a schedule with that
/// interpolation, flown by the design method `method` with steps of at most
/// h; parameter blocks y_a's pose and velocities, the interval's control
/// blocks (2 linear, 4 bspline), y_b's pose and velocities. AutoDiff: the
/// hand-assembled Jacobian (defect.cpp); numeric: ceres::NumericDiffCostFunction
/// (CENTRAL), linear only. `vehicle` must outlive the cost.
ceres::CostFunction* makeDefectCost(const VehicleParams* vehicle, std::string_view method, Interpolation interpolation,
                                    double t0, double t1, double ta, double tb, double h, double weight, bool numeric);

/// The weighted terms of a StateTarget at a state (12; absent parts 0):
/// attitude log(R_target^-1 R) [rad], position [m], velocity, angular velocity.
struct TargetCost {
  StateTarget target;
  template <typename T>
  bool operator()(const T* pose, const T* vel, T* r) const {
    const quad::QuadState<T> y = quad::stateFromBlocks(pose, vel);
    Eigen::Map<Eigen::Matrix<T, 12, 1>> out(r);
    out.setZero();
    if (target.attitude) {
      out.template segment<3>(0) = y.X.rotation().rminus(target.attitude->cast<T>()) * T(target.attitude_weight);
    }
    if (target.position) {
      out.template segment<3>(3) =
          (y.X.translation() - target.position->cast<T>()) * T(target.position_weight);
    }
    if (target.velocity) {
      out.template segment<3>(6) = (y.x.template head<3>() - target.velocity->cast<T>()) * T(target.velocity_weight);
    }
    if (target.angular_velocity) {
      out.template segment<3>(9) =
          (y.x.template tail<3>() - target.angular_velocity->cast<T>()) * T(target.angular_velocity_weight);
    }
    return true;
  }
};

}  // namespace liedyn::design::internal
