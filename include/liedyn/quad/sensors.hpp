// liedyn/quad/sensors.hpp — a sensor model for synthetic flight logs.
//
// Applied to a simulated FlightLog, it returns the log a vehicle's sensors
// would have written: motion capture (position with Gaussian noise, attitude
// perturbed by exp(n), n Gaussian in the body frame), an IMU (gyroscope and
// accelerometer with a constant bias, drawn once per flight, plus white
// noise per sample) and rotor speeds with relative Gaussian noise. Every draw
// comes from one std::mt19937_64 seeded by `seed`: the same seed gives the
// same log. Standard deviations are per logged sample (the log rate sets the
// bandwidth), in the log's units.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "liedyn/quad/flight_log.hpp"

namespace liedyn::quad {

struct SensorModel {
  double mocap_position_sigma = 0.0;   ///< [m]
  double mocap_attitude_sigma = 0.0;   ///< [rad], per body axis
  double gyro_sigma = 0.0;             ///< [rad/s]
  double gyro_bias_sigma = 0.0;        ///< [rad/s], spread of the per-flight bias
  double accel_sigma = 0.0;            ///< [m/s^2]
  double accel_bias_sigma = 0.0;       ///< [m/s^2]
  double rotor_speed_relative_sigma = 0.0;  ///< fraction of the speed
  std::uint64_t seed = 1;

  /// Throws InvalidArgument naming a negative or non-finite field.
  void validate() const;
};

struct SensorBiases {
  Eigen::Vector3d gyro, accel;
};

/// The log as measured; `biases` (optional) receives the biases drawn.
FlightLog measure(const FlightLog& truth, const SensorModel& model, SensorBiases* biases = nullptr);

/// measure() in place: `log`, the truth, becomes the log as measured (the
/// same draws, in the same order, as measure), with no copy of its rows.
void measureInPlace(FlightLog& log, const SensorModel& model, SensorBiases* biases = nullptr);

/// The "realistic" sensors (`liedyn simulate --noise realistic`, the
/// identification tests and examples): a motion-capture flight with a MEMS
/// IMU, per 100 Hz sample (a 50 Hz bandwidth). Vicon ~1 mm and ~0.1 deg
/// (0.002 rad) (marker-fit residuals are sub-millimetre: Merriaux et al.
/// 2017, "A Study of Vicon System Positioning Performance", Sensors 17(7),
/// 1591); a BMI088-class gyro (datasheet: 0.014 deg/s/sqrt(Hz) over 50 Hz:
/// 0.0017 rad/s, taken as 0.003) and accelerometer (175 ug/sqrt(Hz) over
/// 50 Hz: 0.012 m/s^2, taken as 0.02); per-flight biases of 0.005 rad/s and 0.05 m/s^2; rotor speeds
/// from bidirectional-DShot eRPM telemetry to 0.2 % (a few rpm at hover
/// speed, what Betaflight's RPM filter relies on). At 1 % the equation
/// error's regressors carry enough noise to bias it (errors in variables;
/// measured in docs/identification.md).
inline SensorModel realisticSensors(std::uint64_t seed) {
  SensorModel s;
  s.mocap_position_sigma = 1e-3;
  s.mocap_attitude_sigma = 2e-3;
  s.gyro_sigma = 3e-3;
  s.gyro_bias_sigma = 5e-3;
  s.accel_sigma = 0.02;
  s.accel_bias_sigma = 0.05;
  s.rotor_speed_relative_sigma = 0.002;
  s.seed = seed;
  return s;
}

}  // namespace liedyn::quad
