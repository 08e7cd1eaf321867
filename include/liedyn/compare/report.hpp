// liedyn/compare/report.hpp — the files of `liedyn compare`: CSV tables and
// a Markdown report in one directory, each written atomically (a temporary
// file beside it, renamed), so a reader never sees a partial file.
//
// Files (columns: docs/cli.md, "compare"):
//   work_precision.csv   one row per run (problem, method, h or tol, error, counters, time)
//   slopes.csv           measured order per problem and method
//   references.csv       the reference solutions and their cross-check
//   long_time.csv        one row per long run (max energy / Casimir error, group distance, slope)
//   long_time_series.csv the long runs' samples (energy drift plot)
//   quad_trajectory.csv  the quadcopter's trajectory and attitude error per method
//   report.md            machine, commit, compiler, tables, recommendations, plots
#pragma once

#include <string>
#include <vector>

#include "liedyn/compare/harness.hpp"

namespace liedyn::compare {

/// Creates dir if it does not exist (its parent must) and checks that it is
/// a writable directory, before any work: InvalidArgument naming the path
/// and the reason otherwise.
void prepareOutputDirectory(const std::string& dir);

/// Writes the CSV files into dir; returns their paths.
std::vector<std::string> writeCsvFiles(const CompareResults& results, const std::string& dir);

/// What became of the plots (the CLI runs scripts/plot_compare.py).
struct PlotOutcome {
  std::vector<std::string> made;     ///< PNG file names in dir
  std::vector<std::string> skipped;  ///< plot names not made
  std::string reason;                ///< why they were skipped (empty if none were)
  std::string interpreter;           ///< the python3 used, if any
};

/// The Markdown report's text.
std::string markdownReport(const CompareResults& results, const PlotOutcome& plots);
/// Writes report.md into dir; returns its path.
std::string writeMarkdownReport(const CompareResults& results, const PlotOutcome& plots, const std::string& dir);

/// The summary table printed by the CLI: per problem, the recommended
/// method and its reason, then per method its best error and time.
std::string summaryTable(const CompareResults& results);

}  // namespace liedyn::compare
