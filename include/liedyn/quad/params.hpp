// liedyn/quad/params.hpp — immutable, validated vehicle parameters.
//
// Parameters are kept apart from state and workspace (Pinocchio's Model /
// Data split): a VehicleParams is built once, validated, and only read.
//
// Rotor model. Rotor i sits at position_B (from the centre of mass, in B) and
// spins about +3^B with spin = +1 (counter-clockwise seen from above) or
// spin = -1 (clockwise). Its thrust is c_i 3^B with c_i >= 0, and its
// reaction torque opposes the spin:
//   n_i = -spin_i kappa c_i 3^B,   kappa = k1 / k2                (seed 000 eq 5.3)
// With signed rotor speeds phi_dot_i (positive = counter-clockwise) this is
// seed 001 eqs (3)-(10): thrust spin_i k2 |phi_dot_i| phi_dot_i, torque
// -k1 |phi_dot_i| phi_dot_i 3^B — a rotor makes lift when it turns its own way.
// Seed 000's handedness (-1)^{i+1} (rotor 1 with +kappa) is spin = (-1, +1, -1, +1);
// seed 001's rotors 1, 3 counter-clockwise, 2, 4 clockwise is spin = (+1, -1, +1, -1).
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace liedyn::quad {

struct Rotor {
  Eigen::Vector3d position_B;  ///< from the centre of mass, body frame [m]
  int spin = 1;                ///< +1 counter-clockwise about +3^B, -1 clockwise
};

struct VehicleParams {
  std::string name;
  double mass = 0.0;                                   ///< m [kg]
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();   ///< principal moments (Jxx, Jyy, Jzz) [kg m^2]
  double gravity = 9.81;                               ///< |g| [m/s^2], seed 000 §5.1
  std::array<Rotor, 4> rotors{};
  double k1 = 0.0;  ///< reaction torque per squared rotor speed [N m / (rad/s)^2], seed 001 eq 1
  double k2 = 0.0;  ///< thrust per squared rotor speed [N / (rad/s)^2], seed 001 eq 2
  double max_rotor_speed = 0.0;      ///< [rad/s]; 0 = unlimited
  double motor_time_constant = 0.0;  ///< first-order motor lag [s]; 0 = none
  Eigen::Vector3d linear_drag = Eigen::Vector3d::Zero();  ///< body-frame drag per velocity [N s/m]

  /// kappa = k1 / k2: torque per thrust [m], seed 000 eq 5.3.
  double kappa() const { return k1 / k2; }
  /// Thrust limit per rotor, k2 max_rotor_speed^2 (infinite when unlimited).
  double maxThrust() const;

  /// Throws liedyn::InvalidArgument naming the first invalid field.
  void validate() const;
};

/// Rotor constants given as (k1, k2) or as (k2, kappa).
struct RotorConstants {
  double k1;
  double k2;
  static RotorConstants fromK1K2(double k1, double k2) { return {k1, k2}; }
  static RotorConstants fromK2Kappa(double k2, double kappa) { return {kappa * k2, k2}; }
};

/// X layout of seed 000 eq (5.1): rotors at l(+1, +1), l(+1, -1), l(-1, -1),
/// l(-1, +1) in B (a distance sqrt(2) l from the centre), spins (-1, +1, -1, +1)
/// so that n_i = (-1)^{i+1} kappa c_i 3^B (seed 000 eq 5.3).
VehicleParams xFrame(std::string name, double mass, const Eigen::Vector3d& inertia, double l,
                     RotorConstants constants);
/// + layout of seed 001 Fig. 1 and eqs (11)-(14): rotors at l 1^B, l 2^B,
/// -l 1^B, -l 2^B, rotors 1, 3 counter-clockwise and 2, 4 clockwise.
VehicleParams plusFrame(std::string name, double mass, const Eigen::Vector3d& inertia, double l,
                        RotorConstants constants);

namespace presets {
/// The seeds' generic vehicle: m = 1 kg, J = diag(0.01, 0.01, 0.02), l = 0.2 m,
/// k2 = 1e-5, kappa = 0.02 (round numbers of the seeds' size; neither seed
/// gives values).
VehicleParams seedGeneric();
/// Crazyflie 2.0, X layout: RotorPy's crazyflie_params.py (citing Förster 2015,
/// "System identification of the Crazyflie 2.0 nano quadrocopter").
VehicleParams crazyflie2();
/// AscTec Hummingbird, + layout: RotorS hummingbird.xacro.
VehicleParams hummingbird();
/// PX4 Iris: PX4 SITL Gazebo iris model; its rotors are not symmetric.
VehicleParams iris();
}  // namespace presets

}  // namespace liedyn::quad
