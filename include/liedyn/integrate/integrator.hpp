// liedyn/integrate/integrator.hpp — the driver shared by every method.
//
// After Drake's IntegratorBase (systems/analysis/integrator_base.h): a public,
// non-virtual interface (step, integrate) over the one thing each method
// provides, doStep(sys, t, y, h). Methods are static types (CRTP), so a step
// costs no virtual call and no allocation: every quantity is a fixed-size
// Eigen object on the stack.
//
// Each method declares
//   static constexpr int kOrder;               // global order of accuracy
//   static constexpr bool kHasErrorEstimate;   // embedded estimate or not
//   static constexpr const char* kName;
#pragma once

#include <cmath>
#include <limits>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/system.hpp"

namespace liedyn {
namespace detail {

/// Calls f(k, t_k, t_{k+1}) for the n steps of size h from t0 to tf, with
/// t_k = t0 + k h computed afresh (no accumulated round-off) and the last
/// step ending on tf. The slack keeps (tf - t0)/h = n from adding a step of
/// length ~1e-9 h.
inline long long stepCount(double t0, double tf, double h) {
  constexpr double kLandingSlack = 1e-9;
  return static_cast<long long>(std::ceil((tf - t0) / h - kLandingSlack));
}

template <typename F>
void forEachStep(double t0, double tf, double h, F&& f) {
  const long long n = stepCount(t0, tf, h);
  for (long long k = 0; k < n; ++k) {
    const double t = t0 + static_cast<double>(k) * h;
    const double t_next = (k + 1 == n) ? tf : t0 + static_cast<double>(k + 1) * h;
    f(k, t, t_next);
  }
}

}  // namespace detail

template <typename Derived>
class FixedStepIntegrator {
 public:
  /// One step of size h from (t, y).
  template <BodySystem Sys>
  StateOf<Sys> step(const Sys& sys, double t, const StateOf<Sys>& y, double h) {
    ++stats_.steps;
    return derived().doStep(sys, t, y, h, stats_);
  }

  /// From t0 to tf with steps of h (the last one shortened to land on tf).
  /// observer(t, y) is called at t0 and after every step.
  template <BodySystem Sys, typename Observer>
  StateOf<Sys> integrate(const Sys& sys, StateOf<Sys> y, double t0, double tf, double h,
                         Observer&& observer) {
    if (!(h > 0.0) || !std::isfinite(h)) {
      detail::throwInvalid(Derived::kName, ": step size h = ", h, " must be positive and finite");
    }
    if (!(tf >= t0) || !std::isfinite(tf) || !std::isfinite(t0)) {
      detail::throwInvalid(Derived::kName, ": final time ", tf, " must be finite and >= t0 = ", t0);
    }
    observer(t0, y);
    // The grid of detail::forEachStep, written out: behind its lambda GCC
    // stopped inlining the RKMK stages into this loop (RKMK4 at equal error
    // 50 us written out, 82 us through the lambda; integrators_bench).
    const long long n = detail::stepCount(t0, tf, h);
    for (long long k = 0; k < n; ++k) {
      const double t = t0 + static_cast<double>(k) * h;
      const double t_next = (k + 1 == n) ? tf : t0 + static_cast<double>(k + 1) * h;
      y = step(sys, t, y, t_next - t);
      observer(t_next, y);
    }
    return y;
  }

  template <BodySystem Sys>
  StateOf<Sys> integrate(const Sys& sys, const StateOf<Sys>& y, double t0, double tf, double h) {
    return integrate(sys, y, t0, tf, h, [](double, const StateOf<Sys>&) {});
  }

  const StepStats& stats() const { return stats_; }
  void resetStats() { stats_ = StepStats{}; }

 private:
  Derived& derived() { return static_cast<Derived&>(*this); }
  StepStats stats_;
};

}  // namespace liedyn
