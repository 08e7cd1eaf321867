// liedyn/integrate/adaptive.hpp — adaptive RKMK with the Dormand-Prince 5(4) pair.
//
// Dormand & Prince (1980), "A family of embedded Runge-Kutta formulae",
// J. Comput. Appl. Math. 6; coefficients as in Hairer, Norsett & Wanner,
// Solving ODEs I, Table 5.2. On the group (rkmk.hpp) with the exact dexp^-1:
//   u_i = h sum_j a_ij k_j,  k_i = Jr(u_i)^-1 f(t + c_i h, Y0 exp(u_i)),
//   u = h sum_i b_i k_i (order 5),   Y1 = Y0 exp(u),
//   e = h sum_i (b_i - bhat_i) k_i   (the order-4 solution's difference, in the algebra).
// The 7th stage sits at Y1 itself (a_7j = b_j) but its dexp^-1 is taken at u,
// not 0, so it cannot be reused as the next step's first stage (no FSAL):
// 7 evaluations per step.
//
// Error norm (Hairer I, eq. 4.11): RMS over the components of e of e_i / sc_i,
// sc_i = atol + rtol max(|x0_i|, |x1_i|) on the vector part and
// sc_i = atol + rtol on the algebra part (a rotation error is measured
// against 1 rad). Step-size controller (Hairer I, eq. 4.13):
// h_new = h min(facmax, max(facmin, safety err^(-1/5))), step accepted when err <= 1.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "liedyn/integrate/integrator.hpp"

namespace liedyn {

struct AdaptiveOptions {
  double atol = 1e-9;
  double rtol = 1e-9;
  double initial_step = 0.0;   ///< 0: chosen from the tolerances and f(t0, y0)
  double max_step = 0.0;       ///< 0: no limit but tf - t0
  long long max_steps = 10'000'000;
  double safety = 0.9;         ///< Hairer I, §II.4
  double min_factor = 0.2;     ///< facmin
  double max_factor = 5.0;     ///< facmax (1 right after a rejection)

  /// Ceres-style validation: true if the options are usable, else false with why.
  bool isValid(std::string* why) const {
    const auto fail = [why](const char* m) {
      if (why != nullptr) *why = m;
      return false;
    };
    if (!(atol >= 0.0) || !(rtol >= 0.0) || !(atol + rtol > 0.0)) {
      return fail("atol and rtol must be >= 0 and not both 0");
    }
    if (!(initial_step >= 0.0) || !(max_step >= 0.0)) return fail("step bounds must be >= 0");
    if (!(safety > 0.0 && safety < 1.0)) return fail("safety must be in (0, 1)");
    if (!(min_factor > 0.0 && min_factor < 1.0 && max_factor > 1.0)) {
      return fail("need 0 < min_factor < 1 < max_factor");
    }
    if (max_steps <= 0) return fail("max_steps must be positive");
    return true;
  }
};

class AdaptiveRkmk45 {
 public:
  static constexpr int kOrder = 5;
  static constexpr bool kHasErrorEstimate = true;
  static constexpr int kErrorEstimateOrder = 4;
  static constexpr const char* kName = "RKMK-DP5(4)";

  explicit AdaptiveRkmk45(AdaptiveOptions options = {}) : options_(options) {
    std::string why;
    if (!options_.isValid(&why)) detail::throwInvalid("AdaptiveRkmk45: invalid options: ", why);
  }

  /// Integrates from t0 to tf; observer(t, y) at t0 and after every accepted step.
  template <BodySystem Sys, typename Observer>
  StateOf<Sys> integrate(const Sys& sys, StateOf<Sys> y, double t0, double tf,
                         Observer&& observer) {
    using Ops = detail::ProductOps<typename Sys::Group, Sys::kVectorDim>;
    if (!(tf > t0) || !std::isfinite(tf) || !std::isfinite(t0)) {
      detail::throwInvalid(kName, ": need finite t0 < tf, got ", t0, ", ", tf);
    }
    observer(t0, y);
    const double span = tf - t0;
    const double max_step = options_.max_step > 0.0 ? options_.max_step : span;
    double h = options_.initial_step > 0.0 ? options_.initial_step : initialStep<Ops>(sys, t0, y);
    h = std::min(h, max_step);
    double t = t0;
    bool just_rejected = false;
    long long attempts = 0;
    while (t < tf) {
      if (++attempts > options_.max_steps) {
        detail::throwIntegration(kName, ": more than ", options_.max_steps, " steps at t = ", t);
      }
      // Step size underflow: h no longer changes t in double precision.
      constexpr double kUnderflowUlps = 16.0;
      if (h < kUnderflowUlps * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t))) {
        detail::throwIntegration(kName, ": step size underflow at t = ", t, " (h = ", h,
                                 "): the solution is not smooth there or the tolerances are too tight");
      }
      const bool last = t + h >= tf;
      const double hk = last ? tf - t : h;
      double err = 0.0;
      const StateOf<Sys> y1 = trialStep<Ops>(sys, t, y, hk, &err);
      double factor = options_.safety * std::pow(std::max(err, 1e-300), -1.0 / 5.0);
      factor = std::clamp(factor, options_.min_factor, just_rejected ? 1.0 : options_.max_factor);
      if (err <= 1.0) {
        t = last ? tf : t + hk;
        y = y1;
        ++stats_.steps;
        observer(t, y);
        just_rejected = false;
      } else {
        ++stats_.rejected;
        just_rejected = true;
      }
      h = std::min(hk * factor, max_step);
    }
    return y;
  }

  template <BodySystem Sys>
  StateOf<Sys> integrate(const Sys& sys, const StateOf<Sys>& y, double t0, double tf) {
    return integrate(sys, y, t0, tf, [](double, const StateOf<Sys>&) {});
  }

  const StepStats& stats() const { return stats_; }
  void resetStats() { stats_ = StepStats{}; }

  /// One step of size h without step-size control: the order-5 solution, and
  /// in *err the scaled norm of the embedded estimate.
  template <BodySystem Sys>
  StateOf<Sys> attemptStep(const Sys& sys, double t, const StateOf<Sys>& y, double h, double* err) {
    using Ops = detail::ProductOps<typename Sys::Group, Sys::kVectorDim>;
    return trialStep<Ops>(sys, t, y, h, err);
  }

 private:
  // Dormand-Prince 5(4) (Hairer I, Table 5.2).
  static constexpr double c[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
  static constexpr double a[7][6] = {
      {0, 0, 0, 0, 0, 0},
      {1.0 / 5, 0, 0, 0, 0, 0},
      {3.0 / 40, 9.0 / 40, 0, 0, 0, 0},
      {44.0 / 45, -56.0 / 15, 32.0 / 9, 0, 0, 0},
      {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729, 0, 0},
      {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656, 0},
      {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
  static constexpr double b[7] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784,
                                  11.0 / 84, 0};
  static constexpr double bhat[7] = {5179.0 / 57600, 0, 7571.0 / 16695, 393.0 / 640,
                                     -92097.0 / 339200, 187.0 / 2100, 1.0 / 40};

  template <typename Ops, typename Sys>
  StateOf<Sys> trialStep(const Sys& sys, double t, const StateOf<Sys>& y, double h, double* err) {
    using T = typename Ops::Tangent;
    std::array<T, 7> k;
    k[0] = Ops::rates(sys, t, y, stats_);  // k_1 ← f(t0, Y0)
    StateOf<Sys> y1 = y;
    T u = T::Zero();
    for (int i = 1; i < 7; ++i) {
      u.setZero();
      for (int j = 0; j < i; ++j) u += (h * a[i][j]) * k[j];  // u_i ← h Σ_j a_ij k_j
      const StateOf<Sys> yi = Ops::retract(y, u, stats_);     // Y_i ← Y0 exp(u_i)
      k[i] = Ops::dexpInvExact(u, Ops::rates(sys, t + c[i] * h, yi, stats_));
      if (i == 6) y1 = yi;  // a_7j = b_j: stage 7 is the order-5 solution
    }
    T e = T::Zero();
    for (int i = 0; i < 7; ++i) e += (h * (b[i] - bhat[i])) * k[i];  // e ← h Σ (b_i - b̂_i) k_i
    constexpr int kG = Ops::kG;
    double sum = 0.0;
    for (int i = 0; i < Ops::kDim; ++i) {
      const double scale =
          i < kG ? options_.atol + options_.rtol
                 : options_.atol + options_.rtol * std::max(std::abs(value(y.x(i - kG))),
                                                            std::abs(value(y1.x(i - kG))));
      const double r = value(e(i)) / scale;
      sum += r * r;
    }
    *err = std::sqrt(sum / Ops::kDim);
    return y1;
  }

  // Hairer I, §II.4 "Starting step size", simplified: h = 0.01 (|y|/|f|) in
  // the scaled norm, bounded by the span. Cheap and safe; the controller
  // corrects it within a few steps.
  template <typename Ops, typename Sys>
  double initialStep(const Sys& sys, double t0, const StateOf<Sys>& y) {
    const auto f = Ops::rates(sys, t0, y, stats_);
    double fnorm = 0.0;
    for (int i = 0; i < Ops::kDim; ++i) fnorm = std::max(fnorm, std::abs(value(f(i))));
    const double tol = options_.atol + options_.rtol;
    return 0.01 * std::pow(tol, 0.2) / std::max(fnorm, 1e-6);
  }

  AdaptiveOptions options_;
  StepStats stats_;
};

/// The order-5 member of the pair with a fixed step (no control), so that its
/// order can be measured like every other method's.
class RkmkDormandPrince5 : public FixedStepIntegrator<RkmkDormandPrince5> {
 public:
  static constexpr int kOrder = 5;
  static constexpr bool kHasErrorEstimate = true;
  static constexpr const char* kName = "RKMK-DP5 (fixed step)";

  template <BodySystem Sys>
  StateOf<Sys> doStep(const Sys& sys, double t, const StateOf<Sys>& y, double h,
                      StepStats& stats) {
    double err = 0.0;
    const StateOf<Sys> out = pair_.attemptStep(sys, t, y, h, &err);
    stats.rhs_evaluations += 7;
    stats.exps += 6;
    return out;
  }

 private:
  AdaptiveRkmk45 pair_;
};

}  // namespace liedyn
