#include "liedyn/quad/scenarios.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "liedyn/core/error.hpp"
#include "liedyn/quad/mixer.hpp"

namespace liedyn::quad::scenarios {

using Eigen::Vector3d;

Trajectory hover(const Vector3d& point, double yaw) {
  return [point, yaw](double) { return Reference{point, Vector3d::Zero(), Vector3d::Zero(), yaw}; };
}

Trajectory step(const Vector3d& from, const Vector3d& to, double t_step) {
  return [=](double t) {
    return Reference{t < t_step ? from : to, Vector3d::Zero(), Vector3d::Zero(), 0.0};
  };
}

Trajectory circle(const Vector3d& center, double radius, double omega) {
  if (!(radius > 0) || !(omega > 0)) {
    detail::throwInvalid("scenarios::circle: radius ", radius, " and omega ", omega,
                         " must be positive");
  }
  return [=](double t) {
    const double c = std::cos(omega * t), s = std::sin(omega * t);
    return Reference{center + radius * Vector3d(c, s, 0), radius * omega * Vector3d(-s, c, 0),
                     -radius * omega * omega * Vector3d(c, s, 0), 0.0};
  };
}

Trajectory figureEight(const Vector3d& center, double a, double w) {
  if (!(a > 0) || !(w > 0)) {
    detail::throwInvalid("scenarios::figureEight: size ", a, " and omega ", w, " must be positive");
  }
  return [=](double t) {
    const double s1 = std::sin(w * t), c1 = std::cos(w * t);
    const double s2 = std::sin(2 * w * t), c2 = std::cos(2 * w * t);
    return Reference{center + Vector3d(a * s1, 0.5 * a * s2, 0),
                     Vector3d(a * w * c1, a * w * c2, 0),
                     Vector3d(-a * w * w * s1, -2 * a * w * w * s2, 0), 0.0};
  };
}

Trajectory squareWaypoints(const Vector3d& corner, double side, double leg_time) {
  if (!(side > 0) || !(leg_time > 0)) {
    detail::throwInvalid("scenarios::squareWaypoints: side ", side, " and leg_time ", leg_time,
                         " must be positive");
  }
  const std::array<Vector3d, 5> p = {corner, corner + side * Vector3d::UnitX(),
                                     corner + side * Vector3d(1, 1, 0),
                                     corner + side * Vector3d::UnitY(), corner};
  return [=](double t) {
    const int leg = std::clamp(static_cast<int>(std::floor(t / leg_time)), 0, 4);
    if (leg >= 4) return Reference{p[4], Vector3d::Zero(), Vector3d::Zero(), 0.0};
    const double tau = std::clamp(t / leg_time - leg, 0.0, 1.0);
    const Vector3d d = p[leg + 1] - p[leg];
    // minimum jerk: 10 tau^3 - 15 tau^4 + 6 tau^5 and its derivatives
    const double pos = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double vel = 30 * tau * tau * (1 - tau) * (1 - tau) / leg_time;
    const double acc = 60 * tau * (1 - tau) * (1 - 2 * tau) / (leg_time * leg_time);
    return Reference{p[leg] + pos * d, vel * d, acc * d, 0.0};
  };
}

namespace {

/// One sinusoid of a multisine: amplitude of the second derivative (or of
/// the angle itself for yaw), angular frequency, phase.
struct Component {
  double amplitude, omega, phase;
};

// The multisine's frequency grid (ExcitationOptions::period = T0): inputs get
// the harmonics k / T0 with k mod 4 = 0 (1^E), 1 (2^E), 2 (3^E), 3 (yaw),
// Morelli's orthogonal assignment. Lowest translational harmonic 0.3 Hz (a
// lower one moves the vehicle by a / omega^2, metres for the Crazyflie);
// lowest yaw harmonic 0.1 Hz.
constexpr double kMinTranslationHz = 0.3;
constexpr double kMinYawHz = 0.1;
// Tilt the horizontal acceleration may ask for at its worst-case peak [rad]:
// tan(0.35) |g| keeps the small-tilt regime of the hover controllers.
constexpr double kMaxTilt = 0.35;
// Thrust-to-weight ratio assumed for a vehicle without a rotor-speed limit.
constexpr double kUnlimitedThrustToWeight = 2.0;

std::vector<Component> multisine(int residue, double f_min, double f_max, double T0) {
  std::vector<int> ks;
  for (int k = 1; k / T0 <= f_max + 1e-12; ++k)
    if (k % 4 == residue && k / T0 >= f_min - 1e-12) ks.push_back(k);
  std::vector<Component> out;
  const double K = static_cast<double>(ks.size());
  for (std::size_t j = 0; j < ks.size(); ++j) {
    const double jj = static_cast<double>(j + 1);
    // Schroeder (1970): phi_j = -pi j (j - 1) / K
    out.push_back({0.0, 2 * std::numbers::pi * ks[j] / T0, -std::numbers::pi * jj * (jj - 1) / K});
  }
  return out;
}

}  // namespace

Trajectory excitation(const VehicleParams& params, const Vector3d& center,
                      const ExcitationOptions& o) {
  params.validate();
  if (!center.allFinite()) detail::throwInvalid("scenarios::excitation: the centre is not finite");
  const auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v))
      detail::throwInvalid("scenarios::excitation: ", what, " = ", v, " must be positive and finite");
  };
  if (!(o.figure_eight_size >= 0) || !std::isfinite(o.figure_eight_size))
    detail::throwInvalid("scenarios::excitation: figure_eight_size = ", o.figure_eight_size,
                         " must be >= 0 and finite");
  positive(o.figure_eight_omega, "figure_eight_omega");
  positive(o.period, "period");
  positive(o.max_frequency, "max_frequency");
  positive(o.max_yaw_frequency, "max_yaw_frequency");
  positive(o.max_yaw_amplitude, "max_yaw_amplitude");
  if (!(o.authority_fraction > 0 && o.authority_fraction <= 0.8))
    detail::throwInvalid("scenarios::excitation: authority_fraction = ", o.authority_fraction,
                         " must be in (0, 0.8]");
  if (o.max_frequency < kMinTranslationHz || o.max_yaw_frequency < kMinYawHz)
    detail::throwInvalid("scenarios::excitation: max_frequency ", o.max_frequency, " Hz and max_yaw_frequency ",
                         o.max_yaw_frequency, " Hz must be at least ", kMinTranslationHz, " and ", kMinYawHz,
                         " Hz");

  const double g = params.gravity;
  const Eigen::Vector4d c_hover = Mixer(params).thrusts(Eigen::Vector4d(params.mass * g, 0.0, 0.0, 0.0));
  const double c_max = params.max_rotor_speed > 0 ? params.maxThrust()
                                                  : kUnlimitedThrustToWeight * params.mass * g / 4;
  const double thrust_to_weight = 4 * c_max / (params.mass * g);
  // The figure-eight itself needs up to 2 a w^2 (its 2^E acceleration) of the budget.
  const double path_acc = 2 * o.figure_eight_size * o.figure_eight_omega * o.figure_eight_omega;
  double acc_budget = o.authority_fraction * (thrust_to_weight - 1) * g / 2 - path_acc;
  acc_budget = std::min(acc_budget, o.authority_fraction * std::tan(kMaxTilt) * g);
  if (!(acc_budget > 0))
    detail::throwInvalid("scenarios::excitation: '", params.name, "' has no thrust margin left for the "
                         "multisine (thrust-to-weight ", thrust_to_weight, ", figure-eight needs ",
                         path_acc, " m/s^2)");
  const double delta = std::min(c_max - c_hover.maxCoeff(), c_hover.minCoeff());
  const double yaw_acc_budget = o.authority_fraction * 4 * params.kappa() * delta / params.inertia(2);

  std::array<std::vector<Component>, 4> axes;
  for (int a = 0; a < 3; ++a) axes[a] = multisine(a, kMinTranslationHz, o.max_frequency, o.period);
  axes[3] = multisine(3, kMinYawHz, o.max_yaw_frequency, o.period);
  for (int a = 0; a < 4; ++a) {
    const double K = static_cast<double>(axes[a].size());
    for (Component& c : axes[a]) {
      c.amplitude = a < 3 ? acc_budget / K
                          : std::min(o.max_yaw_amplitude, yaw_acc_budget / K / (c.omega * c.omega));
    }
  }
  const Trajectory base = o.figure_eight_size > 0
                              ? figureEight(center, o.figure_eight_size, o.figure_eight_omega)
                              : hover(center);
  return [axes, base](double t) {
    Reference r = base(t);
    for (int a = 0; a < 3; ++a) {
      for (const Component& c : axes[a]) {
        const double s = std::sin(c.omega * t + c.phase), co = std::cos(c.omega * t + c.phase);
        r.a(a) += c.amplitude * s;
        r.v(a) -= c.amplitude / c.omega * co;
        r.s(a) -= c.amplitude / (c.omega * c.omega) * s;
      }
    }
    for (const Component& c : axes[3]) r.yaw += c.amplitude * std::sin(c.omega * t + c.phase);
    return r;
  };
}

}  // namespace liedyn::quad::scenarios
