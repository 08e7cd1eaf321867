// design_bench — designing seed 001's 2 m square (Hummingbird, corners as
// waypoints, the hand-designed pattern's duration) on 50 knot intervals by
// direct multiple shooting (liedyn/design/design.hpp), RKMK4 at h = 0.05 (one solve each),
// with the defect Jacobians by AutoDiff (ceres::Jet through the integrator)
// and by ceres::NumericDiffCostFunction (CENTRAL), in one run. Issue 13's
// target: AutoDiff <= 0.5x the time of central differences. Prints the
// ratio, the iterations and the open-loop miss of each after the table, and
// the largest difference of their knot speeds (the same solution?).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "liedyn/design/design.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "median_reporter.hpp"

namespace {

using namespace liedyn;

constexpr int kIntervals = 50;    // issue 13: "the 2 m square on 50 knots"
constexpr double kStep = 0.05;    // RKMK4's step inside each interval [s] (the tests' design step)
constexpr double kSide = 2.0;     // the square's side [m]

design::DesignProblem square() {
  design::DesignProblem p;
  p.vehicle = quad::presets::hummingbird();
  p.duration = quad::squarePattern(p.vehicle, kSide).duration();
  p.target.position = Eigen::Vector3d::Zero();
  p.target.velocity = Eigen::Vector3d::Zero();
  p.target.attitude = SO3d();
  p.target.angular_velocity = Eigen::Vector3d::Zero();
  const Eigen::Vector3d corners[3] = {{kSide, 0, 0}, {kSide, kSide, 0}, {0, kSide, 0}};
  for (int i = 0; i < 3; ++i) {
    design::Waypoint w;
    w.time = (i + 1) * p.duration / 4;
    w.target.position = corners[i];
    p.waypoints.push_back(w);
  }
  return p;
}

design::DesignReport last[2];

void designSquare(benchmark::State& state, bool numeric) {
  const design::DesignProblem p = square();
  design::DesignOptions o;
  o.intervals = kIntervals;
  o.step = kStep;
  o.numeric_diff = numeric;
  for (auto _ : state) {
    last[numeric] = design::designSchedule(p, o);
    benchmark::DoNotOptimize(last[numeric].effort);
  }
  state.counters["iterations"] = last[numeric].iterations;
  state.counters["miss_m"] = last[numeric].position_miss;
}
void BM_DesignSquareAutoDiff(benchmark::State& state) { designSquare(state, false); }
void BM_DesignSquareNumericDiff(benchmark::State& state) { designSquare(state, true); }
BENCHMARK(BM_DesignSquareAutoDiff)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_DesignSquareNumericDiff)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  liedyn::bench::MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const double ad = reporter.time("BM_DesignSquareAutoDiff");
  const double nd = reporter.time("BM_DesignSquareNumericDiff");
  if (ad > 0 && nd > 0) {
    std::printf("\nAutoDiff %.1f ms (%d iterations, miss %.2e m), central differences %.1f ms (%d iterations, miss "
                "%.2e m): AutoDiff / NumericDiff = %.3f (target <= 0.5)\n",
                ad, last[0].iterations, last[0].position_miss, nd, last[1].iterations, last[1].position_miss,
                ad / nd);
    double dw = 0.0;  // the largest knot-speed difference of the two solutions [rad/s]
    const auto& a = last[0].schedule.speeds;
    const auto& b = last[1].schedule.speeds;
    for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) dw = std::max(dw, (a[k] - b[k]).cwiseAbs().maxCoeff());
    std::printf("largest knot-speed difference of the two solutions: %.2e rad/s (%zu and %zu knots)\n", dw, a.size(),
                b.size());
  }
  benchmark::Shutdown();
  return 0;
}
