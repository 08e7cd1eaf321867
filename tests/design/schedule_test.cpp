// Rotor-speed schedule files (liedyn/design/schedule.hpp): the strict
// loader's errors by key, the exact round trip, the atomic writer, and
// simulateSchedule against the simulator's own flySchedule: the same
// hand-designed pattern flown both ways ends in the same state, and every
// integrator of the registry honours the knots as breakpoints.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "liedyn/core/error.hpp"
#include "liedyn/design/schedule.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/simulator.hpp"

namespace liedyn::design {
namespace {

const char* const kValid = R"({
  "format": "liedyn-rotor-schedule",
  "version": 1,
  "vehicle": "AscTec Hummingbird",
  "interpolation": "linear",
  "units": "rad/s",
  "knots": [0, 0.5, 1.0],
  "rotor_speeds": [[-441, 441, -441, 441], [-450, 440, -450, 440], [-441, 441, -441, 441]]
})";

void expectLoadError(const std::string& text, const std::string& needle) {
  try {
    scheduleFromJson(text, "test.json");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("test.json: ", 0), 0u) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << "expected '" << needle << "' in: " << what;
  }
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(ScheduleFile, ValidFileLoads) {
  const RotorSchedule s = scheduleFromJson(kValid);
  EXPECT_EQ(s.vehicle, "AscTec Hummingbird");
  EXPECT_EQ(s.interpolation, Interpolation::kLinear);
  ASSERT_EQ(s.knots.size(), 3u);
  EXPECT_EQ(s.speeds[1](0), -450.0);
  // linear between knots, held outside
  EXPECT_DOUBLE_EQ(s.rotorSpeeds(0.25)(0), -445.5);
  EXPECT_EQ(s.rotorSpeeds(-1.0), s.speeds.front());
  EXPECT_EQ(s.rotorSpeeds(5.0), s.speeds.back());
}

TEST(ScheduleFile, LoaderNamesTheKey) {
  expectLoadError("[1, 2]", "top level must be a JSON object");
  expectLoadError("{", "malformed JSON");
  expectLoadError(replaced(kValid, "\"units\"", "\"unit\""), "unknown key 'unit'");
  expectLoadError(replaced(kValid, "\"version\": 1", "\"version\": 2"), "key 'version' must be 1");
  expectLoadError(replaced(kValid, "liedyn-rotor-schedule", "other"), "key 'format'");
  expectLoadError(replaced(kValid, "\"linear\"", "\"cubic\""), "key 'interpolation'");
  expectLoadError(replaced(kValid, "\"rad/s\"", "\"rpm\""), "key 'units' must be \"rad/s\"");
  expectLoadError(replaced(kValid, "[0, 0.5, 1.0]", "[0, 0.5, \"1\"]"), "key 'knots[2]' must be a number");
  expectLoadError(replaced(kValid, "[0, 0.5, 1.0]", "[0, 1.0, 0.5]"), "knots must increase");
  expectLoadError(replaced(kValid, "[0, 0.5, 1.0]", "[0.1, 0.5, 1.0]"), "knots[0] = 0.1 must be 0");
  expectLoadError(replaced(kValid, "[0, 0.5, 1.0]", "[0, 0.5]"), "2 knots but 3 rows");
  expectLoadError(replaced(kValid, "[-450, 440, -450, 440]", "[-450, 440, true, 440]"),
                  "key 'rotor_speeds[1][2]' must be a number");
  expectLoadError(replaced(kValid, "[-450, 440, -450, 440]", "[-450, 440, -450]"),
                  "key 'rotor_speeds[1]' must be an array of 4 numbers");
  expectLoadError(replaced(kValid, "\"knots\": [0, 0.5, 1.0],", ""), "missing key 'knots'");
  expectLoadError(replaced(kValid, "\"version\": 1,", "\"version\": 1, \"version\": 1,"), "duplicate key 'version'");
  expectLoadError(replaced(kValid, "[-450, 440, -450, 440]", "[-450, 440, -450, 1e400]"), "test.json: ");
  expectLoadError(std::string(kMaxScheduleFileBytes + 1, ' '), "larger than");
}

TEST(ScheduleFile, RoundTripIsExactAndTheWriterIsAtomic) {
  RotorSchedule s = hoverSchedule(quad::presets::hummingbird(), 3.0, 7);
  s.speeds[3](1) = 441.12345678901234;  // not a short decimal
  s.knots[1] = 0.1 + 0.2;               // 0.30000000000000004
  const RotorSchedule back = scheduleFromJson(scheduleToJson(s));
  EXPECT_EQ(back.knots, s.knots);
  for (std::size_t k = 0; k < s.speeds.size(); ++k) EXPECT_EQ(back.speeds[k], s.speeds[k]) << k;
  EXPECT_EQ(back.vehicle, s.vehicle);

  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "liedyn_schedule_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "s.json").string();
  saveSchedule(s, path);
  EXPECT_EQ(loadSchedule(path).knots, s.knots);
  // an invalid schedule is refused before the file is touched
  RotorSchedule bad = s;
  bad.knots[1] = -1.0;
  EXPECT_THROW(saveSchedule(bad, path), InvalidArgument);
  EXPECT_EQ(loadSchedule(path).knots, s.knots);
  // a missing directory is an I/O error naming the path; nothing is left behind
  EXPECT_THROW(saveSchedule(s, (dir / "missing" / "s.json").string()), std::runtime_error);
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
  try {
    loadSchedule((dir / "nope.json").string());
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadSchedule(dir.string()), InvalidArgument);  // a directory
  std::filesystem::remove_all(dir);
}

TEST(ScheduleFile, FlownLikeTheSimulatorsFlySchedule) {
  // seed 001's hand-designed square as a zoh schedule: simulateSchedule and
  // the simulator's flySchedule restart at the same breakpoints with the same
  // constant inputs, so they agree to round-off
  const quad::VehicleParams p = quad::presets::hummingbird();
  const quad::RotorSpeedSchedule pattern = quad::squarePattern(p, 2.0);
  const RotorSchedule s = scheduleFromSegments(pattern);
  const QuadState<double> y0{SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()};
  constexpr double kH = 1e-3;
  const ScheduleFlight mine = simulateSchedule(p, s, y0, kH, "rkmk4");
  Rkmk4 rk;
  const std::vector<double> times{0.0, pattern.duration()};
  const QuadState<double> theirs =
      quad::flySchedule(rk, pattern, y0, times, kH, [](std::size_t, double, const QuadState<double>&) {});
  EXPECT_LT((mine.final_state.X.translation() - theirs.X.translation()).norm(), 1e-12);
  EXPECT_LT(mine.final_state.X.rotation().rminus(theirs.X.rotation()).norm(), 1e-12);
  // and the square closes (docs/quadcopter.md: 3.6e-9 m at this step)
  EXPECT_LT(mine.final_state.X.translation().norm(), 1e-8);
}

TEST(ScheduleFile, EveryRegistryMethodKeepsItsOrderAcrossTheKnots) {
  // a linear schedule with kinks at every knot: halving h divides the error of
  // a fixed-step method of order p by ~2^p when the knots are breakpoints; a
  // step across a kink would cap the observed order at 2 (the input's first
  // derivative jumps). Checked on the fourth-order Lie-group methods.
  const quad::VehicleParams p = quad::presets::hummingbird();
  RotorSchedule s = hoverSchedule(p, 1.0, 5);
  for (std::size_t k = 1; k < 5; ++k) s.speeds[k] += Eigen::Vector4d(20.0, -15.0, 10.0, -5.0) * (k % 2 ? 1 : -1);
  // knots at 0.2 s; steps that do not divide them: 0.03, 0.015, 0.0075
  s.knots = {0.0, 0.21, 0.43, 0.6, 0.77, 1.0};
  const QuadState<double> y0{SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()};
  const QuadState<double> ref = simulateSchedule(p, s, y0, 1e-4, "rkmk-dp5").final_state;
  for (const char* m : {"rkmk4", "cf4", "rkmk4-mko", "euler-angles-rk4", "quaternion-rk4-renorm"}) {
    const auto err = [&](double h) {
      const QuadState<double> y = simulateSchedule(p, s, y0, h, m).final_state;
      return (y.X.translation() - ref.X.translation()).norm() + y.X.rotation().rminus(ref.X.rotation()).norm() +
             (y.x - ref.x).norm();
    };
    const double e1 = err(0.03), e2 = err(0.015);
    EXPECT_GT(std::log2(e1 / e2), 3.5) << m << ": errors " << e1 << ", " << e2;
  }
  // a log lands exactly on its grid and the knots
  const ScheduleFlight f = simulateSchedule(p, s, y0, 0.01, "lgvi", 0.25);
  ASSERT_EQ(f.log.rows.size(), 5u);
  EXPECT_EQ(f.log.rows[2].t, 0.5);
  EXPECT_EQ(f.log.method, "lgvi");
}

TEST(ScheduleFile, FlyingChecksItsInputs) {
  const quad::VehicleParams p = quad::presets::hummingbird();
  RotorSchedule s = hoverSchedule(p, 1.0, 2);
  const QuadState<double> y0{SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()};
  s.speeds[1](2) = -900.0;  // beyond the Hummingbird's 838 rad/s
  try {
    simulateSchedule(p, s, y0, 0.01, "rkmk4");
    ADD_FAILURE();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("rotor_speeds[1][2]"), std::string::npos) << e.what();
  }
  s = hoverSchedule(p, 1.0, 2);
  EXPECT_THROW(simulateSchedule(p, s, y0, 0.01, "no-such"), InvalidArgument);
  EXPECT_THROW(simulateSchedule(p, s, y0, -0.01, "rkmk4"), InvalidArgument);
}

}  // namespace
}  // namespace liedyn::design
