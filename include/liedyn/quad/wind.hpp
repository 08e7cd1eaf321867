// liedyn/quad/wind.hpp — wind: a constant part plus seeded gusts.
//
// The gust on each axis of E is a sum of kGustModes sinusoids with frequencies
// drawn uniformly from [0.1, 2] rad/s and phases from [0, 2 pi), seeded, so a
// flight is reproducible; each mode has amplitude gust_rms sqrt(2/kGustModes),
// which makes the RMS of the gust on each axis gust_rms over a long time.
// The wind enters the dynamics through the drag: the air-relative velocity
// v_E - wind_E(t) replaces v_E (so it does nothing when linear_drag is 0).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include <Eigen/Core>

#include "liedyn/core/error.hpp"

namespace liedyn::quad {

class Wind {
 public:
  static constexpr int kGustModes = 8;

  Wind() = default;
  Wind(const Eigen::Vector3d& mean_E, double gust_rms, std::uint64_t seed) : mean_(mean_E) {
    if (!mean_E.allFinite() || !(gust_rms >= 0.0) || !std::isfinite(gust_rms)) {
      detail::throwInvalid("Wind: mean must be finite and gust_rms >= 0, got ", gust_rms);
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> freq(0.1, 2.0), phase(0.0, 2 * std::numbers::pi);
    const double amplitude = gust_rms * std::sqrt(2.0 / kGustModes);
    for (int axis = 0; axis < 3; ++axis) {
      for (int k = 0; k < kGustModes; ++k) modes_[axis][k] = {amplitude, freq(rng), phase(rng)};
    }
  }

  Eigen::Vector3d at(double t) const {
    Eigen::Vector3d w = mean_;
    for (int axis = 0; axis < 3; ++axis) {
      for (const Mode& m : modes_[axis]) w(axis) += m.amplitude * std::sin(m.omega * t + m.phase);
    }
    return w;
  }

 private:
  struct Mode {
    double amplitude = 0, omega = 0, phase = 0;
  };
  Eigen::Vector3d mean_ = Eigen::Vector3d::Zero();
  std::array<std::array<Mode, kGustModes>, 3> modes_{};
};

}  // namespace liedyn::quad
