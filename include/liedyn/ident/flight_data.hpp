// liedyn/ident/flight_data.hpp — the time series identification works on.
//
// Every log reader (the project's CSV, a foreign CSV through a column map, a
// PX4 ULog) ends in a FlightData; every estimator starts from one. After the
// reader it is in liedyn's conventions (docs/conventions.md): SI units, earth
// frame E with 3^E up (ENU/FLU; an FRD/NED log is converted by the reader),
// body frame B with 3^B along the thrust, q_EB Hamilton, rotors numbered and
// signed as the vehicle's (VehicleParams), rotor speeds signed rad/s.
//
// Signals are optional: an absent one is an empty vector, a present one has
// exactly t.size() samples. validate() checks that and names what is wrong.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "liedyn/quad/flight_log.hpp"

namespace liedyn::ident {

/// The signals a FlightData may carry (names as in messages and docs).
enum class Signal {
  kPosition,        ///< s_E [m]
  kVelocity,        ///< v_E [m/s]
  kAttitude,        ///< q_EB
  kBodyRate,        ///< omega_B [rad/s]
  kSpecificForce,   ///< specific_force_B = R^T (a - g) [m/s^2]
  kRotorSpeed,      ///< signed rotor speeds [rad/s], the vehicle's order
  kCommand,         ///< raw actuator commands (PWM, normalised, ...), the vehicle's order
  kBatteryVoltage,  ///< [V]
  kThrust,          ///< total measured thrust (thrust stand) [N]
  kTorque,          ///< measured reaction torque about 3^B (thrust stand) [N m]
};

/// "position", "velocity", "attitude", "body_rate", "specific_force",
/// "rotor_speed", "command", "battery_voltage", "thrust", "torque".
std::string_view signalName(Signal s);

struct FlightData {
  std::string source;  ///< file name (or names) for messages and reports
  std::vector<double> t;  ///< [s], strictly increasing
  std::vector<Eigen::Vector3d> s_E, v_E, omega_B, specific_force_B;
  std::vector<Eigen::Quaterniond> q_EB;
  std::vector<Eigen::Vector4d> rotor_speed, command;
  std::vector<double> battery_voltage, thrust, torque;
  /// Named extra channels a column map asked for (its "extra" section), in
  /// the log's own units, each with t.size() samples.
  std::map<std::string, std::vector<double>> extra;
  /// What the reader knows about the data: "command_unit", "time_offset_s"
  /// (subtracted from the log's time), "time" ("sample_index" for a static
  /// log), "frames" (of the file, before conversion), "resampling", ...
  std::map<std::string, std::string> metadata;

  std::size_t size() const { return t.size(); }
  bool has(Signal s) const;

  /// Throws liedyn::InvalidArgument naming source, signal and sample index
  /// for: a present signal whose length is not t.size(), a non-finite value,
  /// a time that does not strictly increase, a quaternion whose norm is
  /// off 1 by more than 1e-6 (readers normalise what they read); the same
  /// length and finiteness checks for every extra channel.
  void validate() const;
  /// validate(), then every signal in `required` is present, else
  /// InvalidArgument "<source>: the <method> needs <signal>, which is missing".
  void require(const std::vector<Signal>& required, std::string_view method) const;
};

/// The project's own log (docs/log-format.md) as identification data: every
/// signal of a LogRow except the command columns (which are controller
/// outputs, not actuator commands) and the reference.
FlightData fromFlightLog(const quad::FlightLog& log, std::string source);

}  // namespace liedyn::ident
