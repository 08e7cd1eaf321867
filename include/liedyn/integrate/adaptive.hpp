// liedyn/integrate/adaptive.hpp — adaptive RKMK with the Dormand-Prince 5(4) pair.
//
// Dormand & Prince (1980), "A family of embedded Runge-Kutta formulae",
// J. Comput. Appl. Math. 6; coefficients as in Hairer, Norsett & Wanner,
// Solving ODEs I, Table 5.2. On the group (rkmk.hpp) with the exact dexp^-1:
//   u_i = h sum_j a_ij k_j,  k_i = Jr(u_i)^-1 f(t + c_i h, Y0 exp(u_i)),
//   u = h sum_i b_i k_i (order 5),   Y1 = Y0 exp(u),
//   e = h sum_i (b_i - bhat_i) k_i   (the order-4 solution's difference, in the algebra).
// First same as last (FSAL; Dormand & Prince 1980, Hairer I §II.5): the 7th
// stage sits at Y1 itself (a_7j = b_j, c_7 = 1). Its k_7 = dexp^-1_{-u} f(t1, Y1)
// is taken at u, not 0, so k_7 itself is not the next step's k_1, but the rate
// f(t1, Y1) it is made from is: k_1 = dexp^-1_0 f(t1, Y1) = f(t1, Y1). That rate
// is kept and not evaluated again: 6 evaluations per attempt (accepted or
// rejected: a rejection keeps the k_1 of its start), plus one at t0. The
// states are bit for bit those of the 7-evaluation form (the kept rate is
// the same computation; after a step shortened to land on a grid time,
// where t0 + h may differ from that time in the last bit, the rate is
// evaluated again at the grid time). The stages are those of the fixed-step
// RkmkDormandPrince5 (rkmk.hpp, detail::rkmkStages): one stage loop for both.
//
// Error norm (Hairer I, eq. 4.11): RMS over the components of e of e_i / sc_i,
// sc_i = atol + rtol max(|x0_i|, |x1_i|) on the vector part and
// sc_i = atol + rtol on the algebra part (a rotation error is measured
// against 1 rad). Step-size controller (Hairer I, eq. 4.13):
// h_new = h min(facmax, max(facmin, safety err^(-1/5))), step accepted when err <= 1.
// A component whose scale is 0 (atol = 0 and the value exactly 0) with an
// estimate of exactly 0 contributes 0 (not 0/0); a NaN estimate stops the run
// (kNonFiniteState) instead of shrinking h forever. Grid times are
// breakpoints: the step that would cross one is shortened to land on it, and
// the next step resumes from the controller's unshortened proposal.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "liedyn/integrate/integrator.hpp"
#include "liedyn/integrate/rkmk.hpp"

namespace liedyn {

struct AdaptiveOptions {
  double atol = 1e-9;
  double rtol = 1e-9;
  double initial_step = 0.0;   ///< 0: chosen from the tolerances and f(t0, y0) (h > 0 in the call overrides)
  double max_step = 0.0;       ///< 0: no limit but the span
  long long max_steps = 10'000'000;  ///< accepted + rejected attempts
  double safety = 0.9;         ///< Hairer I, §II.4
  double min_factor = 0.2;     ///< facmin
  double max_factor = 5.0;     ///< facmax (1 right after a rejection)

  /// Ceres-style validation: true if the options are usable, else false with why.
  bool isValid(std::string* why) const {
    const auto fail = [why](const char* m) {
      if (why != nullptr) *why = m;
      return false;
    };
    if (!(atol >= 0.0) || !(rtol >= 0.0) || !std::isfinite(atol) || !std::isfinite(rtol) ||
        !(atol + rtol > 0.0)) {
      return fail("atol and rtol must be finite, >= 0 and not both 0");
    }
    if (!(initial_step >= 0.0) || !(max_step >= 0.0) || !std::isfinite(initial_step) ||
        !std::isfinite(max_step)) {
      return fail("initial_step and max_step must be finite and >= 0");
    }
    if (!(safety > 0.0 && safety < 1.0)) return fail("safety must be in (0, 1)");
    if (!(min_factor > 0.0 && min_factor < 1.0 && max_factor > 1.0 && std::isfinite(max_factor))) {
      return fail("need 0 < min_factor < 1 < max_factor < inf");
    }
    if (max_steps <= 0) return fail("max_steps must be positive");
    return true;
  }
};

/// The order-4 weights of the Dormand-Prince pair (Hairer I, Table 5.2),
/// b-hat; the order-5 ones are tableaux::kDormandPrince5.b.
inline constexpr double kDormandPrince4Weights[7] = {
    5179.0 / 57600, 0, 7571.0 / 16695, 393.0 / 640, -92097.0 / 339200, 187.0 / 2100, 1.0 / 40};

class AdaptiveRkmk45 : public IntegratorBase<AdaptiveRkmk45> {
  using Base = IntegratorBase<AdaptiveRkmk45>;

 public:
  static constexpr int kOrder = 5;
  static constexpr bool kAdaptive = true;
  static constexpr const char* kName = "RKMK-DP5(4)";

  explicit AdaptiveRkmk45(AdaptiveOptions options = {}) : options_(options) {
    std::string why;
    if (!options_.isValid(&why)) detail::throwInvalid("AdaptiveRkmk45: invalid options: ", why);
  }
  const AdaptiveOptions& options() const { return options_; }

  /// h here is the first step to try (0: automatic).
  void validateStep(std::span<const double>, double h) const {
    detail::validateFirstStep(kName, h);
  }

  /// One step of size h without step-size control: the order-5 solution, and
  /// in *err the scaled norm of the embedded estimate.
  template <BodySystem Sys>
  StateOf<Sys> attemptStep(const Sys& sys, double t, const StateOf<Sys>& y, double h, double* err) {
    using Ops = detail::ProductOps<typename Sys::Group, Sys::kVectorDim>;
    const typename Ops::Tangent f0 = Ops::rates(sys, t, y, stats_);
    typename Ops::Tangent f1 = Ops::Tangent::Zero();  // written by every attempt (zero: -Wmaybe-uninitialized)
    return trialStep<Ops>(sys, t, y, h, f0, &f1, err);
  }

  template <typename Sys, typename Observer, typename Output>
  void run(const Sys& sys, detail::RunState<StateOf<Sys>>& s, std::span<const double> times,
           double h_first, Observer& observer, Output& output) {
    using Ops = detail::ProductOps<typename Sys::Group, Sys::kVectorDim>;
    if (!Base::observe(sys, observer, times[0], s.z)) Base::stoppedByObserver(times[0]);
    Base::emit(sys, output, 0, times[0], s.z);
    const double span = times.back() - times.front();
    if (!(span > 0.0)) {  // every time equal: nothing to integrate
      for (std::size_t i = 1; i < times.size(); ++i) Base::emit(sys, output, i, times[i], s.z);
      return;
    }
    const double max_step = options_.max_step > 0.0 ? options_.max_step : span;
    // f(t, Y) at the present state: the first stage of the next attempt (FSAL)
    typename Ops::Tangent f0 = Ops::rates(sys, s.t, s.z, stats_);
    typename Ops::Tangent f1 = Ops::Tangent::Zero();  // written by every attempt (zero: -Wmaybe-uninitialized)
    bool f0_current = true;  // false: f0 is not f(s.t, s.z) (see below)
    double h = h_first > 0.0 ? h_first
               : options_.initial_step > 0.0 ? options_.initial_step
                                             : initialStep(times[0], f0);
    h = std::min(h, max_step);
    bool just_rejected = false;
    long long attempts = 0;
    for (std::size_t i = 1; i < times.size(); ++i) {
      const double t_target = times[i];
      while (s.t < t_target) {
        // the step to attempt; h stays the controller's proposal (a rest of a
        // few ulps landed at once must not become the next step's base: it
        // did, and the step after it was an underflow, see landIfTiny)
        const double h_try = detail::landIfTiny(s.t, h, t_target);
        const bool lands = h_try >= t_target - s.t;  // not s.t + h >= t_target: that can round either way
        detail::checkAdaptiveAttempt(kName, ++attempts, options_.max_steps, s.t, h_try, lands);
        const double hk = lands ? t_target - s.t : h_try;
        if (!f0_current) {
          f0 = Ops::rates(sys, s.t, s.z, stats_);
          f0_current = true;
        }
        double err = 0.0;
        const StateOf<Sys> y1 = trialStep<Ops>(sys, s.t, s.z, hk, f0, &f1, &err);
        if (!std::isfinite(err) || !detail::isFiniteState(y1)) {
          detail::throwIntegrationStatus(
              IntegrationStatus::kNonFiniteState, kName, ": the ", std::isfinite(err) ? "state" : "error estimate",
              " became non-finite (NaN or Inf) in the step from t = ", s.t, " (h = ", hk,
              "): the right-hand side returned NaN or Inf");
        }
        // Hairer I, eq. (4.13); an error of exactly 0 allows the largest growth.
        constexpr double kOrderExponent = -1.0 / 5.0;
        double factor = err > 0.0 ? options_.safety * std::pow(err, kOrderExponent) : options_.max_factor;
        factor = std::clamp(factor, options_.min_factor, just_rejected ? 1.0 : options_.max_factor);
        if (err <= 1.0) {
          const double t_stage = s.t + hk;  // the time f1 was evaluated at (c_7 = 1)
          s.t = lands ? t_target : t_stage;
          s.z = y1;
          // FSAL: f(t1, Y1) is the next k_1; evaluated again (before the
          // next attempt, if any) only when t1 is a grid time that t0 + h
          // missed in the last bit
          f0 = f1;
          f0_current = s.t == t_stage;
          ++s.step;
          ++stats_.steps;
          just_rejected = false;
          if (!Base::observe(sys, observer, s.t, s.z)) Base::stoppedByObserver(s.t);
          // a step shortened to land on a grid time does not shrink the next one
          h = std::min(lands ? std::max(h, hk * factor) : hk * factor, max_step);
        } else {
          ++stats_.rejected;
          just_rejected = true;
          h = std::min(hk * factor, max_step);
        }
      }
      Base::emit(sys, output, i, t_target, s.z);
    }
  }

 private:
  // f0 = f(t, y) (k_1); *f1 receives f(t + h, Y1), the next attempt's k_1.
  template <typename Ops, typename Sys>
  StateOf<Sys> trialStep(const Sys& sys, double t, const StateOf<Sys>& y, double h,
                         const typename Ops::Tangent& f0, typename Ops::Tangent* f1, double* err) {
    using T = typename Ops::Tangent;
    std::array<T, 7> k;
    const StateOf<Sys> y1 =
        detail::rkmkStages<tableaux::kDormandPrince5, -1>(sys, t, y, h, stats_, k, &f0, f1);
    T e = T::Zero();
    for (int i = 0; i < 7; ++i) {
      e += (h * (tableaux::kDormandPrince5.b[i] - kDormandPrince4Weights[i])) * k[i];  // e ← h Σ (b_i - b̂_i) k_i
    }
    constexpr int kG = Ops::kG;
    double sum = 0.0;
    for (int i = 0; i < Ops::kDim; ++i) {
      const double scale =
          i < kG ? options_.atol + options_.rtol
                 : options_.atol + options_.rtol * std::max(std::abs(value(y.x(i - kG))),
                                                            std::abs(value(y1.x(i - kG))));
      const double ei = value(e(i));
      if (ei == 0.0) continue;  // also when scale == 0: 0/0 counts as 0
      const double r = ei / scale;
      sum += r * r;
    }
    *err = std::sqrt(sum / Ops::kDim);
    return y1;
  }

  // Hairer I, §II.4 "Starting step size", simplified: h = 0.01 (|y|/|f|) in
  // the scaled norm, bounded by the span. Cheap and safe; the controller
  // corrects it within a few steps.
  // f = f(t0, y0).
  template <typename Tangent>
  double initialStep(double t0, const Tangent& f) const {
    double fnorm = 0.0;
    for (int i = 0; i < Tangent::RowsAtCompileTime; ++i) fnorm = std::max(fnorm, std::abs(value(f(i))));
    if (!std::isfinite(fnorm)) {
      detail::throwIntegrationStatus(IntegrationStatus::kNonFiniteState, kName,
                                     ": the right-hand side at t0 = ", t0, " is not finite");
    }
    constexpr double kStartFraction = 0.01;  // Hairer I, §II.4: 0.01 |y| / |f|
    constexpr double kMinRate = 1e-6;        // |f| below this counts as 1e-6 (a resting state)
    const double tol = options_.atol + options_.rtol;
    return kStartFraction * std::pow(tol, 0.2) / std::max(fnorm, kMinRate);
  }

  AdaptiveOptions options_;
};

}  // namespace liedyn
