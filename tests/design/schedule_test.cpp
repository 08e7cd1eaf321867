// Rotor-speed schedule files (liedyn/design/schedule.hpp): the strict
// loader's errors by key, the exact round trip, the atomic writer, and
// simulateSchedule against the simulator's own flySchedule: the same
// hand-designed pattern flown both ways ends in the same state, and every
// integrator of the registry honours the knots as breakpoints; uniform cubic
// B-spline schedules: values, continuity, exact peak and effort, the
// loader's errors.
#include <algorithm>
#include <cmath>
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

// a uniform cubic B-spline: 3 knots (N = 2), N + 3 = 5 control points
const char* const kSpline = R"({
  "format": "liedyn-rotor-schedule",
  "version": 1,
  "interpolation": "bspline",
  "knots": [0, 0.5, 1.0],
  "rotor_speeds": [[-441, 441, -441, 441], [-450, 430, -441, 441], [-441, 441, -460, 441],
                   [-441, 441, -441, 420], [-441, 441, -441, 441]]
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

TEST(ScheduleFile, BSplineLoadsAndIsTwiceContinuouslyDifferentiable) {
  const RotorSchedule s = scheduleFromJson(kSpline, "spline.json");
  EXPECT_EQ(s.interpolation, Interpolation::kBSpline);
  ASSERT_EQ(s.speeds.size(), 5u);
  // the value at a knot t_k is (P_k + 4 P_k+1 + P_k+2) / 6 (B_0..B_3 at s = 0)
  EXPECT_LT((s.rotorSpeeds(0.0) - (s.speeds[0] + 4 * s.speeds[1] + s.speeds[2]) / 6).norm(), 1e-12);
  EXPECT_LT((s.rotorSpeeds(0.5) - (s.speeds[1] + 4 * s.speeds[2] + s.speeds[3]) / 6).norm(), 1e-12);
  EXPECT_LT((s.rotorSpeeds(1.0) - (s.speeds[2] + 4 * s.speeds[3] + s.speeds[4]) / 6).norm(), 1e-12);
  EXPECT_LT((s.rotorSpeeds(5.0) - s.rotorSpeeds(1.0)).norm(), 1e-12);  // held after T
  // C2 at the interior knot: one-sided first and second differences agree
  constexpr double kE = 1e-4;
  const auto d1 = [&](double t, double e) { return ((s.rotorSpeeds(t + e) - s.rotorSpeeds(t)) / e).eval(); };
  const auto d2 = [&](double t, double e) {
    return ((s.rotorSpeeds(t + 2 * e) - 2 * s.rotorSpeeds(t + e) + s.rotorSpeeds(t)) / (e * e)).eval();
  };
  EXPECT_LT((d1(0.5, kE) - d1(0.5, -kE)).norm(), 1e-1);   // slopes ~1e2 rad/s^2: agree to O(e)
  EXPECT_LT((d2(0.5, kE) - d2(0.5, -kE)).norm(), 5.0);    // curvatures ~1e3-1e4 rad/s^3: agree to O(e)
  // the linear interpolation of the same rows (dropped to 3) has a kink: the test can tell
  RotorSchedule lin = s;
  lin.interpolation = Interpolation::kLinear;
  lin.speeds = {s.speeds[0], s.speeds[1], s.speeds[2]};
  const auto l1 = [&](double t, double e) { return ((lin.rotorSpeeds(t + e) - lin.rotorSpeeds(t)) / e).eval(); };
  EXPECT_GT((l1(0.5, kE) - l1(0.5, -kE)).norm(), 10.0);
  // the peak and the effort are exact: against dense sampling / a fine midpoint rule
  double peak = 0.0, effort = 0.0;
  const Eigen::Vector4d hover(-441, 441, -441, 441);
  constexpr int kSamples = 200000;
  for (int j = 0; j < kSamples; ++j) {
    const Eigen::Vector4d w = s.rotorSpeeds((j + 0.5) / kSamples);
    peak = std::max(peak, w.cwiseAbs().maxCoeff());
    effort += (w - hover).squaredNorm() / kSamples;
  }
  EXPECT_NEAR(s.peakSpeed(), peak, 1e-6);
  EXPECT_LT(s.peakSpeed(), s.speeds[2].cwiseAbs().maxCoeff());  // inside the control points' hull
  EXPECT_NEAR(s.effort(hover), effort, 1e-8 * effort);
  // round trip
  EXPECT_EQ(scheduleToJson(scheduleFromJson(scheduleToJson(s))), scheduleToJson(s));
}

TEST(ScheduleFile, LoaderRejectsBadBSplinesByName) {
  try {
    scheduleFromJson(kSpline, "spline.json");
  } catch (const InvalidArgument& e) {
    ADD_FAILURE() << e.what();
  }
  expectLoadError(replaced(kSpline, "[-441, 441, -441, 420], [-441, 441, -441, 441]", "[-441, 441, -441, 420]"),
                  "3 knots but 4 rows of rotor speeds (bspline needs 5: N + 3 control points for N + 1 knots)");
  expectLoadError(replaced(kSpline, "[0, 0.5, 1.0]", "[0, 0.4, 1.0]"), "bspline knots must be equally spaced");
  expectLoadError(replaced(kSpline, "\"bspline\"", "\"b-spline\""),
                  "key 'interpolation': unknown interpolation 'b-spline'; the interpolations are: linear, zoh, bspline");
  expectLoadError(replaced(kSpline, "[-441, 441, -460, 441]", "[-441, 441, -460]"), "rotor_speeds[2]");
  // the limits are those of the spline, not of its rows
  RotorSchedule s = scheduleFromJson(kSpline);
  const quad::VehicleParams p = quad::presets::hummingbird();
  s.speeds[2](2) = -1000.0;  // a control point beyond 838 rad/s; the spline peaks at (4 x 1000 + 2 x 441)/6 = 814
  EXPECT_NO_THROW(s.checkLimits(p, p.max_rotor_speed));
  s.speeds[2](2) = -1100.0;  // peak (4 x 1100 + 882)/6 = 880 > 838
  try {
    s.checkLimits(p, p.max_rotor_speed);
    ADD_FAILURE() << "accepted a bspline beyond the limit";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("the bspline of rotor 2 reaches -880"), std::string::npos) << e.what();
  }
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

/// Halving h from 0.03 to 0.015 divides the end-state error of each
/// fourth-order method by more than 2^3.5 (reference: rkmk-dp5 at 1e-4).
void expectFourthOrder(const quad::VehicleParams& p, const RotorSchedule& s, const char* label) {
  const QuadState<double> y0{SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()};
  const QuadState<double> ref = simulateSchedule(p, s, y0, 1e-4, "rkmk-dp5").final_state;
  for (const char* m : {"rkmk4", "cf4", "rkmk4-mko", "euler-angles-rk4", "quaternion-rk4-renorm"}) {
    const auto err = [&](double h) {
      const QuadState<double> y = simulateSchedule(p, s, y0, h, m).final_state;
      return (y.X.translation() - ref.X.translation()).norm() + y.X.rotation().rminus(ref.X.rotation()).norm() +
             (y.x - ref.x).norm();
    };
    const double e1 = err(0.03), e2 = err(0.015);
    EXPECT_GT(std::log2(e1 / e2), 3.5) << m << " (" << label << "): errors " << e1 << ", " << e2;
  }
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
  expectFourthOrder(p, s, "linear");
  // the same for a uniform cubic B-spline on knots that the steps do not divide
  RotorSchedule b;
  b.interpolation = Interpolation::kBSpline;
  b.knots = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};
  for (std::size_t j = 0; j < 8; ++j) {
    b.speeds.push_back(s.speeds[0] + Eigen::Vector4d(25.0, -20.0, 15.0, -10.0) * (j % 2 ? 1.0 : -1.0));
  }
  expectFourthOrder(p, b, "bspline");
  // rows at arbitrary times (simulateScheduleAt) land exactly on them
  const ScheduleFlight at = simulateScheduleAt(p, b, y0, 0.01, "cf4", {0.137, 0.5, 1.0});
  ASSERT_EQ(at.log.rows.size(), 4u);
  EXPECT_EQ(at.log.rows[1].t, 0.137);
  EXPECT_LT((at.log.rows[3].s_E - simulateSchedule(p, b, y0, 0.01, "cf4").final_state.X.translation()).norm(), 1e-9);
  EXPECT_THROW(simulateScheduleAt(p, b, y0, 0.01, "cf4", {0.5, 0.2}), InvalidArgument);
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
