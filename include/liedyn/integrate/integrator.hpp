// liedyn/integrate/integrator.hpp — the one interface every method offers.
//
// After Drake's IntegratorBase (systems/analysis/integrator_base.h) and
// Ceres' Solver::Summary: a public, non-virtual interface over the one thing
// each method family provides (run: advance a state through a grid of times).
// Methods are static types (CRTP), so a step costs no virtual call and no
// allocation; run-time selection by name is registry.hpp, on top of this.
//
// Every method — Lie group, variational, baseline, Boost.Odeint peer — takes
// the same system (a BodySystem, system.hpp; the LGVI needs the
// MechanicalSystem form of one, mechanical.hpp) and the same state
// State<G, N>, and offers the same calls:
//
//   y  = m.integrate(sys, y0, t0, tf, h [, observer]);         // throws on failure
//   ys = m.integrate(sys, y0, times, h [, observer]);          // one state per time, exactly on it
//   IntegrationSummary s = m.solve(sys, y, t0, tf, h [, observer]);       // never throws:
//   IntegrationSummary s = m.solveOnGrid(sys, y, times, h, out [, obs]);  // status + message
//
// h is the step of a fixed-step method, and the first step to try of an
// adaptive one (0: chosen from the tolerances, as Odeint's integrate_adaptive
// and SciPy's first_step). observer(t, y) is called at the start and after
// every step; it may return bool, false stopping the run
// (kStoppedByObserver). Grid times are breakpoints: fixed-step methods take
// steps of at most h between them and land on each, the adaptive one shortens
// the step that would cross one and goes on with its controller's step (no
// restart).
//
// Validation (docs/conventions.md, "Validation policy"): the step, the times
// and the initial state are checked before the first step; after every step
// the state is checked for NaN/Inf, and a non-finite one stops the run with
// the step index and time. solve() returns the last good state in y.
#pragma once

#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/system.hpp"

namespace liedyn {

/// What a run reports, after ceres::Solver::Summary.
struct IntegrationSummary {
  IntegrationStatus status = IntegrationStatus::kSuccess;
  std::string message;         ///< why it stopped; empty on success
  double t_final = 0.0;        ///< the time of the state returned
  long long failed_step = -1;  ///< index of the step that failed (-1: none)
  StepStats stats;             ///< counters of this run alone
  /// Distance of the final state from its group: | |q| - 1 | of the
  /// quaternion, or |R^T R - I|_F of the rotation-matrix baseline.
  double group_error = 0.0;

  bool ok() const { return status == IntegrationStatus::kSuccess; }
  /// One line: status, time reached, steps, evaluations, message.
  std::string briefReport() const {
    return detail::message(toString(status), ": t = ", t_final, ", ", stats.steps, " steps (",
                           stats.rejected, " rejected), ", stats.rhs_evaluations,
                           " evaluations, ", stats.exps, " exponentials",
                           message.empty() ? "" : "; ", message);
  }
};

namespace detail {

/// More fixed steps than this is taken for a mistake (h or the span off by
/// orders of magnitude): 1e15 steps run for months at 1e8 steps/s, and the
/// grid t0 + k h keeps k exact in a double only below 2^53 ~ 9e15.
inline constexpr double kMaxFixedSteps = 1e15;

/// The slack keeps (tf - t0)/h = n from adding a step of length ~1e-9 h.
inline constexpr double kLandingSlack = 1e-9;

/// Number of steps of at most h from t0 to tf (checked by the caller:
/// finite, h > 0, (tf - t0)/h <= kMaxFixedSteps).
inline long long stepCount(double t0, double tf, double h) {
  return static_cast<long long>(std::ceil((tf - t0) / h - kLandingSlack));
}

/// Calls the observer; a bool result of false asks the run to stop.
template <typename Observer, typename State>
bool notify(Observer& observer, double t, const State& y) {
  if constexpr (std::is_same_v<std::invoke_result_t<Observer&, double, const State&>, bool>) {
    return observer(t, y);
  } else {
    observer(t, y);
    return true;
  }
}

struct NoObserver {
  template <typename State>
  void operator()(double, const State&) const {}
};
struct NoGridOutput {
  template <typename State>
  void operator()(std::size_t, double, const State&) const {}
};

/// The checks every method makes before its first step.
inline void validateTimes(const char* who, std::span<const double> times) {
  if (times.empty()) throwInvalid(who, ": the grid of output times is empty");
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) throwInvalid(who, ": time ", i, " is ", times[i], ", not finite");
    if (i > 0 && !(times[i] >= times[i - 1])) {
      throwInvalid(who, ": times must not decrease, but t[", i, "] = ", times[i], " < t[", i - 1,
                   "] = ", times[i - 1]);
    }
  }
  if (!std::isfinite(times.back() - times.front())) {
    throwInvalid(who, ": the span ", times.front(), " .. ", times.back(), " overflows");
  }
}
inline void validateFixedStep(const char* who, std::span<const double> times, double h) {
  if (!(h > 0.0) || !std::isfinite(h)) {
    throwInvalid(who, ": step size h = ", h, " must be positive and finite");
  }
  const double n = (times.back() - times.front()) / h;
  if (!(n <= kMaxFixedSteps)) {
    throwInvalid(who, ": ", times.front(), " .. ", times.back(), " with h = ", h, " takes ", n,
                 " steps, more than ", kMaxFixedSteps, " (is h or the span mistyped?)");
  }
}

/// The first step of an adaptive method: finite and >= 0 (0: automatic).
inline void validateFirstStep(const char* who, double h) {
  if (!(h >= 0.0) || !std::isfinite(h)) {
    throwInvalid(who, ": the first step h = ", h, " must be finite and >= 0 (0: automatic)");
  }
}

/// What a run leaves behind when it stops early: the last good state.
template <typename Native>
struct RunState {
  Native z;
  double t;
  long long step = 0;  ///< index of the next step
};

/// How a method sees the state when it integrates State<G, N> itself (every
/// Lie-group method); baselines bring their own (Euler angles, matrix, ...).
struct CommonStateOps {
  template <typename Sys>
  using Native = StateOf<Sys>;
  template <typename Sys>
  static const StateOf<Sys>& toNative(const Sys&, const StateOf<Sys>& y) {
    return y;
  }
  template <typename Sys>
  static const StateOf<Sys>& fromNative(const Sys&, const StateOf<Sys>& z) {
    return z;
  }
  template <typename G, int N>
  static bool isFinite(const State<G, N>& z) {
    return isFiniteState(z);
  }
  template <typename G, int N>
  static double groupError(const State<G, N>& z) {
    return quaternionNormError(z.X);
  }
};

/// The checks of an adaptive loop before each attempt: the attempt budget,
/// and a step that no longer advances t (16 ulps of t) or is subnormal. A
/// step that lands on the next grid time always advances (t becomes that
/// time exactly), so it is never an underflow: a span of 1e-9 at t = 1e6 is
/// legitimate.
inline constexpr double kUnderflowUlps = 16.0;

/// The step to attempt from t towards t_target: h, or the rest of the span
/// when that rest is itself below the underflow threshold (a legitimate span
/// shorter than 16 ulps of t: land on it at once). The result is the
/// attempt only: the caller keeps h as its controller's proposal for the
/// step after the landing. Taken as the proposal, a rest of one ulp (a step
/// of exactly h from 2.23 ending at 2.2399999999999998, one ulp short of the
/// grid time 2.2400000000000002) grew only to facmax x 4.4e-16 = 2.2e-15 s,
/// an underflow at the next attempt.
inline double landIfTiny(double t, double h, double t_target) {
  const double rest = t_target - t;
  return rest <= kUnderflowUlps * std::numeric_limits<double>::epsilon() * std::abs(t) ? rest : h;
}

inline void checkAdaptiveAttempt(const char* who, long long attempts, long long max_steps, double t, double h,
                                 bool lands) {
  if (attempts > max_steps) {
    throwIntegrationStatus(IntegrationStatus::kTooManySteps, who, ": more than ", max_steps,
                           " step attempts at t = ", t, " (h = ", h, ")");
  }
  if (!lands && (h < kUnderflowUlps * std::numeric_limits<double>::epsilon() * std::abs(t) ||
                 h < std::numeric_limits<double>::min())) {
    throwIntegrationStatus(IntegrationStatus::kStepSizeUnderflow, who, ": step size underflow at t = ", t,
                           " (h = ", h, "): the solution is not smooth there or the tolerances are too tight");
  }
}

[[noreturn]] inline void throwNonFinite(const char* who, double t_next) {
  throwIntegrationStatus(IntegrationStatus::kNonFiniteState, who,
                         ": the state became non-finite (NaN or Inf) in the step to t = ", t_next,
                         "; solve() returns the last finite state");
}

}  // namespace detail

/// The public interface, over Derived::run. A method family provides
///   void validateStep(times, h), void run(const Sys&, RunState<Native>&, times, h, on_step, on_grid),
/// and its view of the state, StateOps (default detail::CommonStateOps):
///   template <class Sys> using Native = ...;
///   static Native toNative(const Sys&, const StateOf<Sys>&), fromNative(...),
///   static bool isFinite(const Native&), static double groupError(const Native&).
template <typename Derived, typename StateOps = detail::CommonStateOps>
class IntegratorBase : public StateOps {
 public:
  /// From t0 to tf; returns the state at tf, throws IntegrationError /
  /// InvalidArgument (or what the system itself throws) on failure.
  template <BodySystem Sys, typename Observer = detail::NoObserver>
  StateOf<Sys> integrate(const Sys& sys, const StateOf<Sys>& y0, double t0, double tf, double h,
                         Observer&& observer = {}) {
    const double times[2] = {t0, tf};
    StateOf<Sys> y = y0;
    runChecked(sys, y, times, h, observer, detail::NoGridOutput{});
    return y;
  }

  /// The states on a grid of times (non-decreasing, times[0] the start).
  template <BodySystem Sys, typename Observer = detail::NoObserver>
  std::vector<StateOf<Sys>> integrate(const Sys& sys, const StateOf<Sys>& y0,
                                      std::span<const double> times, double h,
                                      Observer&& observer = {}) {
    std::vector<StateOf<Sys>> out;
    out.reserve(times.size());
    integrateOnGrid(sys, y0, times, h,
                    [&](std::size_t, double, const StateOf<Sys>& yi) { out.push_back(yi); }, observer);
    return out;
  }

  /// Onto a grid, throwing: output(i, times[i], y_i) for every time; returns
  /// the state at times.back().
  template <BodySystem Sys, typename Output, typename Observer = detail::NoObserver>
  StateOf<Sys> integrateOnGrid(const Sys& sys, const StateOf<Sys>& y0, std::span<const double> times,
                               double h, Output&& output, Observer&& observer = {}) {
    StateOf<Sys> y = y0;
    runChecked(sys, y, times, h, observer, output);
    return y;
  }

  /// The non-throwing form (usable inside a Ceres cost functor): y is the
  /// start on entry and, on return, the state at summary.t_final (tf on
  /// success, the last good state otherwise).
  template <BodySystem Sys, typename Observer = detail::NoObserver>
  IntegrationSummary solve(const Sys& sys, StateOf<Sys>& y, double t0, double tf, double h,
                           Observer&& observer = {}) noexcept {
    const double times[2] = {t0, tf};
    return solveOnGrid(sys, y, times, h, detail::NoGridOutput{}, observer);
  }

  /// Non-throwing, onto a grid: output(i, times[i], y_i) for every time.
  template <BodySystem Sys, typename Output, typename Observer = detail::NoObserver>
  IntegrationSummary solveOnGrid(const Sys& sys, StateOf<Sys>& y, std::span<const double> times,
                                 double h, Output&& output, Observer&& observer = {}) noexcept {
    IntegrationSummary summary;
    const StepStats before = stats_;
    using NativeT = typename Derived::template Native<Sys>;
    detail::RunState<NativeT> run_state{NativeT{}, times.empty() ? 0.0 : times.front()};
    bool started = false;
    try {
      validate(sys, y, times, h);
      run_state.z = Derived::toNative(sys, y);
      started = true;
      derived().run(sys, run_state, times, h, observer, output);
    } catch (const IntegrationError& e) {
      summary.status = e.status();
      summary.message = annotate(e.what(), run_state);
      summary.failed_step = run_state.step;
    } catch (const InvalidArgument& e) {
      if (!started) {  // rejected before the first step
        summary.status = IntegrationStatus::kInvalidArgument;
        summary.message = e.what();
      } else {  // thrown during the run: by the system's code or a kernel (Jr^-1 at 2 pi)
        summary.status = IntegrationStatus::kSystemError;
        summary.message = annotate(e.what(), run_state);
        summary.failed_step = run_state.step;
      }
    } catch (const std::exception& e) {
      summary.status = IntegrationStatus::kSystemError;
      summary.message = detail::message(Derived::kName, ": the system threw at step ", run_state.step,
                                        " (t = ", run_state.t, "): ", e.what());
      summary.failed_step = run_state.step;
    } catch (...) {
      summary.status = IntegrationStatus::kSystemError;
      summary.message = detail::message(Derived::kName, ": the system threw a non-standard exception");
    }
    if (started) {
      y = Derived::fromNative(sys, run_state.z);
      summary.group_error = Derived::groupError(run_state.z);
    }
    summary.t_final = run_state.t;
    summary.stats = minus(stats_, before);
    return summary;
  }

  /// Counters since construction or resetStats().
  const StepStats& stats() const { return stats_; }
  void resetStats() { stats_ = StepStats{}; }

 protected:
  template <BodySystem Sys>
  void validate(const Sys& sys, const StateOf<Sys>& y0, std::span<const double> times, double h) {
    detail::validateTimes(Derived::kName, times);
    derived().validateStep(times, h);
    if (!Derived::isFinite(Derived::toNative(sys, y0))) {
      detail::throwInvalid(Derived::kName, ": the initial state is not finite");
    }
  }

  template <BodySystem Sys, typename Observer, typename Output>
  void runChecked(const Sys& sys, StateOf<Sys>& y, std::span<const double> times, double h,
                  Observer& observer, Output&& output) {
    validate(sys, y, times, h);
    using NativeT = typename Derived::template Native<Sys>;
    detail::RunState<NativeT> run_state{Derived::toNative(sys, y), times.front()};
    try {
      derived().run(sys, run_state, times, h, observer, output);
    } catch (const IntegrationError& e) {
      throw IntegrationError(annotate(e.what(), run_state), e.status());
    }
    y = Derived::fromNative(sys, run_state.z);
  }

  /// The failure's message with the step that failed and the time it started from.
  template <typename Native>
  static std::string annotate(const char* what, const detail::RunState<Native>& s) {
    return detail::message(what, " [at step ", s.step, ", from t = ", s.t, "]");
  }

  /// Calls observer(t, y) with the common state (converted only when the
  /// method's own state differs); false means stop.
  template <typename Sys, typename Observer, typename Native>
  static bool observe(const Sys& sys, Observer& observer, double t, const Native& z) {
    if constexpr (std::is_same_v<std::remove_cvref_t<Observer>, detail::NoObserver>) {
      return true;
    } else if constexpr (std::is_same_v<Native, StateOf<Sys>>) {
      return detail::notify(observer, t, z);
    } else {
      return detail::notify(observer, t, Derived::fromNative(sys, z));
    }
  }
  template <typename Sys, typename Output, typename Native>
  static void emit(const Sys& sys, Output& output, std::size_t i, double t, const Native& z) {
    if constexpr (!std::is_same_v<std::remove_cvref_t<Output>, detail::NoGridOutput>) {
      if constexpr (std::is_same_v<Native, StateOf<Sys>>) {
        output(i, t, z);
      } else {
        output(i, t, Derived::fromNative(sys, z));
      }
    }
  }
  [[noreturn]] static void stoppedByObserver(double t) {
    detail::throwIntegrationStatus(IntegrationStatus::kStoppedByObserver, Derived::kName,
                                   ": the observer stopped the run at t = ", t);
  }

  StepStats stats_;

 private:
  static StepStats minus(const StepStats& a, const StepStats& b) {
    return {a.steps - b.steps, a.rejected - b.rejected, a.rhs_evaluations - b.rhs_evaluations,
            a.exps - b.exps, a.newton_iterations - b.newton_iterations};
  }
  Derived& derived() { return static_cast<Derived&>(*this); }
};

/// Fixed-step methods: Derived provides doStep(sys, t, z, h, stats) on its
/// own state. This is the one fixed-step driver loop of the library.
template <typename Derived, typename StateOps = detail::CommonStateOps>
class FixedStepIntegrator : public IntegratorBase<Derived, StateOps> {
  using Base = IntegratorBase<Derived, StateOps>;

 public:
  static constexpr bool kAdaptive = false;

  /// One step of size h from (t, y), unchecked (the inner loop of run).
  /// Flattened as run() is, so that a loop of step() calls gets the stages
  /// inlined whatever the calling translation unit: in a scratch benchmark
  /// CF4's carried step() went 143 -> 110 ns (a step inside run(): 107 ns);
  /// docs/performance.md, "The carried-state BM_Step figures" (issue 11).
  template <BodySystem Sys>
  [[gnu::flatten]] StateOf<Sys> step(const Sys& sys, double t, const StateOf<Sys>& y, double h) {
    ++this->stats_.steps;
    return Derived::fromNative(sys, derived().doStep(sys, t, Derived::toNative(sys, y), h, this->stats_));
  }

  void validateStep(std::span<const double> times, double h) const {
    detail::validateFixedStep(Derived::kName, times, h);
  }

  template <typename Sys, typename Native, typename Observer, typename Output>
  [[gnu::flatten]] void run(const Sys& sys, detail::RunState<Native>& s, std::span<const double> times,
                            double h, Observer& observer, Output& output) {
    if (!Base::observe(sys, observer, times[0], s.z)) Base::stoppedByObserver(times[0]);
    Base::emit(sys, output, 0, times[0], s.z);
    for (std::size_t i = 1; i < times.size(); ++i) {
      const double t0 = times[i - 1], t1 = times[i];
      // Steps of h from t0, t_k = t0 + k h computed afresh (no accumulated
      // round-off), the last one shortened to land on t1. Written out here,
      // not behind a lambda: GCC stopped inlining the RKMK stages into a
      // lambda-driven loop (RKMK4 at equal error 82 us against 50 us).
      const long long n = detail::stepCount(t0, t1, h);
      for (long long k = 0; k < n; ++k) {
        const double t = t0 + static_cast<double>(k) * h;
        const double t_next = (k + 1 == n) ? t1 : t0 + static_cast<double>(k + 1) * h;
        Native z = derived().doStep(sys, t, s.z, t_next - t, this->stats_);
        // a step that produced NaN/Inf is not counted: steps are the accepted ones
        if (!Derived::isFinite(z)) detail::throwNonFinite(Derived::kName, t_next);
        ++this->stats_.steps;
        s.z = z;
        s.t = t_next;
        ++s.step;
        if (!Base::observe(sys, observer, t_next, s.z)) Base::stoppedByObserver(t_next);
      }
      s.t = t1;
      Base::emit(sys, output, i, t1, s.z);
    }
  }

 private:
  Derived& derived() { return static_cast<Derived&>(*this); }
};

}  // namespace liedyn
