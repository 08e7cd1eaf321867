// Column maps: the three foreign logs of shared/data through the maps in
// tests/data/maps/ (units and frames checked on known values), the ULog
// sample through its map, the frame conversions against a known rotation,
// and every bad-log and bad-map case with its message.
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <random>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "ident/ident_test_support.hpp"
#include "liedyn/ident/column_map.hpp"
#include "liedyn/ident/csv_table.hpp"
#include "liedyn/ident/ulog.hpp"
#include "liedyn/quad/params.hpp"

namespace liedyn::ident {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kStandardGravity = 9.80665;

std::string mapPath(const std::string& name) { return std::string(LIEDYN_TEST_DATA_DIR) + "/maps/" + name; }

#define REQUIRE_DATA(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << (path)

std::array<int, 4> spins(const quad::VehicleParams& p) {
  return {p.rotors[0].spin, p.rotors[1].spin, p.rotors[2].spin, p.rotors[3].spin};
}

// ---- frames

// A vehicle at heading psi (NED, clockwise from north), pitch theta (nose
// up) and roll phi (right wing down), built as R_NED_FRD = Rz Ry Rx, is in
// ENU/FLU at yaw pi/2 - psi (counter-clockwise from east), pitch -theta
// (FLU's y points left, so nose up is a negative turn about it) and roll phi.
TEST(Frames, NedFrdToEnuFluOnAKnownRotation) {
  for (double psi : {0.0, 0.3, kPi / 2, 2.0, -2.5})
    for (double theta : {0.0, 0.2, -0.4})
      for (double phi : {0.0, 0.1, -0.7}) {
        const Eigen::Quaterniond q_ned_frd = fromRollPitchYaw(phi, theta, psi);
        const Eigen::Quaterniond q = toEnuFlu(q_ned_frd, EarthFrame::kNED, BodyFrame::kFRD);
        const Eigen::Quaterniond expected = fromRollPitchYaw(phi, -theta, kPi / 2 - psi);
        EXPECT_LT(q.angularDistance(expected), 1e-12) << psi << " " << theta << " " << phi;
        // Consistency with the vector conversions: v_ENU = P R v_FRD and
        // v_FLU = T v_FRD must give v_ENU = R' v_FLU.
        const Eigen::Vector3d v_frd(0.3, -1.2, 2.5);
        const Eigen::Vector3d v_enu = toEnu(q_ned_frd * v_frd, EarthFrame::kNED);
        EXPECT_LT((q * toFlu(v_frd, BodyFrame::kFRD) - v_enu).norm(), 1e-12);
      }
  // Level, nose north: ENU yaw +90 degrees, the nose along ENU's y.
  const Eigen::Quaterniond north = toEnuFlu(Eigen::Quaterniond::Identity(), EarthFrame::kNED, BodyFrame::kFRD);
  EXPECT_LT((north * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((north * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  // The matrices of the header.
  EXPECT_LT((nedToEnu() * Eigen::Vector3d(1, 2, 3) - Eigen::Vector3d(2, 1, -3)).norm(), 0.0 + 1e-15);
  EXPECT_LT((frdToFlu() * Eigen::Vector3d(1, 2, 3) - Eigen::Vector3d(1, -2, -3)).norm(), 1e-15);
  EXPECT_NEAR(nedToEnu().determinant(), 1.0, 1e-15);
}

// ---- the three CSV datasets

TEST(ColumnMapData, GazeboIrisFrdNed) {
  const std::string log = test::sharedDataDir() + "/gazebo-iris-sim/quadrotor_model.csv";
  REQUIRE_DATA(log);
  const ColumnMap map = ColumnMap::readFile(mapPath("gazebo-iris-sim.json"));
  ReadReport report;
  const FlightData d = readCsvLogFile(log, map, {}, &report);
  EXPECT_EQ(d.size(), 5564u);
  EXPECT_EQ(report.rows_kept, 5564u);
  EXPECT_EQ(d.t.front(), 0.0);
  EXPECT_NEAR(d.t[1], 0.01, 1e-12);                   // 10000 us
  EXPECT_NEAR(std::stod(d.metadata.at("time_offset_s")), 13.55, 1e-12);  // 13550000 us
  // First row: vx, vy, vz = 0.00404, 0.01256, 0.01669 (north, east, down).
  EXPECT_NEAR(d.v_E[0].x(), 0.012562263118862, 1e-15);
  EXPECT_NEAR(d.v_E[0].y(), 0.0040378432237991, 1e-15);
  EXPECT_NEAR(d.v_E[0].z(), -0.0166948233834571, 1e-15);
  // Body rates and specific force: y and z negated (FRD -> FLU).
  EXPECT_NEAR(d.omega_B[0].y(), 0.0013650453183799, 1e-15);
  EXPECT_NEAR(d.omega_B[0].z(), 0.0007845386086652, 1e-15);
  // Hover: the accelerometer's -9.81 along FRD's z is +9.81 along 3^B.
  EXPECT_NEAR(d.specific_force_B[0].z(), 9.80665111541748, 1e-12);
  // q = (0.7068, 0.0003, 0.0019, 0.7074): heading 90 deg (east) in NED, so
  // yaw about 0 in ENU — the nose points along ENU's x (east).
  const Eigen::Vector3d nose = d.q_EB[0] * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(nose.x(), 1.0, 1e-4);
  EXPECT_NEAR(std::abs(nose.y()), 0.0, 1e-3);
  // Attitude and body vectors agree: R_EB f_B is (0, 0, +g) at hover.
  const Eigen::Vector3d f_E = d.q_EB[0] * d.specific_force_B[0];
  EXPECT_NEAR(f_E.z(), 9.80665, 0.05);
  EXPECT_LT(std::hypot(f_E.x(), f_E.y()), 0.1);
  // Commands kept as logged, in the vehicle's order; the landed flag as extra.
  EXPECT_NEAR(d.command[0][0], 1668.2916666666667, 1e-12);
  EXPECT_NEAR(d.command[0][3], 1658.0833333333333, 1e-12);
  EXPECT_EQ(d.metadata.at("command_unit"), "pwm_us");
  EXPECT_EQ(d.extra.at("landed").size(), d.size());
  EXPECT_FALSE(d.has(Signal::kRotorSpeed));
  EXPECT_FALSE(d.has(Signal::kPosition));
}

TEST(ColumnMapData, NanobenchCrazyflieUnixTimeScalarLast) {
  const std::string log = test::sharedDataDir() + "/nanobench-cf21/B6_linear_ramp_rep1.csv";
  REQUIRE_DATA(log);
  const ColumnMap map = ColumnMap::readFile(mapPath("nanobench-cf21.json"));
  const FlightData d = readCsvLogFile(log, map);
  EXPECT_EQ(d.size(), 3223u);
  EXPECT_EQ(d.t.front(), 0.0);
  EXPECT_NEAR(d.t[1], 0.01, 2e-5);  // 100 Hz (Unix time offset to the first row)
  EXPECT_NEAR(d.t.back(), 32.2, 0.1);
  // First row: qx, qy, qz, qw = -0.00274, 0.01930, 0.01378, 0.99972.
  EXPECT_NEAR(d.q_EB[0].w(), 0.9997151, 1e-6);
  EXPECT_NEAR(d.q_EB[0].x(), -0.00273756, 1e-6);
  EXPECT_NEAR(d.q_EB[0].z(), 0.01377774, 1e-6);
  // Standing on the ground: 0.9986 g along 3^B.
  EXPECT_NEAR(d.specific_force_B[0].z(), 0.998603821 * kStandardGravity, 1e-9);
  EXPECT_NEAR(d.battery_voltage[0], 3.995894432, 1e-12);
  // Rotor order [3, 0, 1, 2]: vehicle rotor 1 (front right) is M1.
  const std::size_t mid = 1500;
  EXPECT_NEAR(d.command[mid][1], 45163.301483221, 1e-6);
  // The Vicon's roll, pitch, yaw columns (ZYX) agree with its quaternion
  // to the 6 printed decimals — in radians: the data README's "[deg]" holds
  // for the att_stateEstimate_* columns, not these (checked here so that the
  // map's choice is not a guess).
  for (std::size_t i = 0; i < d.size(); i += 97) {
    const Eigen::Quaterniond e =
        fromRollPitchYaw(d.extra.at("roll_rad")[i], d.extra.at("pitch_rad")[i], d.extra.at("yaw_rad")[i]);
    EXPECT_LT(e.angularDistance(d.q_EB[i]), 5e-6) << i;
  }
}

TEST(ColumnMapData, ThrustStandWithoutTime) {
  const std::string log = test::sharedDataDir() + "/crazyflie21-thrust-stand/cf2.1-stock-prop.csv";
  REQUIRE_DATA(log);
  const ColumnMap map = ColumnMap::readFile(mapPath("crazyflie21-thrust-stand.json"));
  // The map takes the spins from the vehicle: without one it says so.
  test::expectInvalid([&] { (void)readCsvLogFile(log, map); }, "no vehicle spins were given");
  ReadOptions o;
  o.vehicle_spin = spins(quad::presets::crazyflie2());
  const FlightData d = readCsvLogFile(log, map, o);
  EXPECT_EQ(d.size(), 2573u);
  EXPECT_EQ(d.metadata.at("time"), "sample_index");
  EXPECT_EQ(d.t[7], 7.0);
  // weight[g] = -1.0586 grams-force in the first row.
  EXPECT_NEAR(d.thrust[0], -1.0586018562316895e-3 * kStandardGravity, 1e-15);
  EXPECT_NEAR(d.battery_voltage[0], 3.9, 1e-15);
  EXPECT_EQ(d.extra.at("current").size(), d.size());
  // A row at full power: thrust about 4 x 15 gf and rotor speeds of
  // ~20000 rpm = ~2100 rad/s, signed with the vehicle's spins.
  std::size_t top = 0;
  for (std::size_t i = 0; i < d.size(); ++i)
    if (d.command[i][0] > d.command[top][0]) top = i;
  EXPECT_GT(d.command[top][0], 60000.0);  // pwm of 0..65535
  for (int k = 0; k < 4; ++k) {
    EXPECT_GT(std::abs(d.rotor_speed[top][k]), 1500.0);
    EXPECT_EQ(d.rotor_speed[top][k] > 0 ? 1 : -1, (*o.vehicle_spin)[static_cast<std::size_t>(k)]);
  }
}

// ---- the ULog sample through a map

TEST(ColumnMapData, ULogSampleResampledOnSensorCombined) {
  const std::string log = test::sharedDataDir() + "/px4-ulog-sample/sample.ulg";
  REQUIRE_DATA(log);
  const ColumnMap map = ColumnMap::readFile(mapPath("px4-ulog-sample.json"));
  const ULog ulog = ULog::readFile(log);
  ReadReport report;
  const FlightData d = readULogLog(ulog, map, {}, &report);
  const ULogSeries base = ulog.series("sensor_combined.timestamp");
  // Every base sample inside the span of every named topic is kept.
  EXPECT_EQ(report.rows_read, 17070u);
  EXPECT_EQ(report.rows_kept + report.samples_outside_ulog_span, report.rows_read);
  EXPECT_GT(report.rows_kept, 16000u);
  EXPECT_NE(report.resampling.find("slerp"), std::string::npos);
  // A base time that is a sample time of the topic itself is read exactly.
  const ULogSeries gz = ulog.series("sensor_combined.gyro_rad[2]");
  const std::size_t i = d.size() / 2;
  const auto it = std::find(gz.t.begin(), gz.t.end(), d.t[i]);
  ASSERT_NE(it, gz.t.end());
  EXPECT_DOUBLE_EQ(d.omega_B[i].z(), -gz.value[static_cast<std::size_t>(it - gz.t.begin())]);
  // Resting on the bench: +g along 3^B after FRD -> FLU, outputs at 900.
  EXPECT_NEAR(d.specific_force_B[i].z(), 9.81, 0.5);
  EXPECT_NEAR(d.command[i][0], 900.0, 1e-9);
  // The attitude is the interpolated vehicle_attitude.q, converted: gravity
  // rotated to E points up.
  EXPECT_GT((d.q_EB[i] * d.specific_force_B[i]).normalized().z(), 0.99);
}

TEST(ColumnMapData, ULogUniformRate) {
  const std::string log = test::sharedDataDir() + "/px4-ulog-sample/sample.ulg";
  REQUIRE_DATA(log);
  ColumnMap map = ColumnMap::readFile(mapPath("px4-ulog-sample.json"));
  map.time_topic.clear();
  map.time_rate_hz = 50.0;
  const FlightData d = readULogLog(ULog::readFile(log), map);
  ASSERT_GT(d.size(), 1000u);
  for (std::size_t i = 1; i < d.size(); ++i) ASSERT_NEAR(d.t[i] - d.t[i - 1], 0.02, 1e-9);
}

// ---- errors: the log

ColumnMap smallMap(const std::string& extra = "") {
  return ColumnMap::fromJson(R"({"time": {"column": "t", "unit": "s"},
    "body_rate": {"columns": ["p", "q", "r"], "unit": "rad/s"})" + extra + "}",
                             "small.json");
}

FlightData readText(const std::string& csv, const ColumnMap& m, const ReadOptions& o = {},
                    ReadReport* r = nullptr) {
  std::istringstream in(csv);
  return readCsvLog(in, "log.csv", m, o, r);
}

TEST(ColumnMapErrors, BadLogsNameFileLineAndColumn) {
  const ColumnMap m = smallMap();
  const std::string head = "t,p,q,r\n";
  test::expectInvalid([&] { (void)readText("t,p,r\n0,1,2\n", m); }, "log.csv: line 1: no column 'q'");
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n0.1,1,x2,3\n", m); },
                      "log.csv: line 3, column 'q': 'x2' is not a number");
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n0.1,1,,3\n", m); },
                      "log.csv: line 3, column 'q': empty cell");
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n0.1,1,2\n", m); },
                      "log.csv: line 3: 3 fields, the header has 4");
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n0.1,nan,2,3\n", m); },
                      "log.csv: line 3, column 'p': 'nan' is not finite");
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n0,1,2,3\n", m); },
                      "log.csv: line 3, column 't': time is duplicated");
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n1,1,2,3\n0.5,1,2,3\n", m); },
                      "log.csv: line 4, column 't': time goes backwards");
  ReadOptions need5;
  need5.min_rows = 5;
  test::expectInvalid([&] { (void)readText(head + "0,1,2,3\n1,1,2,3\n", m, need5); },
                      "log.csv: 2 rows, fewer than the 5 the caller needs");
  test::expectInvalid([&] { (void)readText("", m); }, "no header line");
}

TEST(ColumnMapErrors, NonFiniteRowsDroppedWithACount) {
  ReadOptions o;
  o.non_finite = ReadOptions::NonFinite::kDrop;
  ReadReport r;
  const FlightData d =
      readText("# a comment\nt,p,q,r\n0,1,2,3\n0.1,inf,2,3\n0.2,1,2,3\n0.3,1,NaN,3\n0.4,+1,2,-3e-1\n", smallMap(), o, &r);
  EXPECT_EQ(d.size(), 3u);
  EXPECT_EQ(r.rows_read, 5u);
  EXPECT_EQ(r.rows_dropped_non_finite, 2u);
  EXPECT_EQ(r.dropped_lines, (std::vector<std::size_t>{4, 6}));
  EXPECT_EQ(d.omega_B[2], Eigen::Vector3d(1, 2, -0.3));
  // Dropping may leave too few rows for the caller.
  o.min_rows = 4;
  test::expectInvalid([&] { (void)readText("t,p,q,r\n0,1,2,3\n0.1,inf,2,3\n", smallMap(), o); },
                      "1 rows kept after dropping 1, fewer than the 4");
}

TEST(ColumnMapErrors, QuotedFieldsAndOtherDelimiters) {
  const ColumnMap m = ColumnMap::fromJson(R"({"delimiter": ";", "time": {"column": "time [s]", "unit": "ms"},
    "battery_voltage": {"column": "v;bat", "unit": "mV"}})", "semi.json");
  const FlightData d = readText("\"time [s]\";\"v;bat\"\r\n0;4000\r\n10;\"3990\"\r\n", m);
  EXPECT_EQ(d.t[1], 0.01);
  EXPECT_EQ(d.battery_voltage[1], 3.99);
}

// ---- errors: the map

TEST(ColumnMapErrors, BadMapsNameTheKey) {
  auto bad = [](const std::string& json, const std::string& needle) {
    test::expectInvalid([&] { (void)ColumnMap::fromJson(json, "m.json"); }, needle);
  };
  bad("{", "m.json: not valid JSON");
  bad(R"({"time": {"column": "t", "unit": "s"}, "posiiton": {}})", "m.json: 'posiiton' is not a known key");
  bad(R"({"time": {"column": "t"}})", "'time.unit' is required and missing");
  bad(R"({"time": {"column": "t", "unit": "minutes"}})", "'time.unit' \"minutes\" is not one of: s, ms, us, ns, unix_s");
  bad(R"({"time": {"column": "t", "unit": "s"}, "position": {"columns": ["x", "y"], "unit": "m"}})",
      "'position.columns' must name 3 columns, it names 2");
  bad(R"({"time": {"column": "t", "unit": "s"}, "position": {"columns": ["x", "y", "z"], "unit": "m", "frame": "FRD"}})",
      "'position.frame' must be an earth frame");
  bad(R"({"time": {"column": "t", "unit": "s"}, "attitude": {"quaternion": ["a", "b", "c", "d"]}})",
      "'attitude.order' is required");
  bad(R"({"time": {"column": "t", "unit": "s"}, "rotor_speed": {"columns": ["a", "b", "c", "d"], "unit": "erpm"},
          "rotors": {"spin": [1, -1, 1, -1]}})", "'rotor_speed.pole_pairs' is required");
  bad(R"({"time": {"column": "t", "unit": "s"}, "rotor_speed": {"columns": ["a", "b", "c", "d"], "unit": "rpm"}})",
      "'rotors' must give \"spin\"");
  bad(R"({"time": {"column": "t", "unit": "s"}, "command": {"columns": ["a", "b", "c", "d"], "unit": "pwm"},
          "rotors": {"order": [0, 1, 1, 3]}})", "'rotors.order' must be a permutation");
  bad(R"({"time": {"column": "t", "unit": "s"}, "command": {"columns": ["a", "b", "c", "d"], "unit": "pwm"},
          "rotors": {"spin": [1, 2, 1, -1]}})", "'rotors.spin' must be 4 signs");
  bad(R"({"time": {"column": "t", "unit": "unix_s", "start_at_zero": false}})", "must be true for unix_s");
  bad(R"({"format": "ulog", "time": {"topic": "a"}, "battery_voltage": {"column": "vbat", "unit": "V"}})",
      "names 'vbat', which is not a ULog \"topic.field\"");
  bad(R"({"time": {"column": "t", "unit": "s"}, "command": {"columns": ["a", "b", "c", "d"], "unit": "pwm"},
          "actuator_map": {"output": "rotor_speed", "coefficients": [1, 2], "voltage": "scale_output"}})",
      "the map needs \"battery_voltage\"");
}

TEST(ColumnMapErrors, FrameNeedsAttitudeAndSignsAreChecked) {
  const ColumnMap body_vel = ColumnMap::fromJson(R"({"time": {"column": "t", "unit": "s"},
    "velocity": {"columns": ["u", "v", "w"], "unit": "m/s", "frame": "FRD"}})", "bv.json");
  test::expectInvalid([&] { (void)readText("t,u,v,w\n0,1,2,3\n1,1,2,3\n", body_vel); },
                      "velocity is in the FRD frame, which needs \"attitude\"");
  const ColumnMap rpm = ColumnMap::fromJson(R"({"time": {"column": "t", "unit": "s"},
    "rotor_speed": {"columns": ["a", "b", "c", "d"], "unit": "rpm"}, "rotors": {"spin": [1, -1, 1, -1]}})", "r.json");
  test::expectInvalid([&] { (void)readText("t,a,b,c,d\n0,1,2,3,4\n1,1,-2,3,4\n", rpm); },
                      "log.csv: line 3, column 'b': rotor speed -2 is negative");
  const FlightData d = readText("t,a,b,c,d\n0,60,60,60,60\n1,0,0,0,0\n", rpm);
  EXPECT_NEAR(d.rotor_speed[0][0], 2 * kPi, 1e-15);
  EXPECT_NEAR(d.rotor_speed[0][1], -2 * kPi, 1e-15);
  // eRPM: mechanical = electrical / pole pairs.
  const ColumnMap erpm = ColumnMap::fromJson(R"({"time": {"column": "t", "unit": "s"},
    "rotor_speed": {"columns": ["a", "b", "c", "d"], "unit": "erpm", "pole_pairs": 7, "signed": true}})", "e.json");
  const FlightData e = readText("t,a,b,c,d\n0,420,-420,0,0\n1,0,0,0,0\n", erpm);
  EXPECT_NEAR(e.rotor_speed[0][0], 2 * kPi, 1e-14);
  EXPECT_NEAR(e.rotor_speed[0][1], -2 * kPi, 1e-14);
}

TEST(ColumnMapErrors, EulerDegreesAndEarthRates) {
  const ColumnMap m = ColumnMap::fromJson(R"({"frames": {"earth": "NED", "body": "FRD"},
    "time": {"column": "t", "unit": "s"},
    "attitude": {"euler_zyx": ["roll", "pitch", "yaw"], "unit": "deg"},
    "body_rate": {"columns": ["wx", "wy", "wz"], "unit": "deg/s", "frame": "NED"}})", "eu.json");
  // Heading 90 deg (east) in NED, turning at 10 deg/s about NED's down axis
  // (clockwise seen from above): in B (FLU), -10 deg/s about 3^B.
  const FlightData d = readText("t,roll,pitch,yaw,wx,wy,wz\n0,0,0,90,0,0,10\n1,0,0,90,0,0,10\n", m);
  EXPECT_LT((d.q_EB[0] * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((d.omega_B[0] - Eigen::Vector3d(0, 0, -10 * kPi / 180)).norm(), 1e-15);
}

// esc_status is subscribed in the sample (a nested array, esc[8] of
// esc_report, flattened to esc[i].field) but never published.
TEST(ColumnMapErrors, ULogMapOnMissingField) {
  const std::string log = test::sharedDataDir() + "/px4-ulog-sample/sample.ulg";
  REQUIRE_DATA(log);
  const ColumnMap m = ColumnMap::fromJson(R"({"format": "ulog", "time": {"topic": "sensor_combined"},
    "rotor_speed": {"columns": ["esc_status.esc[0..3].esc_rpm"], "unit": "rpm"}, "rotors": {"spin": "vehicle"}})",
                                          "esc.json");
  const ULog u = ULog::readFile(log);
  test::expectInvalid([&] { (void)readULogLog(u, m); }, "esc_status.esc[0].esc_rpm has 0 samples");
  const ColumnMap typo = ColumnMap::fromJson(R"({"format": "ulog", "time": {"topic": "sensor_combined"},
    "battery_voltage": {"column": "battery_status.volt", "unit": "V"}})", "typo.json");
  test::expectInvalid([&] { (void)readULogLog(u, typo); }, "topic 'battery_status' has no field 'volt' (fields: timestamp, voltage_v");
  const ColumnMap no_topic = ColumnMap::fromJson(R"({"format": "ulog", "time": {"topic": "sensor_combined"},
    "battery_voltage": {"column": "battery.voltage_v", "unit": "V"}})", "topic.json");
  test::expectInvalid([&] { (void)readULogLog(u, no_topic); }, "no topic 'battery' with multi id 0");
}

}  // namespace
}  // namespace liedyn::ident

namespace liedyn::ident {
namespace {

// parseDecimal's fast path gives the same doubles as std::from_chars, bit
// for bit, on numbers printed the way logs print them (and falls back on
// the others).
TEST(CsvParse, FastDecimalsAreFromCharsBitForBit) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const char* const formats[] = {"%.9f", "%.6f", "%.17g", "%.3f", "%.12g", "%.0f", "%.15f", "%.22f", "%g"};
  std::size_t n = 0;
  for (int i = 0; i < 200000; ++i) {
    const double scale = std::pow(10.0, static_cast<int>(rng() % 24) - 8);
    char buf[96];
    std::snprintf(buf, sizeof buf, formats[rng() % std::size(formats)], u(rng) * scale);
    const std::string_view s(buf);
    double a = 0, b = 0;
    ASSERT_TRUE(parseDecimal(s, a)) << s;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), b);
    ASSERT_EQ(r.ptr, s.data() + s.size()) << s;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(a), std::bit_cast<std::uint64_t>(b)) << s;
    ++n;
  }
  EXPECT_EQ(n, 200000u);
  double v = 0;
  EXPECT_TRUE(parseDecimal("+1.5", v));
  EXPECT_EQ(v, 1.5);
  EXPECT_TRUE(parseDecimal("-0.0", v));
  EXPECT_TRUE(std::signbit(v));
  EXPECT_TRUE(parseDecimal("1772425411.083950758", v));  // 19 digits: from_chars
  EXPECT_EQ(v, 1772425411.083950758);
  for (const char* bad : {"", "-", ".", "1.2.3", "1,5", "0x10", "1e", "--1", "1e400", "abc"})
    EXPECT_FALSE(parseDecimal(bad, v)) << bad;
}

}  // namespace
}  // namespace liedyn::ident
