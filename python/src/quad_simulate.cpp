// python/src/quad_simulate.cpp — closed- and open-loop flights
// (quad/simulate_by_name.hpp, quad/simulator.hpp) with the method picked by
// its registry name. Everything the flight needs is copied into C++ first,
// then the whole loop runs with the GIL released: flights on several Python
// threads run in parallel (liedyn.ensemble).
#include <chrono>
#include <cmath>
#include <optional>

#include "integrate_common.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/quad/simulate_by_name.hpp"
#ifdef LIEDYN_PY_HAVE_COMPARE
// the by-name flights compiled once in liedyn::compare (extern templates)
#include "liedyn/compare/flight.hpp"
#endif
#include "quad_common.hpp"

namespace liedyn::python {

using namespace liedyn::quad;

namespace {

State<SO3xR3d, 6> startState(const SO3xR3d& X0, const py::handle& x0) {
  return {X0, toMatrix<6, 1>(x0, "simulate: x0 (v_E, omega_B)")};
}

Wind windOf(const std::optional<Wind>& wind) { return wind ? *wind : Wind(); }

/// The flight and the seconds the C++ simulate() call took.
template <typename Controller>
std::pair<FlightLog, double> flyClosedLoop(const VehicleParams& params, const Controller& controller,
                                           const PyTrajectory& trajectory, const SO3xR3d& X0, const py::handle& x0,
                                           double T, double h, double log_dt, const std::string& method,
                                           const MethodOptions& options, const std::optional<Wind>& wind) {
  const State<SO3xR3d, 6> y0 = startState(X0, x0);
  const Trajectory traj = trajectory.f;  // a C++ function: no Python inside the loop
  const Wind w = windOf(wind);
  py::gil_scoped_release release;
  const auto t0 = std::chrono::steady_clock::now();
  FlightLog log = simulate(method, options, params, controller, traj, y0, T, h, log_dt, w);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {std::move(log), seconds};
}

template <typename Controller>
void bindSimulate(py::module_& m, const char* doc) {
  m.def(
      "simulate",
      [](const VehicleParams& params, const Controller& controller, const PyTrajectory& trajectory,
         const SO3xR3d& X0, const py::handle& x0, double T, double h, double log_dt, const std::string& method,
         double atol, double rtol, double max_step, long long max_steps, const std::optional<Wind>& wind,
         const std::string& scenario) {
        auto [log, seconds] = flyClosedLoop(params, controller, trajectory, X0, x0, T, h, log_dt, method,
                                            methodOptions(atol, rtol, max_step, max_steps), wind);
        (void)seconds;
        log.scenario = scenario;
        return logToDict(log);
      },
      py::arg("params"), py::arg("controller"), py::arg("trajectory"), py::arg("X0"), py::arg("x0"), py::arg("T"),
      py::arg("h"), py::arg("log_dt"), py::arg("method") = "rkmk4", py::arg("atol") = 1e-9, py::arg("rtol") = 1e-9,
      py::arg("max_step") = 0.0, py::arg("max_steps") = 10'000'000LL, py::arg("wind") = py::none(),
      py::arg("scenario") = "", doc);
  // The benchmark baseline (python/bench/bench_python.py): the same call,
  // returning the seconds of the C++ simulate() alone (no conversion to arrays).
  m.def(
      "_bench_simulate_cpp",
      [](const VehicleParams& params, const Controller& controller, const PyTrajectory& trajectory,
         const SO3xR3d& X0, const py::handle& x0, double T, double h, double log_dt, const std::string& method) {
        return flyClosedLoop(params, controller, trajectory, X0, x0, T, h, log_dt, method, MethodOptions{},
                             std::nullopt)
            .second;
      },
      py::arg("params"), py::arg("controller"), py::arg("trajectory"), py::arg("X0"), py::arg("x0"), py::arg("T"),
      py::arg("h"), py::arg("log_dt"), py::arg("method") = "rkmk4");
}

/// The controller a flight uses: the scenario's, or "lqr" / "geometric"
/// when given (closed-loop scenarios only).
ControllerKind controllerOf(const ScenarioSetup& setup, const std::string& controller) {
  if (controller.empty()) return setup.controller;
  if (setup.kind == ScenarioKind::kOpenLoop) {
    detail::throwInvalid("fly: scenario '", setup.name, "' is open loop (a rotor-speed schedule): it takes no controller");
  }
  if (controller == "lqr") return ControllerKind::kLqr;
  if (controller == "geometric") return ControllerKind::kGeometric;
  detail::throwInvalid("fly: unknown controller '", controller, "'; the controllers are: geometric, lqr");
}

/// Most bytes of rows a thread keeps between flights in flyScenario: a 60 s
/// flight at 100 Hz is 1.4 MB (6001 rows of ~240 bytes), 64 MiB a 46-minute
/// one (279 600 rows); a longer log's storage is given back after the flight,
/// whether it succeeded or threw, rather than held by an idle worker thread.
constexpr std::size_t kKeptFlightRowsBytes = std::size_t{64} << 20;

/// One flight of a named scenario (quad/scenario_registry.hpp) for
/// quad.fly: built, flown, measured by the sensors, all in C++ with the GIL
/// released; then only the kept columns become NumPy arrays.
///
/// The rows of a closed-loop flight are flown into one log per thread
/// (an open-loop pattern's log comes from compare::fly and replaces it),
/// measured in place and copied out, so a loop of flights (an ensemble's task, a Monte Carlo study)
/// allocates them once per thread, not once per flight: under Dask's workers,
/// whose glibc mmap threshold is fixed (the nanny sets
/// MALLOC_TRIM_THRESHOLD_), each fresh 1.4 MB block was mapped, faulted in
/// page by page (766 minor faults, 5-8 ms of system time per 30 ms flight)
/// and unmapped again (docs/python.md, "Ensembles on Dask: memory").
py::dict flyScenario(const std::string& scenario, const VehicleParams& params, const std::string& controller,
                     double T, double h, double log_dt, const std::string& method, double atol, double rtol,
                     const std::optional<Wind>& wind, const std::optional<SensorModel>& sensors,
                     const std::optional<std::vector<std::string>>& keep) {
  const std::optional<std::vector<int>> columns =
      keep ? std::optional<std::vector<int>>(logColumnIndices(*keep, "fly: keep")) : std::nullopt;
  if (!std::isfinite(T) || T < 0.0) detail::throwInvalid("fly: T = ", T, " must be finite and >= 0 (0: the scenario's)");
  if (!std::isfinite(log_dt) || !(log_dt > 0.0)) detail::throwInvalid("fly: log_dt = ", log_dt, " must be positive and finite");
  const MethodOptions options = methodOptions(atol, rtol, 0.0, 10'000'000LL);
  const Wind w = windOf(wind);
  thread_local FlightLog log;  // the GIL is released below: one log per thread
  struct CapTheKeptRows {        // on every way out, a throw included
    FlightLog& log;
    ~CapTheKeptRows() {
      if (log.rows.capacity() * sizeof(LogRow) > kKeptFlightRowsBytes) log = FlightLog{};
    }
  } cap{log};
  {
    py::gil_scoped_release release;
    const ScenarioSetup setup = buildScenario(scenario, params);
    const double duration = T > 0.0 ? T : setup.duration;
    switch (controllerOf(setup, controller)) {
      case ControllerKind::kLqr:
        simulateInto(log, method, options, params, LqrController::withBrysonWeights(params), setup.trajectory,
                     setup.y0, duration, h, log_dt, w);
        break;
      case ControllerKind::kGeometric:
        simulateInto(log, method, options, params, GeometricController(params), setup.trajectory, setup.y0,
                     duration, h, log_dt, w);
        break;
      case ControllerKind::kNone: {
#ifdef LIEDYN_PY_HAVE_COMPARE
        // the open-loop patterns as `liedyn simulate` flies them (compare::fly:
        // flySchedule onto the log grid, hover after the schedule's end)
        compare::FlightOptions o;
        o.integrator = method;
        o.method = options;
        o.h = h;
        o.duration = duration;
        o.log_rate = 1.0 / log_dt;
        o.wind = w;
        log = compare::fly(setup, params, o);
#else
        detail::throwInvalid("fly: the open-loop scenario '", setup.name,
                             "' needs the library built with its command (LIEDYN_BUILD_CLI)");
#endif
        break;
      }
    }
    if (sensors) measureInPlace(log, *sensors);
    log.vehicle = params.name;
    log.method = method;
    log.scenario = setup.name;
  }
  return columns ? logToDict(log, *columns) : logToDict(log);
}

}  // namespace

void initQuadSimulate(py::module_& root) {
  py::module_ m = root.attr("quad").cast<py::module_>();
  const char* doc =
      "simulate(params, controller, trajectory, X0, x0, T, h, log_dt, method='rkmk4', ...):\n"
      "the closed-loop flight over [0, T] (quad/simulator.hpp) from X0 = (R_EB, s_E) (SO3xR3) and\n"
      "x0 = (v_E, omega_B), logged every log_dt; the loop in C++, the GIL released.\n"
      "Returns the flight log as a dict of arrays (quad.log_columns()) plus 'vehicle', 'method',\n"
      "'scenario'. Use liedyn.quad.simulate, which fills in the defaults.";
  bindSimulate<LqrController>(m, doc);
  bindSimulate<GeometricController>(m, "The same with a GeometricController.");

  m.def("_fly", &flyScenario, py::arg("scenario"), py::arg("params"), py::arg("controller"), py::arg("T"),
        py::arg("h"), py::arg("log_dt"), py::arg("method"), py::arg("atol"), py::arg("rtol"), py::arg("wind"),
        py::arg("sensors"), py::arg("keep"),
        "One flight of a named scenario (quad.scenarios()), measured by the sensors if given,\n"
        "the kept columns only (all, and the strings, when keep is None): liedyn.quad.fly's core.");
  m.def(
      "simulate_open_loop",
      [](const RotorSpeedSchedule& schedule, const SO3xR3d& X0, const py::handle& x0, double h, double log_dt,
         const std::string& method, double atol, double rtol, const std::optional<Wind>& wind,
         const std::string& scenario) {
        const State<SO3xR3d, 6> y0 = startState(X0, x0);
        const Wind w = windOf(wind);
        const MethodOptions options = methodOptions(atol, rtol, 0.0, 10'000'000LL);
        FlightLog log;
        {
          py::gil_scoped_release release;
#ifdef LIEDYN_PY_HAVE_COMPARE
          log = liedyn::compare::simulateOpenLoop(method, options, schedule, y0, h, log_dt, w);
#else
          using Sys = QuadcopterSystem<ConstantRotorSpeeds>;
          log = withMethod<Sys>(method, options, [&](auto& m_) {
            return simulateOpenLoop(schedule, y0, h, log_dt, m_, w);
          });
#endif
        }
        log.scenario = scenario;
        return logToDict(log);
      },
      py::arg("schedule"), py::arg("X0"), py::arg("x0"), py::arg("h"), py::arg("log_dt"),
      py::arg("method") = "rkmk4", py::arg("atol") = 1e-9, py::arg("rtol") = 1e-9, py::arg("wind") = py::none(),
      py::arg("scenario") = "",
      "An open-loop flight of a rotor-speed schedule (quad/simulator.hpp, flySchedule: each\n"
      "piece integrated on its own, so no step crosses a jump), logged every log_dt.");
}

}  // namespace liedyn::python
