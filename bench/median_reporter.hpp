// bench/median_reporter.hpp — a Google Benchmark console reporter that also
// remembers each benchmark's CPU time (the median when repetitions are asked
// for), so a binary can print ratios of times measured in the same run.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

namespace liedyn::bench {

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      // the name with its arguments (BM_Ensemble1000/2), without /real_time
      const std::string name = run.run_name.args.empty()
                                   ? run.run_name.function_name
                                   : run.run_name.function_name + "/" + run.run_name.args;
      if (run.run_type == Run::RT_Iteration && has_median_.count(name) != 0) continue;
      if (run.run_type == Run::RT_Aggregate) has_median_[name] = true;
      times_[name] = run.GetAdjustedCPUTime();
      real_times_[name] = run.GetAdjustedRealTime();
      counters_[name] = run.counters;
    }
  }
  /// CPU time in the benchmark's unit; 0 if the benchmark did not run.
  double time(const std::string& name) const {
    const auto it = times_.find(name);
    return it == times_.end() ? 0.0 : it->second;
  }
  const std::map<std::string, double>& times() const { return times_; }
  /// Wall-clock time in the benchmark's unit (for multithreaded runs); 0 if absent.
  double realTime(const std::string& name) const {
    const auto it = real_times_.find(name);
    return it == real_times_.end() ? 0.0 : it->second;
  }
  /// A user counter of the run whose time() is reported; 0 if absent.
  double counter(const std::string& name, const std::string& counter) const {
    const auto it = counters_.find(name);
    if (it == counters_.end()) return 0.0;
    const auto c = it->second.find(counter);
    return c == it->second.end() ? 0.0 : c->second.value;
  }

 private:
  std::map<std::string, double> times_, real_times_;
  std::map<std::string, benchmark::UserCounters> counters_;
  std::map<std::string, bool> has_median_;
};

}  // namespace liedyn::bench
