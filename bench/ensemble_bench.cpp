// ensemble_bench — 1000 Monte Carlo quadcopter flights (liedyn/quad/ensemble.hpp)
// on 1 thread and on every core, wall-clock time (UseRealTime: the CPU time
// of the calling thread says nothing about a parallel run).
//
//   BM_Ensemble1000/threads:N   1000 flights of the Hummingbird under the
//                               geometric controller on the 1 m circle, RKMK4,
//                               h = 2e-3, T = 1 s, a log row every 0.1 s;
//                               dispersions: position 0.1 m, velocity
//                               0.05 m/s, rates 0.1 rad/s, mass 5 % per axis
//
// After the table it prints the speed-up time(1 thread) / time(N threads) and,
// for N = 2, the issue-11 target (>= 1.8 on 2 cores). On a shared machine the
// speed-up is bounded by the cores the others leave free: read it with the
// load average it printed beside it.
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/ensemble.hpp"
#include "liedyn/quad/params.hpp"
#include "liedyn/quad/scenarios.hpp"
#include "median_reporter.hpp"

namespace {

using namespace liedyn;

// CPU time of the whole process (every thread), in ms: with the wall time it
// tells a parallel overhead (more work on 2 threads than on 1) from a
// machine whose other core is busy (same work, no shorter wall time).
double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * (static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec));
}

constexpr std::size_t kFlights = 1000;

void BM_Ensemble1000(benchmark::State& state) {
  const quad::VehicleParams p = quad::presets::hummingbird();
  const State<SO3xR3d, 6> y0{SO3xR3d(SO3d(), Eigen::Vector3d(1, 0, 1)), Eigen::Matrix<double, 6, 1>::Zero()};
  const quad::Dispersion d{.position_sigma = 0.1, .velocity_sigma = 0.05, .rate_sigma = 0.1,
                           .mass_rel_sigma = 0.05};
  const quad::Trajectory circle = quad::scenarios::circle(Eigen::Vector3d(0, 0, 1), 1.0, 0.5);
  const EnsembleOptions options{.threads = static_cast<int>(state.range(0)), .seed = 2026};
  double checksum = 0;
  const double cpu0 = processCpuMs();
  for (auto _ : state) {
    const auto logs = quad::simulateEnsemble<Rkmk4>(
        kFlights, p, y0, d, [](const quad::VehicleParams& nominal) { return quad::GeometricController(nominal); },
        circle, 1.0, 2e-3, 0.1, options);
    checksum = logs.back().rows.back().s_E.x();
    benchmark::DoNotOptimize(checksum);
  }
  state.counters["process_cpu_ms"] = (processCpuMs() - cpu0) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations() * static_cast<long long>(kFlights));
  state.counters["threads"] = static_cast<double>(ensembleThreads(options));
}
BENCHMARK(BM_Ensemble1000)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  liedyn::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  // keys as the console prints them: the name before "/real_time", without "_median"
  const double t1 = reporter.realTime("BM_Ensemble1000/1"), t2 = reporter.realTime("BM_Ensemble1000/2");
  const double c1 = reporter.counter("BM_Ensemble1000/1", "process_cpu_ms");
  const double c2 = reporter.counter("BM_Ensemble1000/2", "process_cpu_ms");
  if (t1 > 0 && t2 > 0) {
    const double s = t1 / t2;
    std::printf("\n1000 flights: %.0f ms on 1 thread, %.0f ms on 2; speed-up %.2f   (target >= 1.80: %s)\n",
                t1, t2, s, s >= 1.8 ? "met" : "MISSED");
    std::printf("process CPU time (all threads) %.0f ms on 1 thread, %.0f ms on 2: parallel work overhead %.2f;\n"
                "CPU / (2 x wall) on 2 threads %.2f (1.00: both cores were ours, 0.50: one was)\n",
                c1, c2, c2 / c1, c2 / (2.0 * t2));
    std::printf("hardware threads %u, load average at the end %.2f %.2f %.2f\n",
                std::thread::hardware_concurrency(), load[0], load[1], load[2]);
  }
  benchmark::Shutdown();
  return 0;
}
