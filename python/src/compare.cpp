// python/src/compare.cpp — the integrator comparison of `liedyn compare`
// (liedyn/compare/harness.hpp, report.hpp) and flights of a named scenario
// with an integrator by name (compare/flight.hpp), from the in-tree library
// liedyn_compare. Its tables come back as dicts of NumPy arrays (one per
// column, strings as lists); the run itself is the library's (every method
// is compiled there, not here), with the GIL released.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "integrate_common.hpp"
#include "liedyn/compare/flight.hpp"
#include "liedyn/compare/harness.hpp"
#include "liedyn/compare/report.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "quad_common.hpp"

namespace liedyn::python {

using namespace liedyn::compare;

namespace {

/// A column of numbers of the rows, as a float64 array.
template <typename Row, typename F>
py::array_t<double> numberColumn(const std::vector<Row>& rows, F&& f) {
  auto out = newArray({static_cast<py::ssize_t>(rows.size())});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) p[i] = static_cast<double>(f(rows[i]));
  return out;
}
/// A column of integers as an int64 array.
template <typename Row, typename F>
py::array_t<std::int64_t> integerColumn(const std::vector<Row>& rows, F&& f) {
  py::array_t<std::int64_t> out(static_cast<py::ssize_t>(rows.size()));
  std::int64_t* p = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) p[i] = static_cast<std::int64_t>(f(rows[i]));
  return out;
}
template <typename Row, typename F>
py::list stringColumn(const std::vector<Row>& rows, F&& f) {
  py::list out;
  for (const Row& r : rows) out.append(std::string(f(r)));
  return out;
}
template <typename Row, typename F>
py::array_t<bool> boolColumn(const std::vector<Row>& rows, F&& f) {
  py::array_t<bool> out(static_cast<py::ssize_t>(rows.size()));
  bool* p = out.mutable_data();
  for (std::size_t i = 0; i < rows.size(); ++i) p[i] = f(rows[i]);
  return out;
}

py::dict runsTable(const std::vector<RunResult>& r) {
  py::dict d;
  d["problem"] = stringColumn(r, [](const RunResult& x) { return x.problem; });
  d["method"] = stringColumn(r, [](const RunResult& x) { return x.method; });
  d["kind"] = stringColumn(r, [](const RunResult& x) { return x.kind; });
  d["order"] = integerColumn(r, [](const RunResult& x) { return x.order; });
  d["adaptive"] = boolColumn(r, [](const RunResult& x) { return x.adaptive; });
  d["step"] = numberColumn(r, [](const RunResult& x) { return x.step; });
  d["tolerance"] = numberColumn(r, [](const RunResult& x) { return x.tolerance; });
  d["status"] = stringColumn(r, [](const RunResult& x) { return x.status; });
  d["message"] = stringColumn(r, [](const RunResult& x) { return x.message; });
  d["error"] = numberColumn(r, [](const RunResult& x) { return x.error; });
  d["steps"] = integerColumn(r, [](const RunResult& x) { return x.steps; });
  d["rejected"] = integerColumn(r, [](const RunResult& x) { return x.rejected; });
  d["rhs_evaluations"] = integerColumn(r, [](const RunResult& x) { return x.rhs_evaluations; });
  d["exps"] = integerColumn(r, [](const RunResult& x) { return x.exps; });
  d["wall_seconds"] = numberColumn(r, [](const RunResult& x) { return x.wall_seconds; });
  d["energy_error"] = numberColumn(r, [](const RunResult& x) { return x.energy_error; });
  d["casimir_error"] = numberColumn(r, [](const RunResult& x) { return x.casimir_error; });
  d["group_error"] = numberColumn(r, [](const RunResult& x) { return x.group_error; });
  return d;
}

py::dict slopesTable(const std::vector<SlopeResult>& r) {
  py::dict d;
  d["problem"] = stringColumn(r, [](const SlopeResult& x) { return x.problem; });
  d["method"] = stringColumn(r, [](const SlopeResult& x) { return x.method; });
  d["order"] = integerColumn(r, [](const SlopeResult& x) { return x.order; });
  d["adaptive"] = boolColumn(r, [](const SlopeResult& x) { return x.adaptive; });
  d["slope"] = numberColumn(r, [](const SlopeResult& x) { return x.slope; });
  d["points"] = integerColumn(r, [](const SlopeResult& x) { return x.points; });
  return d;
}

py::dict referencesTable(const std::vector<ReferenceInfo>& r) {
  py::dict d;
  d["problem"] = stringColumn(r, [](const ReferenceInfo& x) { return x.problem; });
  d["final_time"] = numberColumn(r, [](const ReferenceInfo& x) { return x.final_time; });
  d["method_a"] = stringColumn(r, [](const ReferenceInfo& x) { return x.method_a; });
  d["method_b"] = stringColumn(r, [](const ReferenceInfo& x) { return x.method_b; });
  d["step_a"] = numberColumn(r, [](const ReferenceInfo& x) { return x.step_a; });
  d["step_b"] = numberColumn(r, [](const ReferenceInfo& x) { return x.step_b; });
  d["agreement"] = numberColumn(r, [](const ReferenceInfo& x) { return x.agreement; });
  return d;
}

py::dict longRunsTable(const std::vector<LongRunResult>& r) {
  py::dict d;
  d["problem"] = stringColumn(r, [](const LongRunResult& x) { return x.problem; });
  d["method"] = stringColumn(r, [](const LongRunResult& x) { return x.method; });
  d["step"] = numberColumn(r, [](const LongRunResult& x) { return x.step; });
  d["tolerance"] = numberColumn(r, [](const LongRunResult& x) { return x.tolerance; });
  d["steps"] = integerColumn(r, [](const LongRunResult& x) { return x.steps; });
  d["status"] = stringColumn(r, [](const LongRunResult& x) { return x.status; });
  d["message"] = stringColumn(r, [](const LongRunResult& x) { return x.message; });
  d["final_time"] = numberColumn(r, [](const LongRunResult& x) { return x.final_time; });
  d["max_energy_error"] = numberColumn(r, [](const LongRunResult& x) { return x.max_energy_error; });
  d["final_energy_error"] = numberColumn(r, [](const LongRunResult& x) { return x.final_energy_error; });
  d["max_casimir_error"] = numberColumn(r, [](const LongRunResult& x) { return x.max_casimir_error; });
  d["final_group_error"] = numberColumn(r, [](const LongRunResult& x) { return x.final_group_error; });
  d["energy_slope"] = numberColumn(r, [](const LongRunResult& x) { return x.energy_slope; });
  d["wall_seconds"] = numberColumn(r, [](const LongRunResult& x) { return x.wall_seconds; });
  // the samples of each run: (K, 4) arrays of (t, energy, Casimir, group error)
  py::list samples;
  for (const LongRunResult& x : r) {
    auto a = newArray({static_cast<py::ssize_t>(x.samples.size()), 4});
    double* p = a.mutable_data();
    for (std::size_t k = 0; k < x.samples.size(); ++k) {
      p[4 * k] = x.samples[k].t;
      p[4 * k + 1] = x.samples[k].energy_error;
      p[4 * k + 2] = x.samples[k].casimir_error;
      p[4 * k + 3] = x.samples[k].group_error;
    }
    samples.append(a);
  }
  d["samples"] = samples;
  return d;
}

py::dict trajectoryTable(const std::vector<TrajectoryRow>& r) {
  py::dict d;
  d["method"] = stringColumn(r, [](const TrajectoryRow& x) { return x.method; });
  d["step"] = numberColumn(r, [](const TrajectoryRow& x) { return x.step; });
  d["t"] = numberColumn(r, [](const TrajectoryRow& x) { return x.t; });
  d["x"] = numberColumn(r, [](const TrajectoryRow& x) { return x.x; });
  d["y"] = numberColumn(r, [](const TrajectoryRow& x) { return x.y; });
  d["z"] = numberColumn(r, [](const TrajectoryRow& x) { return x.z; });
  d["x_ref"] = numberColumn(r, [](const TrajectoryRow& x) { return x.x_ref; });
  d["y_ref"] = numberColumn(r, [](const TrajectoryRow& x) { return x.y_ref; });
  d["z_ref"] = numberColumn(r, [](const TrajectoryRow& x) { return x.z_ref; });
  d["attitude_error"] = numberColumn(r, [](const TrajectoryRow& x) { return x.attitude_error; });
  d["position_error"] = numberColumn(r, [](const TrajectoryRow& x) { return x.position_error; });
  return d;
}

py::dict optionsDict(const CompareOptions& o) {
  py::dict d;
  d["problems"] = o.problems;
  d["integrators"] = o.integrators;
  d["steps"] = o.steps;
  d["tolerances"] = o.tolerances;
  d["duration"] = o.duration;
  d["long_steps"] = o.long_steps;
  d["threads"] = o.threads;
  d["repeats"] = o.repeats;
  return d;
}

py::dict machineDict(const MachineInfo& m) {
  py::dict d;
  d["cpu"] = m.cpu;
  d["compiler"] = m.compiler;
  d["flags"] = m.flags;
  d["commit"] = m.commit;
  d["build_type"] = m.build_type;
  d["cores"] = m.cores;
  d["threads"] = m.threads;
  return d;
}

}  // namespace

void initCompare(py::module_& root) {
  py::module_ m = root.def_submodule(
      "compare",
      "The integrator comparison of `liedyn compare` (compare/harness.hpp): every method on the\n"
      "reference problems, work-precision and long-time behaviour, tables as dicts of arrays;\n"
      "and fly(), a named scenario with an integrator by name (what `liedyn simulate` flies).");

  m.def(
      "problems",
      [] {
        py::list out;
        for (const ProblemInfo& p : problemInfos()) {
          py::dict d;
          d["name"] = std::string(p.name);
          d["description"] = std::string(p.description);
          d["final_time"] = p.final_time;
          d["steps"] = p.steps;
          d["reference_step"] = p.reference_step;
          d["long_step"] = p.long_step;
          d["conservative"] = p.conservative;
          out.append(d);
        }
        return out;
      },
      "The reference problems, in the order `liedyn list problems` prints them: dicts of name,\n"
      "description, final_time, steps (the default step sizes), reference_step, long_step,\n"
      "conservative.");
  m.attr("DEFAULT_TOLERANCES") = kDefaultTolerances;
  m.attr("TARGET_ERROR") = kTargetError;

  py::class_<CompareResults>(m, "Results",
                             "What run() found. Tables are dicts of columns: NumPy arrays for numbers\n"
                             "(float64; int64 for counters; bool), lists for strings.")
      .def_property_readonly("options", [](const CompareResults& r) { return optionsDict(r.options); },
                             "The options of the run, as a dict.")
      .def_property_readonly("machine", [](const CompareResults& r) { return machineDict(r.machine); },
                             "cpu, compiler, flags, commit, build_type, cores, threads.")
      .def_property_readonly("references", [](const CompareResults& r) { return referencesTable(r.references); },
                             "The reference solutions and their cross-check (references.csv's columns).")
      .def_property_readonly("runs", [](const CompareResults& r) { return runsTable(r.runs); },
                             "One row per work-precision run (work_precision.csv's columns): problem,\n"
                             "method, kind, order, adaptive, step, tolerance, status, message, error,\n"
                             "steps, rejected, rhs_evaluations, exps, wall_seconds, energy_error,\n"
                             "casimir_error, group_error.")
      .def_property_readonly("slopes", [](const CompareResults& r) { return slopesTable(r.slopes); },
                             "Measured order per problem and method: problem, method, order, adaptive,\n"
                             "slope (NaN: fewer than 3 points in range), points.")
      .def_property_readonly("long_runs", [](const CompareResults& r) { return longRunsTable(r.long_runs); },
                             "One row per long run, and 'samples': a list of (K, 4) arrays of\n"
                             "(t, energy error, Casimir error, group error).")
      .def_property_readonly("trajectory", [](const CompareResults& r) { return trajectoryTable(r.trajectory); },
                             "The quadcopter's trajectory and attitude error per method.")
      .def_property_readonly(
          "recommendations",
          [](const CompareResults& r) {
            py::list out;
            for (const Recommendation& x : r.recommendations) {
              py::dict d;
              d["problem"] = x.problem;
              d["method"] = x.method;
              d["reason"] = x.reason;
              out.append(d);
            }
            return out;
          },
          "Per problem, the recommended method and why: list of dicts.")
      .def_readonly("total_seconds", &CompareResults::total_seconds, "Wall time of the whole comparison.")
      .def("summary_table", &summaryTable, "The summary table `liedyn compare` prints.")
      .def(
          "markdown_report",
          [](const CompareResults& r) { return markdownReport(r, PlotOutcome{}); },
          "The Markdown report (report.md's text, without plots).")
      .def(
          "write_csv",
          [](const CompareResults& r, const std::string& dir) {
            prepareOutputDirectory(dir);
            return writeCsvFiles(r, dir);
          },
          py::arg("dir"), "Writes the CSV tables into dir (created if its parent exists); returns their paths.")
      .def("__repr__", [](const CompareResults& r) {
        return "compare.Results(" + std::to_string(r.runs.size()) + " runs, " +
               std::to_string(r.long_runs.size()) + " long runs)";
      });

  m.def(
      "run",
      [](const std::vector<std::string>& problems, const std::vector<std::string>& integrators,
         const std::vector<double>& steps, const std::vector<double>& tolerances, double duration,
         long long long_steps, int threads, int repeats) {
        CompareOptions o;
        o.problems = problems;
        o.integrators = integrators;
        o.steps = steps;
        o.tolerances = tolerances;
        o.duration = duration;
        o.long_steps = long_steps;
        o.threads = threads;
        o.repeats = repeats;
        py::gil_scoped_release release;
        return runComparison(o);
      },
      py::arg("problems") = std::vector<std::string>{}, py::arg("integrators") = std::vector<std::string>{},
      py::arg("steps") = std::vector<double>{}, py::arg("tolerances") = std::vector<double>{},
      py::arg("duration") = 0.0, py::arg("long_steps") = 100000LL, py::arg("threads") = 0,
      py::arg("repeats") = 3,
      "run(problems=[], integrators=[], steps=[], tolerances=[], duration=0, long_steps=100000,\n"
      "threads=0, repeats=3) -> Results: the comparison (compare::runComparison; empty lists:\n"
      "all problems / methods / each problem's default steps / DEFAULT_TOLERANCES; duration 0:\n"
      "each problem's final_time; long_steps 0: no long runs; threads 0: all cores, 1 inside a\n"
      "Dask worker). Bad options are a ValueError naming the first (the C++ message). The results\n"
      "other than wall times are the same for any thread count. The GIL is released.");
  m.def(
      "log_log_slope", [](const std::vector<double>& x, const std::vector<double>& y) { return logLogSlope(x, y); },
      py::arg("x"), py::arg("y"), "Least-squares slope of log y against log x (NaN for fewer than 2 points).");

  m.def(
      "fly",
      [](const std::string& scenario, const py::handle& vehicle, const std::string& integrator, double h,
         double duration, double log_rate, double atol, double rtol, const std::optional<quad::Wind>& wind,
         const std::string& sensors, std::uint64_t seed) {
        const quad::VehicleParams params = py::isinstance<py::str>(vehicle)
                                               ? quad::vehicleByNameOrFile(vehicle.cast<std::string>())
                                               : vehicle.cast<quad::VehicleParams>();
        FlightOptions o;
        o.integrator = integrator;
        o.method = methodOptions(atol, rtol, 0.0, 10'000'000LL);
        o.h = h;
        o.duration = duration;
        o.log_rate = log_rate;
        if (wind) o.wind = *wind;
        const quad::SensorModel model = sensorModelFromSpec(sensors, seed);
        const bool noisy = !isNoNoise(sensors);
        quad::FlightLog log;
        {
          py::gil_scoped_release release;
          const quad::ScenarioSetup setup = quad::buildScenario(scenario, params);
          log = fly(setup, params, o);
          if (noisy) {
            quad::FlightLog measured = quad::measure(log, model);
            measured.vehicle = log.vehicle;
            measured.method = log.method;
            measured.scenario = log.scenario;
            log = std::move(measured);
          }
        }
        return logToDict(log);
      },
      py::arg("scenario"), py::arg("vehicle") = "hummingbird", py::arg("integrator") = "rkmk4", py::arg("h") = 1e-3,
      py::arg("duration") = 0.0, py::arg("log_rate") = 100.0, py::arg("atol") = 1e-9, py::arg("rtol") = 1e-9,
      py::arg("wind") = py::none(), py::arg("sensors") = "none", py::arg("seed") = 1,
      "fly(scenario, vehicle='hummingbird', integrator='rkmk4', h=1e-3, duration=0 (the\n"
      "scenario's), log_rate=100, atol, rtol, wind=None, sensors='none', seed=1): a named\n"
      "scenario (scenarios()) flown as `liedyn simulate` flies it (compare::fly), measured by\n"
      "the sensors ('none', 'realistic' or a JSON file of SensorModel fields) with that seed.\n"
      "vehicle: a VehicleParams, a preset name or a parameter file. Returns the log dict.");
}

}  // namespace liedyn::python
