// liedyn/quad/scenarios.hpp — reference trajectories for the closed loop:
// hover hold, a position step, a circle, a figure-eight (lemniscate of
// Gerono) and the square as waypoints joined by minimum-jerk segments
// (Flash & Hogan 1985: p(tau) = p0 + (p1 - p0)(10 tau^3 - 15 tau^4 + 6 tau^5)).
#pragma once

#include <Eigen/Core>

#include "liedyn/quad/controllers.hpp"

namespace liedyn::quad::scenarios {

Trajectory hover(const Eigen::Vector3d& point, double yaw = 0.0);
/// Holds `from`, then from t_step on references `to` (a step: v = a = 0).
Trajectory step(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double t_step);
/// s = c + r (cos wt, sin wt, 0).
Trajectory circle(const Eigen::Vector3d& center, double radius, double omega);
/// s = c + (a sin wt, (a/2) sin 2wt, 0).
Trajectory figureEight(const Eigen::Vector3d& center, double size, double omega);
/// Corners c, c + side e1, c + side (e1 + e2), c + side e2, back to c, each
/// leg taking leg_time with a minimum-jerk profile, then hold.
Trajectory squareWaypoints(const Eigen::Vector3d& corner, double side, double leg_time);

}  // namespace liedyn::quad::scenarios
