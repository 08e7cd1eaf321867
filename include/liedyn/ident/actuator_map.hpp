// liedyn/ident/actuator_map.hpp — what a motor command does, for logs that
// have commands (PWM, normalised outputs) but no rotor speeds.
//
// Model (docs/identification.md, "Actuator maps"): with the normalised command
//     u = (command - command_offset) / command_scale
// and the battery voltage V, one map, the same for every rotor, gives
//     voltage "none":          y = p(u)
//     voltage "scale_output":  y = V p(u)
//     voltage "scale_input":   y = p(u V)
// with p(u) = c_0 + c_1 u + ... + c_n u^n (n = 1: the affine map), and y
// either the rotor speed magnitude |phi_dot_i| [rad/s] (output "rotor_speed";
// the sign is the rotor's spin) or the rotor's thrust c_i [N] (output
// "thrust"). Each coefficient is fixed or free (estimated).
//
// JSON (all keys but "output" and "coefficients" optional):
//   {"output": "rotor_speed", "coefficients": [c0, c1, ...],
//    "free": [false, true, ...] | true | false,        (default: all fixed)
//    "command_offset": 0, "command_scale": 1, "voltage": "none"}
// Errors: InvalidArgument "<source>: actuator map: ..." naming the key.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace liedyn::ident {

struct ActuatorMap {
  enum class Output { kRotorSpeed, kThrust };
  enum class Voltage { kNone, kScaleOutput, kScaleInput };

  Output output = Output::kRotorSpeed;
  Voltage voltage = Voltage::kNone;
  double command_offset = 0.0;
  double command_scale = 1.0;
  std::vector<double> coefficients;  ///< c_0 .. c_n
  std::vector<bool> free;            ///< one per coefficient; true: estimated

  /// Throws InvalidArgument unless: at least one coefficient, all finite,
  /// `free` of the same length, command_scale finite and non-zero,
  /// command_offset finite.
  void validate() const;
  bool needsVoltage() const { return voltage != Voltage::kNone; }

  /// y of one command, with the coefficients c (coefficients.size() of them;
  /// a Scalar so that ceres::Jet passes through when they are estimated).
  template <typename Scalar>
  Scalar evaluate(double command, double battery_voltage, const Scalar* c) const {
    double u = (command - command_offset) / command_scale;
    if (voltage == Voltage::kScaleInput) u *= battery_voltage;
    // Horner: p(u) = c_0 + u (c_1 + u (c_2 + ...)).
    Scalar p = c[coefficients.size() - 1];
    for (std::size_t k = coefficients.size() - 1; k-- > 0;) p = p * u + c[k];
    if (voltage == Voltage::kScaleOutput) p = p * battery_voltage;
    return p;
  }
  /// evaluate() with the stored coefficients.
  double evaluate(double command, double battery_voltage) const {
    return evaluate<double>(command, battery_voltage, coefficients.data());
  }

  /// Parses the JSON above (`source` names it in messages); validates.
  static ActuatorMap fromJson(std::string_view json, const std::string& source);
  static ActuatorMap readFile(const std::string& path);
  /// The JSON of this map (round-trips through fromJson).
  std::string toJson() const;
};

std::string_view outputName(ActuatorMap::Output o);   ///< "rotor_speed" / "thrust"
std::string_view voltageName(ActuatorMap::Voltage v);  ///< "none" / "scale_output" / "scale_input"

}  // namespace liedyn::ident
