// liedyn/quad/scenarios.hpp — reference trajectories for the closed loop:
// hover hold, a position step, a circle, a figure-eight (lemniscate of
// Gerono) and the square as waypoints joined by minimum-jerk segments
// (Flash & Hogan 1985: p(tau) = p0 + (p1 - p0)(10 tau^3 - 15 tau^4 + 6 tau^5)).
#pragma once

#include <Eigen/Core>

#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/params.hpp"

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

/// What the identification scenario excites and how hard (excitation()).
struct ExcitationOptions {
  /// Figure-eight size a [m] of the base path (0: around hover at `center`).
  double figure_eight_size = 0.0;
  /// Angular rate of the figure-eight [rad/s] (used when the size is > 0).
  double figure_eight_omega = 0.4;
  /// Fraction of each axis's control authority the multisine may use at its
  /// worst-case peak (every component in phase): 0 < fraction <= 0.8, the
  /// remaining authority left to the feedback controller.
  double authority_fraction = 0.5;
  /// Base period T0 [s] of the multisine: its harmonics are k / T0.
  double period = 20.0;
  /// Highest frequency [Hz] of a translational (roll, pitch, collective) component.
  double max_frequency = 2.0;
  /// Highest frequency [Hz] of a yaw component (yaw authority is the smallest).
  double max_yaw_frequency = 1.0;
  /// Largest yaw amplitude of one component [rad].
  double max_yaw_amplitude = 0.6;
};

/// The identification flight: an orthogonal multisine with Schroeder phases
/// (E. A. Morelli, "Multiple input design for real-time parameter estimation
/// in the frequency domain", IFAC SYSID 2003: every input gets its own
/// harmonics of 1/T0, so the inputs are mutually orthogonal over T0;
/// M. R. Schroeder, IEEE Trans. Inf. Theory 16, 1970, phases
/// phi_k = -pi k (k - 1) / K for a low peak factor) on the reference
/// acceleration in 1^E and 2^E (which the controllers turn into pitch and
/// roll), in 3^E (collective thrust) and on the yaw reference, added to a
/// hover at `center` or to a figure-eight around it — the kind of flight the
/// chirp and random-input flights of the nanodrone identification datasets
/// fly (NanoBench; IMRCLab crazyflie-system-id). Yaw moves, so kappa is
/// identifiable (the other scenarios hold yaw fixed).
///
/// Amplitudes from the vehicle: each component's amplitude is the axis's
/// budget divided by the number of its components (so the worst-case peak
/// is the budget), where the budgets are authority_fraction times
///  * translation: (4 c_max / (m |g|) - 1) |g| / 2 of acceleration per axis
///    (the thrust above the weight that the rotors have, c_max = k2 w_max^2;
///    shared by the vertical and the tilt-making horizontal accelerations),
///    and the tilt this needs stays below 0.35 rad;
///  * yaw: n_max / Jzz of yaw acceleration, n_max = 4 kappa min(c_max -
///    c_hover, c_hover) (two rotors up, two down by the same amount), and
///    max_yaw_amplitude.
/// A vehicle without a rotor-speed limit (max_rotor_speed = 0) gets the
/// budgets of a thrust-to-weight ratio of 2. Throws InvalidArgument for an
/// invalid vehicle or option.
Trajectory excitation(const VehicleParams& params, const Eigen::Vector3d& center,
                      const ExcitationOptions& options = {});

}  // namespace liedyn::quad::scenarios
