#include "liedyn/quad/params.hpp"

#include <cmath>
#include <limits>

#include "liedyn/core/error.hpp"

namespace liedyn::quad {

double VehicleParams::maxThrust() const {
  return max_rotor_speed > 0.0 ? k2 * max_rotor_speed * max_rotor_speed
                               : std::numeric_limits<double>::infinity();
}

void VehicleParams::validate() const {
  const auto positive = [this](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      detail::throwInvalid("VehicleParams '", name, "': ", field, " = ", v,
                           " must be positive and finite");
    }
  };
  const auto nonNegative = [this](double v, const char* field) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      detail::throwInvalid("VehicleParams '", name, "': ", field, " = ", v,
                           " must be non-negative and finite");
    }
  };
  positive(mass, "mass");
  positive(inertia.x(), "inertia.Jxx");
  positive(inertia.y(), "inertia.Jyy");
  positive(inertia.z(), "inertia.Jzz");
  // The triangle inequality of principal moments (Jxx + Jyy >= Jzz, ...) is
  // not enforced: identified inertias violate it slightly, e.g. the
  // Crazyflie 2.0's (1.43e-5 + 1.43e-5 < 2.89e-5, Förster 2015).
  nonNegative(gravity, "gravity");
  positive(k2, "k2");
  nonNegative(k1, "k1");
  nonNegative(max_rotor_speed, "max_rotor_speed");
  nonNegative(motor_time_constant, "motor_time_constant");
  for (int i = 0; i < 3; ++i) nonNegative(linear_drag(i), "linear_drag");
  for (int i = 0; i < 4; ++i) {
    if (!rotors[i].position_B.allFinite()) {
      detail::throwInvalid("VehicleParams '", name, "': rotors[", i, "].position_B is not finite");
    }
    if (!(rotors[i].position_B.head<2>().norm() > 0.0)) {
      detail::throwInvalid("VehicleParams '", name, "': rotors[", i,
                           "].position_B has no arm (it sits on the 3^B axis)");
    }
    if (rotors[i].spin != 1 && rotors[i].spin != -1) {
      detail::throwInvalid("VehicleParams '", name, "': rotors[", i, "].spin = ", rotors[i].spin,
                           " must be +1 or -1");
    }
  }
}

namespace {
VehicleParams frame(std::string name, double mass, const Eigen::Vector3d& inertia,
                    RotorConstants constants, const std::array<Eigen::Vector2d, 4>& xy,
                    const std::array<int, 4>& spin) {
  VehicleParams p;
  p.name = std::move(name);
  p.mass = mass;
  p.inertia = inertia;
  p.k1 = constants.k1;
  p.k2 = constants.k2;
  for (int i = 0; i < 4; ++i) p.rotors[i] = {Eigen::Vector3d(xy[i].x(), xy[i].y(), 0.0), spin[i]};
  p.validate();
  return p;
}
}  // namespace

VehicleParams xFrame(std::string name, double mass, const Eigen::Vector3d& inertia, double l,
                     RotorConstants constants) {
  return frame(std::move(name), mass, inertia, constants,
               {Eigen::Vector2d(l, l), Eigen::Vector2d(l, -l), Eigen::Vector2d(-l, -l),
                Eigen::Vector2d(-l, l)},
               {-1, 1, -1, 1});
}

VehicleParams plusFrame(std::string name, double mass, const Eigen::Vector3d& inertia, double l,
                        RotorConstants constants) {
  return frame(std::move(name), mass, inertia, constants,
               {Eigen::Vector2d(l, 0), Eigen::Vector2d(0, l), Eigen::Vector2d(-l, 0),
                Eigen::Vector2d(0, -l)},
               {1, -1, 1, -1});
}

namespace presets {

VehicleParams seedGeneric() {
  return xFrame("seed generic", 1.0, Eigen::Vector3d(0.01, 0.01, 0.02), 0.2,
                RotorConstants::fromK2Kappa(1e-5, 0.02));
}

VehicleParams crazyflie2() {
  // RotorPy crazyflie_params.py: rotors 0.043 m from the centre on the
  // diagonals, i.e. l = 0.043/sqrt(2) in seed 000's notation.
  VehicleParams p = xFrame("Crazyflie 2.0", 0.03, Eigen::Vector3d(1.43e-5, 1.43e-5, 2.89e-5),
                           0.043 / std::sqrt(2.0), RotorConstants::fromK1K2(7.8e-10, 2.3e-8));
  p.max_rotor_speed = 2500.0;
  p.motor_time_constant = 0.072;
  p.validate();
  return p;
}

VehicleParams hummingbird() {
  // RotorS hummingbird.xacro: m 0.68, arm 0.17, motor constant 8.54858e-6,
  // moment constant 0.016.
  return plusFrame("AscTec Hummingbird", 0.68, Eigen::Vector3d(0.007, 0.007, 0.012), 0.17,
                   RotorConstants::fromK2Kappa(8.54858e-6, 0.016));
}

VehicleParams iris() {
  // PX4 SITL gazebo iris: rotors at (0.13, -0.22), (-0.13, 0.20), (0.13, 0.22),
  // (-0.13, -0.20) m, motor constant 5.84e-6, moment constant 0.06; rotors 0
  // and 1 counter-clockwise, 2 and 3 clockwise (the model's "turningDirection").
  VehicleParams p;
  p.name = "PX4 Iris";
  p.mass = 1.5;
  p.inertia = Eigen::Vector3d(0.029125, 0.029125, 0.055225);
  p.k2 = 5.84e-6;
  p.k1 = 0.06 * p.k2;
  p.rotors = {Rotor{Eigen::Vector3d(0.13, -0.22, 0.0), 1}, Rotor{Eigen::Vector3d(-0.13, 0.20, 0.0), 1},
              Rotor{Eigen::Vector3d(0.13, 0.22, 0.0), -1}, Rotor{Eigen::Vector3d(-0.13, -0.20, 0.0), -1}};
  p.validate();
  return p;
}

}  // namespace presets
}  // namespace liedyn::quad
