// liedyn/integrate/baselines/odeint.hpp — Boost.Odeint on the quaternion
// state, the off-the-shelf peer a user would otherwise pick, behind the
// common interface (integrator.hpp): runge_kutta4 with a fixed step
// (OdeintRk4), and runge_kutta_dopri5 under Odeint's own error control
// (make_controlled, try_step; OdeintDopri5). State: (q_x, q_y, q_z, q_w, rest)
// in a std::array (rest: so3_split.hpp); dq/dt = q (x) (0, omega)/2, no
// renormalisation (Odeint has none). Needs Boost's headers (liedyn::odeint).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include <boost/numeric/odeint.hpp>

#include "liedyn/integrate/adaptive.hpp"
#include "liedyn/integrate/baselines/so3_split.hpp"
#include "liedyn/integrate/integrator.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn {
namespace detail {

template <typename Sys>
using OdeintArray = std::array<double, 4 + SO3Split<Sys>::kRest>;

/// The system as Odeint calls it: operator()(z, dz/dt, t).
template <typename Sys>
struct OdeintRhs {
  using Split = SO3Split<Sys>;
  using Array = OdeintArray<Sys>;
  static constexpr int R = Split::kRest;
  const Sys& sys;
  StepStats& stats;

  void operator()(const Array& z, Array& dzdt, double t) const {
    const Eigen::Quaterniond q(z[3], z[0], z[1], z[2]);
    const Eigen::Map<const typename Split::Rest> rest(z.data() + 4);
    const auto d = Split::rates(sys, t, SO3d::fromQuaternionUnchecked(q), typename Split::Rest(rest), stats);
    const Eigen::Quaterniond omega(0.0, d.omega.x(), d.omega.y(), d.omega.z());
    Eigen::Map<Eigen::Vector4d>(dzdt.data()) = 0.5 * (q * omega).coeffs();  // dq/dt = q (x) (0, omega)/2
    Eigen::Map<typename Split::Rest>(dzdt.data() + 4) = d.rest_dot;
  }
};

/// The state conversions both Odeint peers share.
struct OdeintState {
  template <typename Sys>
  using Native = OdeintArray<Sys>;
  template <SO3BaselineSystem Sys>
  static Native<Sys> toNative(const Sys&, const StateOf<Sys>& y) {
    using Split = SO3Split<Sys>;
    Native<Sys> z;
    Eigen::Map<Eigen::Vector4d>(z.data()) = Split::rotation(y).quaternion().coeffs();
    Eigen::Map<typename Split::Rest>(z.data() + 4) = Split::rest(y);
    return z;
  }
  template <SO3BaselineSystem Sys>
  static StateOf<Sys> fromNative(const Sys&, const Native<Sys>& z) {
    using Split = SO3Split<Sys>;
    return Split::assemble(SO3d::fromQuaternionUnchecked(Eigen::Quaterniond(z[3], z[0], z[1], z[2])),
                           Eigen::Map<const typename Split::Rest>(z.data() + 4));
  }
  template <std::size_t K>
  static bool isFinite(const std::array<double, K>& z) {
    return std::all_of(z.begin(), z.end(), [](double v) { return std::isfinite(v); });
  }
  template <std::size_t K>
  static double groupError(const std::array<double, K>& z) {
    return std::abs(std::sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2] + z[3] * z[3]) - 1.0);
  }
};

}  // namespace detail

/// boost::numeric::odeint::runge_kutta4 on the quaternion, one do_step per step.
class OdeintRk4 : public FixedStepIntegrator<OdeintRk4, detail::OdeintState> {
 public:
  static constexpr int kOrder = 4;
  static constexpr const char* kName = "Boost.Odeint runge_kutta4 (quaternion)";

  template <SO3BaselineSystem Sys>
  Native<Sys> doStep(const Sys& sys, double t, const Native<Sys>& z, double h, StepStats& stats) const {
    boost::numeric::odeint::runge_kutta4<Native<Sys>> stepper;
    Native<Sys> out = z;
    const detail::OdeintRhs<Sys> rhs{sys, stats};
    stepper.do_step(std::cref(rhs), out, t, h);
    return out;
  }
};

/// boost::numeric::odeint::runge_kutta_dopri5 under make_controlled(atol, rtol):
/// Odeint's own controller (its error norm and step-size rule, not ours),
/// driven step by step by try_step so that it lands on the grid times,
/// counts its steps and stops on NaN like every other method.
class OdeintDopri5 : public IntegratorBase<OdeintDopri5, detail::OdeintState> {
  using Base = IntegratorBase<OdeintDopri5, detail::OdeintState>;

 public:
  static constexpr int kOrder = 5;
  static constexpr bool kAdaptive = true;
  static constexpr const char* kName = "Boost.Odeint runge_kutta_dopri5 (quaternion)";

  /// atol, rtol, max_steps and initial_step are used; Odeint has its own
  /// safety and factor limits.
  explicit OdeintDopri5(AdaptiveOptions options = {}) : options_(options) {
    std::string why;
    if (!options_.isValid(&why)) detail::throwInvalid("OdeintDopri5: invalid options: ", why);
  }
  const AdaptiveOptions& options() const { return options_; }

  void validateStep(std::span<const double>, double h) const {
    detail::validateFirstStep(kName, h);
  }

  template <typename Sys, typename Observer, typename Output>
  void run(const Sys& sys, detail::RunState<Native<Sys>>& s, std::span<const double> times,
           double h_first, Observer& observer, Output& output) {
    namespace odeint = boost::numeric::odeint;
    if (!Base::observe(sys, observer, times[0], s.z)) Base::stoppedByObserver(times[0]);
    Base::emit(sys, output, 0, times[0], s.z);
    const double span = times.back() - times.front();
    // Odeint's integrate_adaptive is usually called with dt = span / 1000.
    constexpr double kDefaultFirstStepFraction = 1e-3;
    double dt = h_first > 0.0 ? h_first
                : options_.initial_step > 0.0 ? options_.initial_step
                                              : kDefaultFirstStepFraction * span;
    // and never below the underflow threshold at t0 (a short span at t0 = 1.3e9 s)
    dt = std::max(dt, std::min(span, 2.0 * detail::kUnderflowUlps * std::numeric_limits<double>::epsilon() *
                                         std::abs(times.front())));
    auto stepper = odeint::make_controlled(options_.atol, options_.rtol,
                                           odeint::runge_kutta_dopri5<Native<Sys>>());
    const detail::OdeintRhs<Sys> rhs{sys, stats_};
    long long attempts = 0;
    for (std::size_t i = 1; i < times.size(); ++i) {
      const double t_target = times[i];
      while (s.t < t_target) {
        // dt stays the controller's proposal: a landed rest of a few ulps
        // must not replace it (integrator.hpp, landIfTiny; the same fix as
        // AdaptiveRkmk45's)
        const double proposal = dt;
        const double dt_try = detail::landIfTiny(s.t, dt, t_target);
        const bool lands = dt_try >= t_target - s.t;
        detail::checkAdaptiveAttempt(kName, ++attempts, options_.max_steps, s.t, dt_try, lands);
        double step = lands ? t_target - s.t : dt_try;
        double t = s.t;
        Native<Sys> z = s.z;
        if (stepper.try_step(std::cref(rhs), z, t, step) == odeint::success) {
          if (!isFinite(z)) detail::throwNonFinite(kName, t);
          s.z = z;
          s.t = lands ? t_target : t;
          ++s.step;
          ++stats_.steps;
          if (!Base::observe(sys, observer, s.t, s.z)) Base::stoppedByObserver(s.t);
          dt = lands ? std::max(proposal, step) : step;  // try_step left its next proposal in step
        } else {
          if (!std::isfinite(step)) detail::throwNonFinite(kName, s.t);
          ++stats_.rejected;
          dt = step;
        }
      }
      Base::emit(sys, output, i, t_target, s.z);
    }
  }

 private:
  AdaptiveOptions options_;
};

}  // namespace liedyn
