// liedyn/quad/mixer.hpp — from rotor thrusts to collective thrust and body
// torque and back (seed 000 eqs 5.8b, 5.12, 5.13), for any rotor positions.
//
// Rotor i (params.hpp) contributes c_i 3^B of force and
//   r_i x (c_i 3^B) - spin_i kappa c_i 3^B = c_i (r_iy, -r_ix, -spin_i kappa)
// of torque, so the allocation matrix has the columns (1, r_iy, -r_ix, -spin_i kappa):
//   [c_Sigma; n_1; n_2; n_3] = M c                                 (seed 000 eq 5.12)
// For the X layout this is 5.12 exactly, with the kappa row (k, -k, k, -k) of
// 5.8b — seed 000's 5.9 prints that row with the opposite sign (docs/seed-errata.md).
// The mixer is M^-1 (5.13 for the X layout).
#pragma once

#include <Eigen/Core>

#include "liedyn/quad/params.hpp"

namespace liedyn::quad {

/// Thrusts after saturation, and what had to give (in this priority order:
/// roll/pitch torque is kept first, then the collective thrust, then yaw).
struct MixedThrusts {
  Eigen::Vector4d thrusts;       ///< c_i in [0, maxThrust()]
  bool saturated = false;        ///< the request could not be met exactly
  double roll_pitch_scale = 1;   ///< fraction of (n_1, n_2) delivered
  double yaw_scale = 1;          ///< fraction of n_3 delivered
  double collective = 0;         ///< delivered c_Sigma
};

class Mixer {
 public:
  explicit Mixer(const VehicleParams& params);

  /// M of seed 000 eq (5.12), generalised to any rotor positions and spins.
  const Eigen::Matrix4d& allocation() const { return M_; }
  /// M^-1, the mixer of seed 000 eq (5.13).
  const Eigen::Matrix4d& mixing() const { return M_inv_; }

  /// (c_Sigma, n_1, n_2, n_3) from the rotor thrusts.
  Eigen::Vector4d wrench(const Eigen::Vector4d& thrusts) const { return M_ * thrusts; }
  /// The rotor thrusts of a wrench, unsaturated (may be negative or too large).
  Eigen::Vector4d thrusts(const Eigen::Vector4d& wrench) const { return M_inv_ * wrench; }
  /// The rotor thrusts of a wrench within [0, maxThrust()], giving up yaw
  /// torque first, then collective thrust, then roll/pitch torque.
  MixedThrusts saturate(const Eigen::Vector4d& wrench) const;

 private:
  Eigen::Matrix4d M_;
  Eigen::Matrix4d M_inv_;
  double max_thrust_;
};

}  // namespace liedyn::quad
