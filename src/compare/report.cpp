// The files of `liedyn compare` (compare/report.hpp).
#include "liedyn/compare/report.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/method_info.hpp"
#include "liedyn/quad/detail/atomic_file.hpp"

namespace liedyn::compare {

namespace fs = std::filesystem;

namespace {

std::string num(double x) {
  if (std::isnan(x)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}
// short form for Markdown
std::string sci(double x) {
  if (std::isnan(x)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2e", x);
  return buf;
}
std::string fixed(double x, int digits) {
  if (std::isnan(x)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}
// CSV field: quoted when it holds a comma, a quote or a line break
std::string field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}
std::string path(const std::string& dir, const char* name) { return (fs::path(dir) / name).string(); }

void write(const std::string& file, const std::string& text, std::vector<std::string>& written) {
  quad::internal::writeFileAtomically("liedyn compare", file, text);
  written.push_back(file);
}

// The fastest successful run with error <= kTargetError, or null.
const RunResult* fastestToTarget(const std::vector<RunResult>& runs, const std::string& problem,
                                 const std::string& method) {
  const RunResult* best = nullptr;
  for (const RunResult& r : runs) {
    if (r.problem != problem || r.method != method || r.status != "success" || !(r.error <= kTargetError)) continue;
    if (best == nullptr || r.wall_seconds < best->wall_seconds) best = &r;
  }
  return best;
}
const RunResult* mostAccurate(const std::vector<RunResult>& runs, const std::string& problem,
                              const std::string& method) {
  const RunResult* best = nullptr;
  for (const RunResult& r : runs) {
    if (r.problem != problem || r.method != method || r.status != "success") continue;
    if (best == nullptr || r.error < best->error) best = &r;
  }
  return best;
}
std::string failures(const std::vector<RunResult>& runs, const std::string& problem, const std::string& method) {
  std::string why;
  for (const RunResult& r : runs) {
    if (r.problem == problem && r.method == method && r.status != "success") {
      why = r.status + (r.message.empty() ? "" : ": " + r.message);
      break;
    }
  }
  return why;
}

}  // namespace

void prepareOutputDirectory(const std::string& dir) {
  if (dir.empty()) detail::throwInvalid("output directory: the path is empty");
  std::error_code ec;
  const fs::path p(dir);
  if (!fs::exists(p, ec)) {
    const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
    if (!fs::is_directory(parent, ec)) {
      detail::throwInvalid("output directory '", dir, "': its parent '", parent.string(), "' is not a directory");
    }
    if (!fs::create_directory(p, ec)) {
      detail::throwInvalid("output directory '", dir, "': cannot create it: ", ec.message());
    }
  }
  if (!fs::is_directory(p, ec)) detail::throwInvalid("output directory '", dir, "': exists and is not a directory");
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    detail::throwInvalid("output directory '", dir, "': not writable");
  }
}

std::vector<std::string> writeCsvFiles(const CompareResults& res, const std::string& dir) {
  std::vector<std::string> written;
  std::ostringstream wp;
  wp << "problem,method,kind,order,adaptive,step,tolerance,status,error,steps,rejected,rhs_evaluations,exps,"
        "wall_seconds,energy_error,casimir_error,group_error,message\n";
  for (const RunResult& r : res.runs) {
    wp << r.problem << ',' << r.method << ',' << field(r.kind) << ',' << r.order << ',' << (r.adaptive ? 1 : 0) << ','
       << num(r.step) << ',' << num(r.tolerance) << ',' << field(r.status) << ',' << num(r.error) << ',' << r.steps
       << ',' << r.rejected << ',' << r.rhs_evaluations << ',' << r.exps << ',' << num(r.wall_seconds) << ','
       << num(r.energy_error) << ',' << num(r.casimir_error) << ',' << num(r.group_error) << ','
       << field(r.message) << '\n';
  }
  write(path(dir, "work_precision.csv"), wp.str(), written);

  std::ostringstream sl;
  sl << "problem,method,order,adaptive,measured_slope,points\n";
  for (const SlopeResult& s : res.slopes) {
    sl << s.problem << ',' << s.method << ',' << s.order << ',' << (s.adaptive ? 1 : 0) << ',' << num(s.slope) << ','
       << s.points << '\n';
  }
  write(path(dir, "slopes.csv"), sl.str(), written);

  std::ostringstream rf;
  rf << "problem,final_time,method_a,step_a,method_b,step_b,agreement\n";
  for (const ReferenceInfo& r : res.references) {
    rf << r.problem << ',' << num(r.final_time) << ',' << r.method_a << ',' << num(r.step_a) << ',' << r.method_b
       << ',' << num(r.step_b) << ',' << num(r.agreement) << '\n';
  }
  write(path(dir, "references.csv"), rf.str(), written);

  if (!res.long_runs.empty()) {
    std::ostringstream lt, ls;
    lt << "problem,method,step,tolerance,steps,status,final_time,max_energy_error,final_energy_error,"
          "max_casimir_error,final_group_error,energy_slope,wall_seconds,message\n";
    ls << "problem,method,t,energy_error,casimir_error,group_error\n";
    for (const LongRunResult& r : res.long_runs) {
      lt << r.problem << ',' << r.method << ',' << num(r.step) << ',' << num(r.tolerance) << ',' << r.steps << ','
         << field(r.status) << ',' << num(r.final_time) << ',' << num(r.max_energy_error) << ','
         << num(r.final_energy_error) << ',' << num(r.max_casimir_error) << ',' << num(r.final_group_error) << ','
         << num(r.energy_slope) << ',' << num(r.wall_seconds) << ',' << field(r.message) << '\n';
      for (const LongRunSample& s : r.samples) {
        ls << r.problem << ',' << r.method << ',' << num(s.t) << ',' << num(s.energy_error) << ','
           << num(s.casimir_error) << ',' << num(s.group_error) << '\n';
      }
    }
    write(path(dir, "long_time.csv"), lt.str(), written);
    write(path(dir, "long_time_series.csv"), ls.str(), written);
  }

  if (!res.trajectory.empty()) {
    std::ostringstream tr;
    tr << "method,step,t,x,y,z,x_ref,y_ref,z_ref,attitude_error,position_error\n";
    for (const TrajectoryRow& r : res.trajectory) {
      tr << r.method << ',' << num(r.step) << ',' << num(r.t) << ',' << num(r.x) << ',' << num(r.y) << ',' << num(r.z)
         << ',' << num(r.x_ref) << ',' << num(r.y_ref) << ',' << num(r.z_ref) << ',' << num(r.attitude_error) << ','
         << num(r.position_error) << '\n';
    }
    write(path(dir, "quad_trajectory.csv"), tr.str(), written);
  }
  return written;
}

std::string summaryTable(const CompareResults& res) {
  std::ostringstream o;
  o << "| problem | recommended | why |\n|---|---|---|\n";
  for (const Recommendation& r : res.recommendations) {
    o << "| " << r.problem << " | " << (r.method.empty() ? "–" : r.method) << " | " << r.reason << " |\n";
  }
  return o.str();
}

std::string markdownReport(const CompareResults& res, const PlotOutcome& plots) {
  std::ostringstream o;
  const MachineInfo& m = res.machine;
  o << "# Integrator comparison\n\n";
  o << "Made by `liedyn compare` (docs/cli.md) in " << fixed(res.total_seconds, 1) << " s.\n\n";
  o << "| | |\n|---|---|\n";
  o << "| machine | " << m.cpu << ", " << m.cores << " hardware threads |\n";
  o << "| threads used | " << m.threads << " (results do not depend on it; wall times do) |\n";
  o << "| commit | " << m.commit << " |\n";
  o << "| compiler | " << m.compiler << " |\n";
  o << "| build | " << m.build_type << ", flags `" << m.flags << "` |\n";
  o << "| timed repeats | " << res.options.repeats << " per run (median) |\n";
  o << "| long runs | " << res.options.long_steps << " steps |\n\n";

  o << "## Recommendations\n\n" << summaryTable(res) << '\n';

  o << "## References\n\nThe error of every run is its distance at T from RKMK-DP5 at a small step "
       "(rotation angle + |s - s_ref| + |x - x_ref|); CF4 at a quarter of that step cross-checks it.\n\n";
  o << "| problem | T [s] | reference | cross-check | agreement |\n|---|---|---|---|---|\n";
  for (const ReferenceInfo& r : res.references) {
    o << "| " << r.problem << " | " << r.final_time << " | " << r.method_a << ", h = " << r.step_a << " | "
      << r.method_b << ", h = " << r.step_b << " | " << sci(r.agreement) << " |\n";
  }
  o << '\n';

  std::vector<std::string> problems;
  for (const ReferenceInfo& r : res.references) problems.push_back(r.problem);
  for (const std::string& p : problems) {
    o << "## " << p << "\n\n" << problemInfo(p).description << ".\n\n";
    o << "Work–precision: the measured order is the log–log slope of the error against h (against the "
         "tolerance for adaptive methods) over the runs with error in ["
      << sci(kSlopeErrorFloor) << " or 10x the reference agreement, " << sci(kSlopeErrorCeiling) << "].\n\n";
    o << "| method | kind | order | measured | smallest error | its time [ms] | time to " << sci(kTargetError)
      << " [ms] | evaluations there | note |\n|---|---|---|---|---|---|---|---|---|\n";
    for (const SlopeResult& s : res.slopes) {
      if (s.problem != p) continue;
      const MethodInfo& mi = methodInfo(s.method);
      const RunResult* acc = mostAccurate(res.runs, p, s.method);
      const RunResult* fast = fastestToTarget(res.runs, p, s.method);
      o << "| " << s.method << " | " << toString(mi.kind) << (mi.adaptive ? ", adaptive" : "") << " | " << s.order
        << " | " << (std::isnan(s.slope) ? std::string("–") : fixed(s.slope, 2) + (s.adaptive ? " (tol)" : ""))
        << " | " << (acc ? sci(acc->error) : "–") << " | " << (acc ? fixed(acc->wall_seconds * 1e3, 3) : "–")
        << " | " << (fast ? fixed(fast->wall_seconds * 1e3, 3) : "–") << " | "
        << (fast ? std::to_string(fast->rhs_evaluations) : "–") << " | " << failures(res.runs, p, s.method)
        << " |\n";
    }
    o << '\n';
    bool any_long = false;
    for (const LongRunResult& r : res.long_runs) any_long |= r.problem == p;
    if (any_long) {
      o << "Long time (" << res.options.long_steps << " steps; adaptive methods at tol " << sci(kLongRunTolerance)
        << " over the same span): relative energy and Casimir errors, distance from the group "
           "(| |q| - 1 |, or |R^T R - I| for the rotation-matrix baseline), slope of log|dE| against log t "
           "over the second half (0: bounded, 1: linear drift; – when the error stays below "
        << sci(kEnergySlopeFloor) << ", rounding).\n\n";
      o << "| method | h | reached t | max energy error | energy slope | max Casimir error | group distance | "
           "time [s] | status |\n|---|---|---|---|---|---|---|---|---|\n";
      for (const LongRunResult& r : res.long_runs) {
        if (r.problem != p) continue;
        o << "| " << r.method << " | " << (r.tolerance > 0 ? "tol " + sci(r.tolerance) : sci(r.step)) << " | "
          << fixed(r.final_time, 1) << " | " << sci(r.max_energy_error) << " | " << fixed(r.energy_slope, 2)
          << " | " << sci(r.max_casimir_error) << " | " << sci(r.final_group_error) << " | "
          << fixed(r.wall_seconds, 3) << " | " << r.status << " |\n";
      }
      o << '\n';
    }
  }

  o << "## Plots\n\n";
  if (!plots.interpreter.empty()) o << "Drawn by `scripts/plot_compare.py` with `" << plots.interpreter << "`.\n\n";
  for (const std::string& f : plots.made) o << "![" << f << "](" << f << ")\n\n";
  if (!plots.skipped.empty()) {
    o << "Skipped: ";
    for (std::size_t i = 0; i < plots.skipped.size(); ++i) o << (i ? ", " : "") << plots.skipped[i];
    o << " (" << plots.reason << ").\n\n";
  }
  o << "## Files\n\nwork_precision.csv, slopes.csv, references.csv"
    << (res.long_runs.empty() ? "" : ", long_time.csv, long_time_series.csv")
    << (res.trajectory.empty() ? "" : ", quad_trajectory.csv") << " (columns: docs/cli.md).\n";
  return o.str();
}

std::string writeMarkdownReport(const CompareResults& res, const PlotOutcome& plots, const std::string& dir) {
  std::vector<std::string> written;
  write(path(dir, "report.md"), markdownReport(res, plots), written);
  return written.front();
}

}  // namespace liedyn::compare
