// python/src/integrate_common.hpp — one integration by registry name onto a
// grid of times, and its result as a dict of NumPy arrays; shared by the
// built-in problems (integrate.cpp) and the systems written in Python
// (integrate_python.cpp).
#pragma once

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "common.hpp"
#include "liedyn/integrate/registry.hpp"

namespace liedyn::python {

/// Options of an integration call: the registry's MethodOptions.
inline MethodOptions methodOptions(double atol, double rtol, double max_step, long long max_steps) {
  MethodOptions o;
  o.adaptive.atol = atol;
  o.adaptive.rtol = rtol;
  o.adaptive.max_step = max_step;
  o.adaptive.max_steps = max_steps;
  return o;
}

template <typename StateT>
struct GridRun {
  std::vector<StateT> states;
  StepStats stats;
  std::string method;
};

/// integrateOnGrid with the method of that name (throws the library's errors).
/// The GIL is released around the loop when `release` (the system must not
/// call into Python then).
template <typename Sys>
GridRun<StateOf<Sys>> runOnGrid(const Sys& sys, const std::string& name, const MethodOptions& options,
                                const StateOf<Sys>& y0, const std::vector<double>& times, double h,
                                bool release) {
  GridRun<StateOf<Sys>> run;
  run.states.reserve(times.size());
  std::optional<py::gil_scoped_release> unlocked;
  if (release) unlocked.emplace();
  withMethod<Sys>(name, options, [&](auto& method) {
    method.integrateOnGrid(sys, y0, times, h,
                           [&](std::size_t, double, const StateOf<Sys>& y) { run.states.push_back(y); });
    run.stats = method.stats();
    run.method = std::remove_cvref_t<decltype(method)>::kName;
    return 0;
  });
  return run;
}

/// {"t": (M,), "q": (M, 4) (w, x, y, z), ["p": (M, 3) translation,] "x": (M, N),
///  "method": name, "stats": {...}}.
template <typename StateT>
py::dict gridResult(const GridRun<StateT>& run, const std::vector<double>& times) {
  using G = typename StateT::Group;
  constexpr int N = StateT::kVectorDim;
  constexpr bool kTranslation = !std::is_same_v<G, SO3d>;
  const auto m = static_cast<py::ssize_t>(run.states.size());
  auto t = newArray({m});
  auto q = newArray({m, 4});
  auto x = newArray({m, N});
  auto p = newArray({m, kTranslation ? 3 : 0});
  for (py::ssize_t i = 0; i < m; ++i) {
    const StateT& y = run.states[static_cast<std::size_t>(i)];
    t.mutable_data()[i] = times[static_cast<std::size_t>(i)];
    const Eigen::Quaterniond* qq;
    if constexpr (kTranslation) {
      qq = &y.X.rotation().quaternion();
      for (int k = 0; k < 3; ++k) p.mutable_data()[3 * i + k] = y.X.translation()(k);
    } else {
      qq = &y.X.quaternion();
    }
    double* qo = q.mutable_data() + 4 * i;
    qo[0] = qq->w();
    qo[1] = qq->x();
    qo[2] = qq->y();
    qo[3] = qq->z();
    for (int k = 0; k < N; ++k) x.mutable_data()[N * i + k] = y.x(k);
  }
  py::dict out;
  out["t"] = t;
  out["q"] = q;
  if (kTranslation) out["p"] = p;
  out["x"] = x;
  out["method"] = run.method;
  py::dict stats;
  stats["steps"] = run.stats.steps;
  stats["rejected"] = run.stats.rejected;
  stats["rhs_evaluations"] = run.stats.rhs_evaluations;
  stats["exps"] = run.stats.exps;
  stats["newton_iterations"] = run.stats.newton_iterations;
  out["stats"] = stats;
  return out;
}

/// The doc of the common keyword arguments of the integrate functions.
inline constexpr const char* kIntegrateArgsDoc =
    "method: a registry name (liedyn.integrators()); times: the output grid (1-D,\n"
    "non-decreasing, times[0] the start); h: the step (the first step of an adaptive\n"
    "method, 0 = automatic); atol, rtol, max_step, max_steps: the adaptive options.\n"
    "Returns {'t', 'q' (M, 4) as (w, x, y, z), ['p' (M, 3),] 'x' (M, N), 'method', 'stats'}.\n"
    "Errors: ValueError (bad arguments, the C++ message), liedyn.IntegrationError\n"
    "(a RuntimeError: the run failed; its message names the step and time).";

}  // namespace liedyn::python
