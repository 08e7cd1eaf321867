// Identification estimators (docs/performance.md, "Identification"):
//  * output error, AutoDiff (Jets over the free parameters through the
//    integrator) against ceres::DynamicNumericDiffCostFunction (central
//    differences of the same residuals) on the same problem, in one run; the
//    estimates are printed (and compared to 1e-6 by the test
//    OutputError.AutoDiffMatchesCentralDifferences);
//  * equation error on 1e5 samples (ten 100 s logs at 100 Hz, one problem);
//  * output error on a 60 s log at 100 Hz.
// Flights: tests/ident/synthetic.hpp (scenarios::excitation, the sensor model).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "../tests/ident/synthetic.hpp"
#include "liedyn/ident/estimators.hpp"
#include "median_reporter.hpp"

namespace {

using namespace liedyn;
using namespace liedyn::ident;

quad::VehicleParams guess(const quad::VehicleParams& t) {
  quad::VehicleParams g = t;
  g.k2 = 1.03 * t.k2;
  g.k1 = 0.95 * t.kappa() * g.k2;
  return g;
}

const FlightData& crazyflieLog(double seconds) {
  static std::map<double, FlightData> cache;
  auto it = cache.find(seconds);
  if (it == cache.end())
    it = cache.emplace(seconds, synthetic::measuredFlight(synthetic::trueFlight(quad::presets::crazyflie2(),
                                                                                synthetic::Flight::kExcitation, seconds),
                                                          1))
             .first;
  return it->second;
}

Solution outputError(bool numeric, double seconds) {
  ProblemOptions po;
  po.free = {"k2", "kappa", "gyro_bias"};
  OutputErrorOptions oe;
  oe.numeric_diff = numeric;
  return Problem::outputError({crazyflieLog(seconds)}, guess(quad::presets::crazyflie2()), po, oe).solve();
}

Solution last_oe[2];  // [numeric]: the last AutoDiff and NumericDiff solutions

/// numeric = false: AutoDiff through the integrator; true: central differences.
void BM_OutputError(benchmark::State& state, bool numeric) {
  Solution& s = last_oe[numeric];
  for (auto _ : state) s = outputError(numeric, 5.0);
  state.counters["k2"] = s.report.find("k2")->value;
  state.counters["kappa"] = s.report.find("kappa")->value;
  state.counters["iterations"] = s.report.iterations;
}
BENCHMARK_CAPTURE(BM_OutputError, AutoDiff, false)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_OutputError, NumericDiff, true)->Unit(benchmark::kSecond)->Iterations(1);

/// compress = true: the compressed formulation (the default); false: one
/// residual block per sample, the baseline of the same run.
void BM_EquationError1e5(benchmark::State& state, bool compress) {
  static std::vector<FlightData> logs;
  const quad::VehicleParams iris = quad::presets::iris();
  if (logs.empty()) {
    const quad::FlightLog truth = synthetic::trueFlight(iris, synthetic::Flight::kExcitation, 100.0);
    for (std::uint64_t seed = 1; seed <= 10; ++seed) logs.push_back(synthetic::measuredFlight(truth, seed));
  }
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  EquationErrorOptions ee;
  ee.compress = compress;
  Solution s;
  for (auto _ : state) s = Problem::equationError(logs, guess(iris), po, ee).solve();
  state.counters["samples"] = static_cast<double>(s.report.samples);
  state.counters["solve_s"] = s.report.solve_seconds;
  state.counters["k2"] = s.report.find("k2")->value;
  state.counters["kappa"] = s.report.find("kappa")->value;
}
BENCHMARK_CAPTURE(BM_EquationError1e5, Compressed, true)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_EquationError1e5, PerSample, false)->Unit(benchmark::kSecond)->Iterations(1);

void BM_OutputError60s(benchmark::State& state) {
  Solution s;
  for (auto _ : state) s = outputError(false, 60.0);
  state.counters["samples"] = static_cast<double>(s.report.samples);
  state.counters["iterations"] = s.report.iterations;
}
BENCHMARK(BM_OutputError60s)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

// The ratio of the output error's two runs above (issue 8's target: AutoDiff
// <= 0.5x the CPU time of central differences), the medians when
// --benchmark_repetitions is given, and the largest relative difference of
// their estimates (target 1e-6; asserted by the test
// OutputError.AutoDiffMatchesCentralDifferences).
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  liedyn::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ad = reporter.time("BM_OutputError/AutoDiff");
  const double nd = reporter.time("BM_OutputError/NumericDiff");
  if (ad > 0 && nd > 0) {
    double diff = 0.0;
    const auto& ea = last_oe[0].report.estimates;
    const auto& en = last_oe[1].report.estimates;
    for (std::size_t i = 0; i < std::min(ea.size(), en.size()); ++i)
      diff = std::max(diff, std::abs(ea[i].value - en[i].value) / std::max(std::abs(en[i].value), en[i].sigma));
    std::printf("\noutput error: AutoDiff %.4f s CPU (%d iterations), central differences %.4f s CPU (%d iterations): "
                "AutoDiff / NumericDiff = %.3f (target <= 0.5); largest estimate difference %.1e relative (target "
                "1e-6)\n",
                ad, last_oe[0].report.iterations, nd, last_oe[1].report.iterations, ad / nd, diff);
  }
  benchmark::Shutdown();
  return 0;
}
