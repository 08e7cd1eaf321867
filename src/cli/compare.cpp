// src/cli/compare.cpp — `liedyn compare`: the integrator comparison
// (compare/harness.hpp), its CSV files and Markdown report (compare/report.hpp)
// and the PNG plots of scripts/plot_compare.py (docs/cli.md).
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "errors.hpp"
#include "liedyn/compare/harness.hpp"
#include "liedyn/compare/report.hpp"
#include "liedyn/integrate/method_info.hpp"

namespace liedyn::cli {
namespace {

struct CompareCliOptions {
  std::string problem = "all", integrators = "all", dts, tols, out;
  double duration = 0.0;
  long long long_steps = 100000;
  int threads = 0, repeats = 3;
  bool quiet = false, json = false, no_plots = false;
};

std::vector<std::string> splitNames(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream in(list);
  std::string s;
  while (std::getline(in, s, ',')) {
    if (!s.empty()) out.push_back(s);
  }
  return out;
}

std::vector<double> splitNumbers(const std::string& option, const std::string& list) {
  std::vector<double> out;
  for (const std::string& s : splitNames(list)) {
    const double x = parseNumber(option, s);
    if (!(x > 0.0) || !std::isfinite(x)) detail::throwInvalid(option, ": ", s, " must be positive and finite");
    out.push_back(x);
  }
  if (out.empty() && !list.empty()) detail::throwInvalid(option, ": the list '", list, "' is empty");
  return out;
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool isFile(const std::string& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

/// The interpreter for the plots: $LIEDYN_PYTHON, else the one CMake found
/// (Python3_EXECUTABLE, /usr/bin/python3 preferred); it must import matplotlib.
std::string plotInterpreter(std::string* why) {
  const char* env = std::getenv("LIEDYN_PYTHON");
  const std::string py = env != nullptr && *env != '\0' ? env : LIEDYN_PLOT_PYTHON;
  if (py.empty()) {
    *why = "no python3 was found when liedyn was configured (set LIEDYN_PYTHON)";
    return "";
  }
  if (::access(py.c_str(), X_OK) != 0) {
    *why = py + " is not an executable";
    return "";
  }
  const std::string check = shellQuote(py) + " -c 'import matplotlib' >/dev/null 2>&1";
  if (std::system(check.c_str()) != 0) {
    *why = py + " cannot import matplotlib (install python3-matplotlib: scripts/install-deps.sh)";
    return "";
  }
  return py;
}

std::string plotScript() {
  if (const char* env = std::getenv("LIEDYN_PLOT_SCRIPT"); env != nullptr && isFile(env)) return env;
  if (isFile(LIEDYN_PLOT_SCRIPT)) return LIEDYN_PLOT_SCRIPT;
  if (isFile(LIEDYN_PLOT_SCRIPT_INSTALLED)) return LIEDYN_PLOT_SCRIPT_INSTALLED;
  return "";
}

/// The PNGs plot_compare.py draws from these results (docs/cli.md).
std::vector<std::string> expectedPlots(const compare::CompareResults& res) {
  std::vector<std::string> out;
  for (const compare::ReferenceInfo& r : res.references) out.push_back("work_precision_" + r.problem + ".png");
  for (const compare::ReferenceInfo& r : res.references) {
    if (compare::problemInfo(r.problem).conservative && !res.long_runs.empty()) {
      out.push_back("energy_drift_" + r.problem + ".png");
    }
  }
  if (!res.trajectory.empty()) out.push_back("quad_trajectory.png");
  return out;
}

compare::PlotOutcome makePlots(const compare::CompareResults& res, const std::string& dir, bool disabled) {
  compare::PlotOutcome p;
  const std::vector<std::string> expected = expectedPlots(res);
  std::string why;
  const std::string py = disabled ? "" : plotInterpreter(&why);
  if (disabled) why = "--no-plots";
  const std::string script = plotScript();
  if (!py.empty() && script.empty()) why = "scripts/plot_compare.py was not found";
  if (py.empty() || script.empty()) {
    p.skipped = expected;
    p.reason = why;
    return p;
  }
  p.interpreter = py;
  // the script prints the name of every file it wrote, one a line
  const std::string cmd = shellQuote(py) + " " + shellQuote(script) + " compare " + shellQuote(dir) + " 2>&1";
  std::string output;
  if (FILE* pipe = ::popen(cmd.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, pipe) != nullptr) output += buf;
    const int status = ::pclose(pipe);
    if (status != 0) why = "plot_compare.py failed: " + output;
  } else {
    why = "cannot run " + py;
  }
  std::vector<std::string> wrote;
  std::stringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("wrote ", 0) == 0) wrote.push_back(std::filesystem::path(line.substr(6)).filename().string());
  }
  for (const std::string& e : expected) {
    bool made = false;
    for (const std::string& w : wrote) made |= (w == e);
    (made && isFile((std::filesystem::path(dir) / e).string()) ? p.made : p.skipped).push_back(e);
  }
  if (!p.skipped.empty()) p.reason = why.empty() ? "the script did not write them" : why;
  return p;
}

void run(const CompareCliOptions& o) {
  compare::CompareOptions c;
  if (o.problem != "all") c.problems = splitNames(o.problem);
  if (o.integrators != "all") c.integrators = splitNames(o.integrators);
  c.steps = splitNumbers("--dts", o.dts);
  c.tolerances = splitNumbers("--tols", o.tols);
  c.duration = o.duration;
  c.long_steps = o.long_steps;
  c.threads = o.threads;
  c.repeats = o.repeats;
  c.validate();                           // names, numbers: before any work
  compare::prepareOutputDirectory(o.out);  // and the directory

  const bool progress = !o.quiet && ::isatty(STDERR_FILENO) == 1;
  if (progress) {
    c.progress = [](std::size_t done, std::size_t total) {
      std::fprintf(stderr, "\rliedyn compare: %zu/%zu runs", done, total);
      if (done == total) std::fprintf(stderr, "\n");
      std::fflush(stderr);
    };
  }
  const compare::CompareResults res = compare::runComparison(c);
  std::vector<std::string> files = compare::writeCsvFiles(res, o.out);
  const compare::PlotOutcome plots = makePlots(res, o.out, o.no_plots);
  const std::string report = compare::writeMarkdownReport(res, plots, o.out);
  files.push_back(report);

  if (o.json) {
    nlohmann::json recs = nlohmann::json::array();
    for (const compare::Recommendation& r : res.recommendations) {
      recs.push_back({{"problem", r.problem}, {"method", r.method}, {"reason", r.reason}});
    }
    nlohmann::json j = {{"out", o.out},           {"report", report},          {"files", files},
                        {"plots", plots.made},    {"skipped_plots", plots.skipped},
                        {"skip_reason", plots.reason}, {"recommendations", recs}, {"seconds", res.total_seconds},
                        {"threads", res.machine.threads}};
    std::cout << j.dump(2) << '\n';
    return;
  }
  std::cout << compare::summaryTable(res) << "\nreport: " << report << '\n';
  for (const std::string& f : plots.made) std::cout << "plot: " << (std::filesystem::path(o.out) / f).string() << '\n';
  if (!plots.skipped.empty()) {
    std::cout << "skipped plots (" << plots.reason << "):";
    for (const std::string& f : plots.skipped) std::cout << ' ' << f;
    std::cout << '\n';
  }
  std::printf("%zu runs in %.1f s on %d threads\n", res.runs.size() + res.long_runs.size(), res.total_seconds,
              res.machine.threads);
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto o = std::make_shared<CompareCliOptions>();
  CLI::App* sub = app.add_subcommand("compare", "Compare the integrators: work-precision and long-time behaviour");
  sub->add_option("--problem", o->problem, "free-rigid-body, heavy-top, dzhanibekov, quadcopter, a comma list, or all")
      ->capture_default_str();
  sub->add_option("--integrators", o->integrators, "Comma list of integrators (liedyn list integrators), or all")
      ->capture_default_str();
  sub->add_option("--dts", o->dts, "Comma list of steps [s] for the fixed-step methods (default: each problem's)");
  sub->add_option("--tols", o->tols, "Comma list of tolerances for the adaptive methods (default 1e-4,...,1e-12)");
  sub->add_option("--duration", o->duration, "Final time T [s] (default: each problem's)");
  sub->add_option("--long-steps", o->long_steps, "Steps of each long run (0: none)")->capture_default_str();
  sub->add_option("--threads", o->threads, "Parallel runs (0: all cores)")->capture_default_str();
  sub->add_option("--repeats", o->repeats, "Timed repeats per run (the median is reported)")->capture_default_str();
  sub->add_option("--out", o->out, "Output directory (created if missing)")->required();
  sub->add_flag("--quiet", o->quiet, "No progress line");
  sub->add_flag("--json", o->json, "Print the summary as JSON");
  sub->add_flag("--no-plots", o->no_plots, "Write CSV and Markdown only");
  sub->callback([o] { guarded("compare", [&] { run(*o); }); });
}

}  // namespace liedyn::cli
