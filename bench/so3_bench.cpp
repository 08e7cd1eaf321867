// so3_bench — SO(3) primitives against Eigen's AngleAxis, in one run, on the
// same 1024 precomputed inputs (random axes, angles uniform in (0, pi)).
//
// After the Google Benchmark table it prints the ratios that issue #2 sets as
// targets (docs/performance.md):
//   Exp <= 0.75 EigenAngleAxisExp,  Log <= 0.6 EigenAngleAxisLog,
//   Jr <= 1.3 Exp,  JrInv <= 1.3 Exp,
// and those of issue 11:
//   Log <= 0.6 EigenAngleAxisLogFromQuaternion,  Step <= 0.6 EigenQuaternionStep
//   (also printed for StepRplus, the fused update),  Compose <= 0.9 ComposeBefore.
// Ratios of times measured in the same run are what count on a shared machine.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "liedyn/lie/so3.hpp"
#include "median_reporter.hpp"

namespace {

using liedyn::SO3d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

constexpr std::size_t kInputs = 1024;  // a power of two: index with & (kInputs - 1)
constexpr double kStepSize = 1e-3;     // h of the body update R exp(hat(w) h)

struct Inputs {
  std::vector<Vec3> w;
  std::vector<SO3d> R;
  std::vector<Mat3> M;
  std::vector<Vec3> v;
  Inputs() {
    std::mt19937 rng(2026);
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> angle(0.0, std::numbers::pi);
    for (std::size_t i = 0; i < kInputs; ++i) {
      const Vec3 axis = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      w.push_back(angle(rng) * axis);
      R.push_back(SO3d::exp(w.back()));
      M.push_back(R.back().matrix());
      v.push_back(Vec3(gauss(rng), gauss(rng), gauss(rng)));
    }
  }
};
const Inputs& inputs() {
  static const Inputs in;
  return in;
}

void BM_Exp(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(SO3d::exp(in.w[i++ & (kInputs - 1)]));
}
void BM_ExpMatrix(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(SO3d::exp(in.w[i++ & (kInputs - 1)]).matrix());
}
void BM_Log(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(in.R[i++ & (kInputs - 1)].log());
}
void BM_LogFromMatrix(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SO3d::fromMatrixUnchecked(in.M[i++ & (kInputs - 1)]).log());
  }
}
void BM_Compose(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kInputs - 1);
    benchmark::DoNotOptimize(in.R[k] * in.R[(k + 1) & (kInputs - 1)]);
  }
}
void BM_Act(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kInputs - 1);
    benchmark::DoNotOptimize(in.R[k].act(in.v[k]));
  }
}
void BM_Jr(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(SO3d::rightJacobian(in.w[i++ & (kInputs - 1)]));
}
void BM_JrInv(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SO3d::rightJacobianInverse(in.w[i++ & (kInputs - 1)]));
  }
}
void BM_ExpWithJacobian(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  Eigen::Matrix3d J;
  for (auto _ : state) {
    benchmark::DoNotOptimize(SO3d::exp(in.w[i++ & (kInputs - 1)], &J));
    benchmark::DoNotOptimize(J);
  }
}
// The body update of seed 001 eq (63), chained as an integrator does.
void BM_Step(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  SO3d R;
  for (auto _ : state) {
    R = R * SO3d::exp(kStepSize * in.w[i++ & (kInputs - 1)]);
    benchmark::DoNotOptimize(R);
  }
}
// Baselines: what a user of plain Eigen writes.
void BM_EigenAngleAxisExp(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    const Vec3& w = in.w[i++ & (kInputs - 1)];
    benchmark::DoNotOptimize(Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix());
  }
}
void BM_EigenAngleAxisLog(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::AngleAxisd aa(in.M[i++ & (kInputs - 1)]);
    benchmark::DoNotOptimize(Vec3(aa.angle() * aa.axis()));
  }
}

// From the same quaternions as BM_Log: what a user of plain Eigen writes
// for the logarithm of a quaternion (issue 11; BM_EigenAngleAxisLog starts
// from a matrix, so it also pays the matrix-to-quaternion conversion).
void BM_EigenAngleAxisLogFromQuaternion(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    const Eigen::AngleAxisd aa(in.R[i++ & (kInputs - 1)].quaternion());
    benchmark::DoNotOptimize(Vec3(aa.angle() * aa.axis()));
  }
}
// The body update with plain Eigen quaternions, chained as BM_Step, on the
// same increments h w: q <- (q Quaterniond(AngleAxisd(|v|, v/|v|))).normalized().
void BM_EigenQuaternionStep(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (auto _ : state) {
    const Vec3 v = kStepSize * in.w[i++ & (kInputs - 1)];
    const double angle = v.norm();
    q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, v / angle))).normalized();
    benchmark::DoNotOptimize(q);
  }
}
// The body update through the fused R.rplus(h w) the integrators call
// (the same rotation as R * exp(h w), without forming exp(h w)).
void BM_StepRplus(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  SO3d R;
  for (auto _ : state) {
    R = R.rplus(kStepSize * in.w[i++ & (kInputs - 1)]);
    benchmark::DoNotOptimize(R);
  }
}
// The compose of commit 81e5368 (Eigen's quaternion product, then the
// renormalisation q (3 - |q|^2)/2 of the product), kept here so that
// BM_Compose is compared with it in the same run (issue 11: <= 0.9).
void BM_ComposeBefore(benchmark::State& state) {
  const auto& in = inputs();
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ & (kInputs - 1);
    Eigen::Quaterniond p = in.R[k].quaternion() * in.R[(k + 1) & (kInputs - 1)].quaternion();
    p.coeffs() *= 1.5 - 0.5 * p.coeffs().squaredNorm();
    benchmark::DoNotOptimize(SO3d::fromQuaternionUnchecked(p));
  }
}

BENCHMARK(BM_Exp);
BENCHMARK(BM_ExpMatrix);
BENCHMARK(BM_Log);
BENCHMARK(BM_LogFromMatrix);
BENCHMARK(BM_Compose);
BENCHMARK(BM_Act);
BENCHMARK(BM_Jr);
BENCHMARK(BM_JrInv);
BENCHMARK(BM_ExpWithJacobian);
BENCHMARK(BM_Step);
BENCHMARK(BM_EigenAngleAxisExp);
BENCHMARK(BM_EigenAngleAxisLog);
BENCHMARK(BM_EigenAngleAxisLogFromQuaternion);
BENCHMARK(BM_EigenQuaternionStep);
BENCHMARK(BM_StepRplus);
BENCHMARK(BM_ComposeBefore);

using RatioReporter = liedyn::bench::MedianReporter;

void printRatio(const RatioReporter& r, const char* what, const char* base, double target) {
  const double num = r.time(what), den = r.time(base);
  if (num == 0.0 || den == 0.0) return;  // filtered out
  const double ratio = num / den;
  if (target <= 0.0) {  // no target: printed for reference
    std::printf("  %-14s / %-32s = %5.2f\n", what + 3, base + 3, ratio);
    return;
  }
  std::printf("  %-14s / %-32s = %5.2f   (target <= %.2f: %s)\n", what + 3, base + 3, ratio, target,
              ratio <= target ? "met" : "MISSED");
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nRatios of CPU times in this run (issue #2 targets):\n");
  printRatio(reporter, "BM_Exp", "BM_EigenAngleAxisExp", 0.75);
  printRatio(reporter, "BM_Log", "BM_EigenAngleAxisLog", 0.60);
  printRatio(reporter, "BM_Jr", "BM_Exp", 1.30);
  printRatio(reporter, "BM_JrInv", "BM_Exp", 1.30);
  std::printf("Issue 11 targets:\n");
  printRatio(reporter, "BM_Log", "BM_EigenAngleAxisLogFromQuaternion", 0.60);
  printRatio(reporter, "BM_Step", "BM_EigenQuaternionStep", 0.60);
  printRatio(reporter, "BM_StepRplus", "BM_EigenQuaternionStep", 0.60);
  printRatio(reporter, "BM_Compose", "BM_ComposeBefore", 0.90);
  std::printf("For a fair reading (same output type as Eigen: matrix out, matrix in):\n");
  printRatio(reporter, "BM_ExpMatrix", "BM_EigenAngleAxisExp", 0.0);
  printRatio(reporter, "BM_LogFromMatrix", "BM_EigenAngleAxisLog", 0.0);
  benchmark::Shutdown();
  return 0;
}
