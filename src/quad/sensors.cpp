#include "liedyn/core/random.hpp"
#include "liedyn/quad/sensors.hpp"

#include <cmath>
#include <random>

#include "liedyn/core/error.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn::quad {

void SensorModel::validate() const {
  const auto check = [](double v, const char* field) {
    if (!(v >= 0.0) || !std::isfinite(v)) {
      detail::throwInvalid("SensorModel: ", field, " = ", v, " must be non-negative and finite");
    }
  };
  check(mocap_position_sigma, "mocap_position_sigma");
  check(mocap_attitude_sigma, "mocap_attitude_sigma");
  check(gyro_sigma, "gyro_sigma");
  check(gyro_bias_sigma, "gyro_bias_sigma");
  check(accel_sigma, "accel_sigma");
  check(accel_bias_sigma, "accel_bias_sigma");
  check(rotor_speed_relative_sigma, "rotor_speed_relative_sigma");
}

FlightLog measure(const FlightLog& truth, const SensorModel& model, SensorBiases* biases) {
  model.validate();  // before the copy
  FlightLog out = truth;
  measureInPlace(out, model, biases);
  return out;
}

void measureInPlace(FlightLog& log, const SensorModel& model, SensorBiases* biases) {
  model.validate();
  std::mt19937_64 rng(model.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto vec = [&](double sigma) {
    return Eigen::Vector3d(sigma * drawVector3(gauss, rng));  // core/random.hpp: a fixed order
  };
  const SensorBiases b{vec(model.gyro_bias_sigma), vec(model.accel_bias_sigma)};
  if (biases != nullptr) *biases = b;
  for (LogRow& r : log.rows) {
    r.s_E += vec(model.mocap_position_sigma);
    const SO3d R = SO3d::fromQuaternionUnchecked(r.q_EB).rplus(vec(model.mocap_attitude_sigma));
    r.q_EB = R.quaternion();
    r.omega_B += b.gyro + vec(model.gyro_sigma);
    r.specific_force_B += b.accel + vec(model.accel_sigma);
    for (int i = 0; i < 4; ++i) r.rotor_speed(i) *= 1.0 + model.rotor_speed_relative_sigma * gauss(rng);
  }
}

}  // namespace liedyn::quad
