#include "liedyn/quad/scenarios.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "liedyn/core/error.hpp"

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

}  // namespace liedyn::quad::scenarios
