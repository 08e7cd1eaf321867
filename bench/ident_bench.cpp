// ident_bench — reading logs (docs/identification.md, "Reading logs").
//
// Reads a 10^6-row CSV shaped like the NanoBench Crazyflie log (Unix time,
// position, scalar-last quaternion, velocity, gyro in rad/s, accelerometer
// in g, four PWM commands, battery voltage, plus 6 columns the map does not
// read) through a column map into a FlightData; the target is "well under
// 2 s" (issue 8). The file (~250 MB) is written once to the system's
// temporary directory and reused. Also: the bare column reader on the same
// file, and the ULog sample (4 MB) parsed from memory.
//
// Peak memory: run one benchmark under /usr/bin/time -v, e.g.
//   /usr/bin/time -v build/ci/bench/ident_bench --benchmark_filter=CsvLog
// ("Maximum resident set size"); it is proportional to the rows kept (the
// reader streams the file in 1 MiB chunks).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "liedyn/ident/column_map.hpp"
#include "liedyn/ident/csv_table.hpp"
#include "liedyn/ident/ulog.hpp"

namespace {

namespace ident = liedyn::ident;

constexpr std::size_t kRows = 1000000;  // issue 8: "reading 10^6 rows"
constexpr double kRateHz = 100.0;       // the NanoBench log's rate
constexpr double kUnixStart = 1772425411.083950758;  // its first time stamp

const char* const kMap = R"({
  "time": {"column": "t", "unit": "unix_s"},
  "position": {"columns": ["px", "py", "pz"], "unit": "m"},
  "velocity": {"columns": ["vx", "vy", "vz"], "unit": "m/s"},
  "attitude": {"quaternion": ["qx", "qy", "qz", "qw"], "order": "xyzw"},
  "body_rate": {"columns": ["gx", "gy", "gz"], "unit": "rad/s"},
  "specific_force": {"columns": ["ax", "ay", "az"], "unit": "g"},
  "command": {"columns": ["m1", "m2", "m3", "m4"], "unit": "pwm16"},
  "rotors": {"order": [3, 0, 1, 2]},
  "battery_voltage": {"column": "vbat", "unit": "V"}
})";

std::string benchFile() {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / "liedyn_ident_bench_1e6.csv";
  if (std::filesystem::exists(p)) return p.string();
  const std::string tmp = p.string() + ".part";
  {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (f == nullptr) throw std::runtime_error("ident_bench: cannot write " + tmp);
    std::fputs("t,px,py,pz,qx,qy,qz,qw,vx,vy,vz,gx,gy,gz,ax,ay,az,m1,m2,m3,m4,vbat,u1,u2,u3,u4,u5,u6\n", f);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (std::size_t i = 0; i < kRows; ++i) {
      const double t = kUnixStart + static_cast<double>(i) / kRateHz;
      // A tilted unit quaternion (x, y, z small, w from the norm).
      const double qx = 0.01 * u(rng), qy = 0.01 * u(rng), qz = 0.2 * u(rng);
      const double qw = std::sqrt(1.0 - qx * qx - qy * qy - qz * qz);
      std::fprintf(f, "%.9f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,"
                      "%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n",
                   t, u(rng), u(rng), 1.0 + u(rng), qx, qy, qz, qw, u(rng), u(rng), u(rng), u(rng), u(rng),
                   u(rng), 0.01 * u(rng), 0.01 * u(rng), 1.0 + 0.01 * u(rng), 40000 + 1000 * u(rng),
                   40000 + 1000 * u(rng), 40000 + 1000 * u(rng), 40000 + 1000 * u(rng), 3.9 + 0.1 * u(rng),
                   u(rng), u(rng), u(rng), u(rng), u(rng), u(rng));
    }
    if (std::fclose(f) != 0) throw std::runtime_error("ident_bench: cannot close " + tmp);
  }
  std::filesystem::rename(tmp, p);
  return p.string();
}

void BM_CsvLogThroughColumnMap(benchmark::State& state) {
  const std::string path = benchFile();
  const ident::ColumnMap map = ident::ColumnMap::fromJson(kMap, "bench map");
  std::size_t rows = 0;
  for (auto _ : state) {
    const ident::FlightData d = ident::readCsvLogFile(path, map);
    rows = d.size();
    benchmark::DoNotOptimize(d.t.data());
  }
  if (rows != kRows) state.SkipWithError("wrong row count");
  state.counters["rows"] = static_cast<double>(rows);
  state.counters["rows_per_s"] =
      benchmark::Counter(static_cast<double>(rows) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CsvLogThroughColumnMap)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_CsvColumnsOnly(benchmark::State& state) {
  const std::string path = benchFile();
  ident::CsvReadSpec spec;
  spec.columns = ident::ColumnMap::fromJson(kMap, "bench map").columns();
  for (auto _ : state) {
    std::ifstream in(path, std::ios::binary);
    const ident::CsvColumns c = ident::readCsvColumns(in, path, spec);
    benchmark::DoNotOptimize(c.columns.data());
  }
}
BENCHMARK(BM_CsvColumnsOnly)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ULogSample(benchmark::State& state) {
  const std::string path = LIEDYN_SHARED_DATA_DIR "/px4-ulog-sample/sample.ulg";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("no shared data");
    return;
  }
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (auto _ : state) {
    const ident::ULog log = ident::ULog::parse(bytes, path);
    benchmark::DoNotOptimize(log.subscriptions().data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes.size()) * state.iterations());
}
BENCHMARK(BM_ULogSample)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
