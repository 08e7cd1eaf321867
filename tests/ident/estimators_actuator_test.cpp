// The equation error on logs with motor commands instead of rotor speeds
// (EquationErrorOptions::actuator_map): the map's coefficients and the motor
// time constant estimated inside the residual, the identifiability verdict
// when k2 and the map's scale are both free, and the Gazebo Iris log
// (data/third_party/gazebo-iris-sim, PWM only).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ident_test_support.hpp"
#include "liedyn/ident/column_map.hpp"
#include "liedyn/ident/estimators.hpp"
#include "liedyn/ident/preprocess.hpp"
#include "synthetic.hpp"

namespace liedyn::ident {
namespace {

using synthetic::Flight;
constexpr double kFlightSeconds = 30.0;

/// A known affine map of a PWM-like command, |phi_dot| = c0 + c1 (pwm - 1000)/1000,
/// scaled to the vehicle's hover speed: c0 a tenth of it, c1 such that
/// pwm 1500 hovers (the PX4 Gazebo law's shape, docs/identification.md).
ActuatorMap knownMap(const quad::VehicleParams& v) {
  const double hover = std::sqrt(v.mass * 9.80665 / (4.0 * v.k2));
  ActuatorMap m;
  m.coefficients = {0.1 * hover, 0.9 * hover / 0.5};
  m.free = {false, false};
  m.command_offset = 1000.0;
  m.command_scale = 1000.0;
  return m;
}

/// The measured flight with its rotor speeds replaced by the commands that
/// produce the TRUE rotor speeds through `map` (inverted), after the motor
/// lag of time constant tau (0: none) in the discretisation the estimator
/// uses (EquationErrorOptions::motor_lag): phi_cmd,(i-1) =
/// (phi_i - a phi_(i-1)) / (1 - a), a = exp(-h/tau). The commands carry no
/// noise (a command is known exactly); the rotor speeds are not logged.
FlightData commandDriven(const quad::FlightLog& truth, std::uint64_t seed, const ActuatorMap& map, double tau) {
  FlightData d = synthetic::measuredFlight(truth, seed);
  const std::size_t n = truth.rows.size();
  std::vector<Eigen::Vector4d> speed_cmd(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector4d w = truth.rows[i].rotor_speed.cwiseAbs();
    if (tau <= 0.0 || i + 1 == n) {
      speed_cmd[i] = w;
    } else {
      const double a = std::exp(-(truth.rows[i + 1].t - truth.rows[i].t) / tau);
      speed_cmd[i] = (truth.rows[i + 1].rotor_speed.cwiseAbs() - a * w) / (1.0 - a);
    }
  }
  d.command.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k)  // affine map inverted
      d.command[i](k) = map.command_offset +
                        map.command_scale * (speed_cmd[i](k) - map.coefficients[0]) / map.coefficients[1];
  d.rotor_speed.clear();
  return d;
}

void printReport(const char* what, const Report& r) { std::printf("[%s]\n%s\n", what, r.text().c_str()); }

/// Issue 8's two vehicle sizes: Crazyflie-size and Iris-size.
using Preset = quad::VehicleParams (*)();
constexpr Preset kVehicles[] = {&quad::presets::crazyflie2, &quad::presets::iris};

// With k2 known, the map is recovered from commands alone.
TEST(ActuatorMapEstimation, RecoversTheMapWithK2Fixed) {
  for (Preset preset : kVehicles) {
    const quad::VehicleParams truth = preset();
    SCOPED_TRACE(truth.name);
    const ActuatorMap map = knownMap(truth);
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
    EquationErrorOptions ee;
    ee.actuator_map = map;
    ee.actuator_map->coefficients = {0.9 * map.coefficients[0], 1.1 * map.coefficients[1]};  // the guess
    ProblemOptions po;
    po.free = {"kappa", "accel_bias", "actuator_c0", "actuator_c1"};
    for (std::uint64_t seed : {1u, 2u}) {
      const Report r = Problem::equationError({commandDriven(log, seed, map, 0.0)}, truth, po, ee).solve().report;
      printReport("map, k2 fixed", r);
      EXPECT_FALSE(r.rank_deficient) << r.text();
      // c1 (the slope) within 0.5 % and 3 sigma; the speed at the mean
      // command (pwm 1500: c0 + c1/2) within 0.5 %; c0, whose sigma is 1.6 %
      // and which correlates -0.96 with c1, within 4 sigma (seed 1: -5.5 %,
      // 3.5 sigma; seed 2: -3.1 %, 2 sigma; docs/identification.md).
      const Estimate* c0 = r.find("actuator_c0");
      const Estimate* c1 = r.find("actuator_c1");
      ASSERT_NE(c0, nullptr);
      ASSERT_NE(c1, nullptr);
      const double t0 = map.coefficients[0], t1 = map.coefficients[1];
      if (truth.name == quad::presets::iris().name) {
        EXPECT_LT(std::abs(c1->value / t1 - 1), synthetic::kK2Bound) << r.text();
        EXPECT_LT(std::abs((c0->value + 0.5 * c1->value) / (t0 + 0.5 * t1) - 1), synthetic::kK2Bound) << r.text();
      } else {
        // The Crazyflie: c0 and accel_bias_z cannot be told apart (correlation
        // -0.998; its thrust barely varies against the offset), so c1's sigma
        // is 0.7 %, wider than the 0.5 % bound (seed 1: c1 +0.99 %, 1.4 sigma;
        // seed 2: +0.49 %). The report says so by name; c1 is held to 3 sigma.
        bool flagged = false;
        for (const std::string& v : r.identifiability)
          flagged = flagged || (v.find("badly conditioned") != std::string::npos &&
                                v.find("actuator_c0") != std::string::npos && v.find("accel_bias_z") != std::string::npos);
        EXPECT_TRUE(flagged) << r.text();
      }
      EXPECT_LT(std::abs(c1->value - t1), synthetic::kSigmas * c1->sigma) << r.text();
      EXPECT_LT(std::abs(c0->value - t0), 4.0 * c0->sigma) << r.text();
      EXPECT_LT(std::abs(r.find("kappa")->value / truth.kappa() - 1), synthetic::kKappaBound) << r.text();
      EXPECT_NE(r.preprocessing.find("actuator map"), std::string::npos) << r.preprocessing;
    }
  }
}

// With the map fixed and no lag, the actuator-map path (one block per log,
// Jets through the map) minimises the same cost as the compressed
// rotor-speed path on the speeds the map gives: the same estimates and sigma.
TEST(ActuatorMapEstimation, FixedMapEqualsTheRotorSpeedPath) {
  for (Preset preset : kVehicles) {
    const quad::VehicleParams truth = preset();
    SCOPED_TRACE(truth.name);
    const ActuatorMap map = knownMap(truth);
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, 10.0);
    FlightData speeds = synthetic::measuredFlight(log, 1);
    for (std::size_t i = 0; i < speeds.size(); ++i) speeds.rotor_speed[i] = log.rows[i].rotor_speed;
    ProblemOptions po;
    po.free = {"k2", "kappa", "accel_bias"};
    const Report a = Problem::equationError({speeds}, truth, po, {}).solve().report;
    EquationErrorOptions ee;
    ee.actuator_map = map;
    const Report b = Problem::equationError({commandDriven(log, 1, map, 0.0)}, truth, po, ee).solve().report;
    ASSERT_EQ(a.estimates.size(), b.estimates.size());
    for (std::size_t i = 0; i < a.estimates.size(); ++i) {
      EXPECT_EQ(a.estimates[i].name, b.estimates[i].name);
      const double scale = std::max(std::abs(a.estimates[i].value), a.estimates[i].sigma);
      EXPECT_NEAR(a.estimates[i].value, b.estimates[i].value, 1e-6 * scale) << a.estimates[i].name;
      EXPECT_NEAR(a.estimates[i].sigma, b.estimates[i].sigma, 1e-6 * a.estimates[i].sigma) << a.estimates[i].name;
    }
  }
}

// Without rotor speeds the thrust is k2 (c0 + c1 x)^2: (k2, c0, c1) ->
// (k2 / s^2, s c0, s c1) leaves every residual unchanged. The report names
// the three as one rank-deficient direction.
TEST(ActuatorMapEstimation, K2AndTheMapScaleFreeIsRankDeficientByName) {
  for (Preset preset : kVehicles) {
    const quad::VehicleParams truth = preset();
    SCOPED_TRACE(truth.name);
    const ActuatorMap map = knownMap(truth);
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, 10.0);
    EquationErrorOptions ee;
    ee.actuator_map = map;
    ee.actuator_map->free = {true, true};  // the map's own flags
    ProblemOptions po;
    po.free = {"k2", "kappa"};
    const Report r = Problem::equationError({commandDriven(log, 3, map, 0.0)}, truth, po, ee).solve().report;
    printReport("k2 and map free", r);
    EXPECT_TRUE(r.rank_deficient) << r.text();
    ASSERT_FALSE(r.identifiability.empty()) << r.text();
    const std::string& v = r.identifiability.front();
    EXPECT_EQ(v.rfind("rank-deficient", 0), 0u) << v;
    for (const char* name : {"k2", "actuator_c0", "actuator_c1"}) {
      EXPECT_NE(v.find(name), std::string::npos) << v;
      ASSERT_NE(r.find(name), nullptr) << name;
      EXPECT_FALSE(r.find(name)->identifiable) << name;
    }
    EXPECT_TRUE(r.find("kappa")->identifiable) << r.text();
  }
}

// The motor lag: commands generated through a lag of 30 ms, the estimator
// started from the vehicle's 12.5 ms, k2 and the map known.
TEST(ActuatorMapEstimation, RecoversTheMotorTimeConstant) {
  for (Preset preset : kVehicles) {
    const quad::VehicleParams truth = preset();
    SCOPED_TRACE(truth.name);
    const ActuatorMap map = knownMap(truth);
    constexpr double kTau = 0.03;  // [s], between the Iris's 12.5 ms up and 25 ms down (Gazebo model)
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
    EquationErrorOptions ee;
    ee.actuator_map = map;
    // The lag starts from phi_0 = phi_cmd,0 (steady state), but this flight
    // starts with the controller's transient (the first commands differ from
    // the rotor speeds by up to ~360 rad/s): the first 0.3 s (10 tau, the
    // start error times e^-10) are left out of the residuals.
    ee.trim = 30;
    ProblemOptions po;
    po.free = {"kappa", "accel_bias", "motor_tau"};
    const Report r = Problem::equationError({commandDriven(log, 4, map, kTau)}, truth, po, ee).solve().report;
    printReport("motor_tau", r);
    const Estimate* tau = r.find("motor_tau");
    ASSERT_NE(tau, nullptr) << r.text();
    EXPECT_LT(std::abs(tau->value / kTau - 1), 0.01) << r.text();
    EXPECT_LT(std::abs(tau->value - kTau), synthetic::kSigmas * tau->sigma) << r.text();
    EXPECT_NE(r.preprocessing.find("motor lag"), std::string::npos) << r.preprocessing;
    // Without the lag model the same commands misfit the torques more.
    po.free = {"kappa", "accel_bias"};
    const Report no_lag = Problem::equationError({commandDriven(log, 4, map, kTau)}, truth, po, ee).solve().report;
    EXPECT_GT(no_lag.channels[1].rms, 1.2 * r.channels[1].rms) << no_lag.text();
  }
}

TEST(ActuatorMapEstimation, BadInputIsAClearError) {
  const quad::VehicleParams truth = quad::presets::iris();
  const FlightData d = synthetic::measuredFlight(synthetic::trueFlight(truth, Flight::kHover, 1.0), 1);
  ProblemOptions po;
  po.free = {"k2", "actuator_c0"};
  test::expectInvalid([&] { Problem::equationError({d}, truth, po, {}); }, "actuator map");
  EquationErrorOptions ee;
  ee.actuator_map = knownMap(truth);
  po.free = {"k2", "actuator_c2"};  // the map has c0, c1
  test::expectInvalid([&] { Problem::equationError({d}, truth, po, ee); }, "actuator_c1");
  po.free = {"k2"};
  test::expectInvalid([&] { Problem::equationError({d}, truth, po, ee); }, "command");  // no commands
  quad::VehicleParams no_tau = truth;
  no_tau.motor_time_constant = 0.0;
  po.free = {"motor_tau"};
  test::expectInvalid([&] { Problem::equationError({d}, no_tau, po, ee); }, "motor_time_constant");
}

// The Gazebo Iris log (PX4 SITL, PWM only). Its model's law, from the iris
// model's mavlink_interface plugin (input_scaling 1000, zero_position_armed
// 100) and PX4's normalisation of PWM 1000..2000 to 0..1:
// |phi_dot| = 100 + 1000 (pwm - 1000)/1000 rad/s
// (tests/data/maps/gazebo-iris-sim-actuator.json).
FlightData gazeboLog() {
  const ColumnMap m = ColumnMap::readFile(std::string(LIEDYN_TEST_DATA_DIR) + "/maps/gazebo-iris-sim-actuator.json");
  return readLogFile(test::sharedDataDir() + "/gazebo-iris-sim/quadrotor_model.csv", m);
}
ActuatorMap gazeboMap() {
  return *ColumnMap::readFile(std::string(LIEDYN_TEST_DATA_DIR) + "/maps/gazebo-iris-sim-actuator.json").actuator_map;
}

// (a) PWM alone, k2 and the map's scale free: only their products are seen.
TEST(GazeboIris, PwmAloneWithK2AndTheMapScaleFreeIsRankDeficient) {
  EquationErrorOptions ee;
  ee.actuator_map = gazeboMap();
  ee.actuator_map->free = {true, true};
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  const Report r = Problem::equationError({gazeboLog()}, quad::presets::iris(), po, ee).solve().report;
  printReport("gazebo (a)", r);
  EXPECT_TRUE(r.rank_deficient) << r.text();
  ASSERT_FALSE(r.identifiability.empty());
  for (const char* name : {"k2", "actuator_c0", "actuator_c1"})
    EXPECT_NE(r.identifiability.front().find(name), std::string::npos) << r.text();
}

// (b) The model's map fixed: k2 and kappa against the model's 5.84e-6 and
// 0.06 (docs/identification.md, "Results"). k2 comes out 5.4 % low, 13
// sigma: the equation error's thrust model (k2 phi_dot^2 on a 1.5 kg body)
// is not all of the simulator's (candidates in the docs), so only what
// holds is asserted: k2 within 6 % below the model's, kappa within 3 sigma
// and 3 % of 0.06.
TEST(GazeboIris, ModelMapFixedFitsK2AndKappa) {
  constexpr double kModelK2 = 5.84e-6, kModelKappa = 0.06;  // iris model: motorConstant, momentConstant
  EquationErrorOptions ee;
  ee.actuator_map = gazeboMap();
  ProblemOptions po;
  po.free = {"k2", "kappa"};
  const Report r = Problem::equationError({gazeboLog()}, quad::presets::iris(), po, ee).solve().report;
  printReport("gazebo (b)", r);
  EXPECT_FALSE(r.rank_deficient) << r.text();
  EXPECT_TRUE(r.identifiability.empty()) << r.text();
  const double k2 = r.find("k2")->value, kappa = r.find("kappa")->value;
  EXPECT_LT(k2, kModelK2) << r.text();
  EXPECT_GT(k2, 0.94 * kModelK2) << r.text();
  EXPECT_LT(std::abs(kappa / kModelKappa - 1), 0.03) << r.text();
  EXPECT_LT(std::abs(kappa - kModelKappa), synthetic::kSigmas * r.find("kappa")->sigma) << r.text();
  // With the accelerometer's z bias free too, this flight (thrust near
  // hover throughout) cannot separate it from k2: said by name.
  po.free = {"k2", "kappa", "accel_bias"};
  const Report rb = Problem::equationError({gazeboLog()}, quad::presets::iris(), po, ee).solve().report;
  bool named = false;
  for (const std::string& v : rb.identifiability)
    named = named || (v.find("badly conditioned") != std::string::npos && v.find("k2") != std::string::npos &&
                      v.find("accel_bias_z") != std::string::npos);
  EXPECT_TRUE(named) << rb.text();
}

// NanoBench (a real Crazyflie 2.1 flight, PWM and battery voltage only)
// through the actuator map learned from the thrust stand, end to end: the
// stand's fit gives k2 and the map, the flight is read through its column
// map with that map, and its k2 is fitted by the equation error, jointly
// over the stretches where the vehicle is off the floor, at the two ends of
// the dataset's takeoff mass (0.027-0.034 kg, data/README). What is asserted
// is docs/identification.md's comparison ("Real data"), figure by figure:
// the flight is at its thrust limit (commanded to 1 m, it stays within
// 0.15 m of the floor with the PID's collective at its maximum and a motor
// at full duty, on a sagging battery), the stand's map and k2 predict the
// thrust of a vehicle a third heavier than the heaviest takeoff mass at the
// flight's inputs, and the in-flight k2 is well below the stand's at every
// plausible mass. Measured: setpoint 1 m in 90.5 % of the 4-28 s rows,
// collective at 65535 in all, a motor at full duty in 99.6 %, 3.05 V,
// 0.125 m at most above the resting height; off the floor 6 stretches,
// 1433 rows, 46.2 g held, k2 0.55 and 0.63 of the stand's at 27 and 34 g
// (figures printed below).
TEST(NanoBench, InFlightK2ThroughTheStandsMapIsBelowTheStandsAndTheFlightIsAtItsLimit) {
  const quad::VehicleParams cf = quad::presets::crazyflie2();
  ReadOptions ro;
  std::array<int, 4> spin{};
  for (std::size_t k = 0; k < 4; ++k) spin[k] = cf.rotors[k].spin;
  ro.vehicle_spin = spin;
  const std::string maps = std::string(LIEDYN_TEST_DATA_DIR) + "/maps/";
  const FlightData stand = readLogFile(test::sharedDataDir() + "/crazyflie21-thrust-stand/cf2.1-stock-prop.csv",
                                       ColumnMap::readFile(maps + "crazyflie21-thrust-stand.json"), ro);
  ProblemOptions po;
  po.free = {"k2"};
  const Solution st = Problem::thrustStand(stand, cf, po).solve();
  ASSERT_TRUE(st.actuator_map.has_value()) << st.report.text();
  const double k2_stand = st.report.find("k2")->value, sigma_stand = st.report.find("k2")->sigma;

  ColumnMap flight_map = ColumnMap::readFile(maps + "nanobench-cf21.json");
  flight_map.actuator_map = st.actuator_map->map;  // the map learned from the stand, not a copy
  flight_map.extra["collective"] = ColumnMap::Scalar{"pid_controller_cmd_thrust"};
  flight_map.extra["setpoint_z"] = ColumnMap::Scalar{"sp_ctrltarget_z"};
  const FlightData full =
      readLogFile(test::sharedDataDir() + "/nanobench-cf21/B6_linear_ramp_rep1.csv", flight_map, ro);
  // The resting height of the Vicon origin: the first half second, motors off.
  constexpr double kRestSeconds = 0.5;
  double rest_z = 0.0;
  std::size_t rest_n = 0;
  for (std::size_t i = 0; i < full.size() && full.t[i] < kRestSeconds; ++i, ++rest_n) rest_z += full.s_E[i].z();
  ASSERT_GT(rest_n, 10u);
  rest_z /= static_cast<double>(rest_n);
  constexpr double kFrom = 4.0, kTo = 28.0;  // [s] every motor turning (docs/identification.md)
  const FlightData d = cutWindow(full, kFrom, kTo);

  // 1. The flight at its limit, from the log alone.
  constexpr double kFullDuty = 65535.0;    // the PWM16 maximum, also the collective's
  constexpr double kCommandedZ = 0.9;      // [m] "at the 1 m setpoint" (the ramps at the ends are lower)
  std::size_t saturated = 0, collective_max = 0, at_setpoint = 0;
  double max_height = 0.0, mean_vbat = 0.0;
  const std::vector<double>& collective = d.extra.at("collective");
  const std::vector<double>& setpoint_z = d.extra.at("setpoint_z");
  for (std::size_t i = 0; i < d.size(); ++i) {
    saturated += d.command[i].maxCoeff() >= kFullDuty ? 1 : 0;
    collective_max += collective[i] >= kFullDuty ? 1 : 0;
    at_setpoint += setpoint_z[i] >= kCommandedZ ? 1 : 0;
    max_height = std::max(max_height, d.s_E[i].z() - rest_z);
    mean_vbat += d.battery_voltage[i] / static_cast<double>(d.size());
  }
  const auto fraction = [&](std::size_t k) { return static_cast<double>(k) / static_cast<double>(d.size()); };
  std::printf("NanoBench %.0f-%.0f s: %zu rows; setpoint >= %.1f m in %.1f %%, collective at %.0f in %.1f %%, a motor "
              "at full duty in %.1f %%; at most %.3f m above the resting height; battery %.3f V\n",
              kFrom, kTo, d.size(), kCommandedZ, 100 * fraction(at_setpoint), kFullDuty, 100 * fraction(collective_max),
              100 * fraction(saturated), max_height, mean_vbat);
  EXPECT_GT(fraction(at_setpoint), 0.85);     // measured 0.905
  EXPECT_GT(fraction(collective_max), 0.99);  // measured 1.000
  EXPECT_GT(fraction(saturated), 0.95);       // measured 0.996
  EXPECT_LT(max_height, 0.15);                // [m] measured 0.125, against the 1 m asked for
  EXPECT_LT(mean_vbat, 3.2);                  // [V] measured 3.05 (3.99 V before takeoff)

  // 2. The stretches off the floor (the accelerometer also feels the floor
  // where the vehicle touches it, 14 % of these rows), each trimmed at both
  // ends, as the logs of one joint fit.
  constexpr double kAirborne = 0.01;   // [m] above the resting height
  constexpr double kMinStretch = 1.5;  // [s] long enough for the differentiator and the torques
  constexpr double kTrim = 0.25;       // [s] off each end: the touch-down and lift-off transients
  std::vector<FlightData> airborne;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= d.size(); ++i) {
    const bool up = i < d.size() && d.s_E[i].z() - rest_z > kAirborne;
    if (up) continue;
    if (i > start && d.t[i - 1] - d.t[start] >= kMinStretch)
      airborne.push_back(cutWindow(d, d.t[start] + kTrim, d.t[i - 1] - kTrim));
    start = i + 1;
  }
  ASSERT_GE(airborne.size(), 3u);
  // What the stand's map and k2 predict there, as the weight it would hold.
  const ActuatorMap& map = *flight_map.actuator_map;
  double thrust = 0.0, force = 0.0;
  std::size_t rows = 0;
  for (const FlightData& a : airborne) {
    for (std::size_t i = 0; i < a.size(); ++i, ++rows) {
      for (int k = 0; k < 4; ++k) {
        const double w = std::max(0.0, map.evaluate(a.command[i](k), a.battery_voltage[i]));
        thrust += k2_stand * w * w;
      }
      force += a.specific_force_B[i].z();  // along 3^B [m/s^2]
    }
  }
  const double mass_held = thrust / force;  // [kg] the mass whose weight the predicted thrust holds
  constexpr double kHeaviestTakeoffMass = 0.034, kLightestTakeoffMass = 0.027;  // [kg], data/README
  std::printf("NanoBench off the floor: %zu stretches, %zu rows; the stand's map and k2 predict %.4f N, the thrust "
              "of a %.1f g vehicle\n",
              airborne.size(), rows, thrust / static_cast<double>(rows), 1e3 * mass_held);
  EXPECT_GT(mass_held, 1.25 * kHeaviestTakeoffMass);  // "a third beyond the heaviest": measured 1.36

  // 3. The in-flight k2 at both ends of the mass range, against the stand's.
  EquationErrorOptions ee;
  ee.actuator_map = flight_map.actuator_map;
  for (const double mass : {kLightestTakeoffMass, kHeaviestTakeoffMass}) {
    quad::VehicleParams v = st.vehicle;
    v.mass = mass;
    v.max_rotor_speed = 0.0;  // the map may exceed the preset's limit at full duty
    const Report r = Problem::equationError(airborne, v, po, ee).solve().report;
    const Estimate* k2 = r.find("k2");
    ASSERT_NE(k2, nullptr) << r.text();
    ASSERT_TRUE(k2->identifiable && std::isfinite(k2->sigma) && k2->sigma > 0) << r.text();
    std::printf("NanoBench in flight, mass %.1f g: k2 = %.4e +- %.2e (stand %.4e +- %.2e): %.2f of the stand's\n",
                1e3 * mass, k2->value, k2->sigma, k2_stand, sigma_stand, k2->value / k2_stand);
    EXPECT_LT(k2->value + 3 * std::hypot(k2->sigma, sigma_stand), k2_stand) << r.text();
  }
}

}  // namespace
}  // namespace liedyn::ident

#ifdef LIEDYN_CLI
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace liedyn::ident {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// `liedyn identify` on the Gazebo log: the map's actuator_map is evaluated
// in the equation error's residual, its coefficients are --free names, and
// the names are listed in --help and in the error for an unknown one.
TEST(IdentifyCommand, ActuatorMapCoefficientsAndMotorTauAreFreeNames) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "liedyn_identify_actuator";
  std::filesystem::create_directories(dir);
  const std::string base = std::string(LIEDYN_CLI) + " identify " + test::sharedDataDir() +
                           "/gazebo-iris-sim/quadrotor_model.csv --map " + LIEDYN_TEST_DATA_DIR +
                           "/maps/gazebo-iris-sim-actuator.json --vehicle iris";
  const std::string out = (dir / "out.txt").string(), err = (dir / "err.txt").string();
  ASSERT_EQ(std::system((base + " --free k2,kappa > " + out).c_str()), 0) << slurp(out);
  EXPECT_NE(slurp(out).find("rotor speeds from the commands through the actuator map"), std::string::npos)
      << slurp(out);
  ASSERT_EQ(std::system((base + " --free k2,kappa,actuator_c0,actuator_c1 > " + out).c_str()), 0);
  const std::string rd = slurp(out);
  EXPECT_NE(rd.find("rank-deficient: k2, actuator_c0, actuator_c1"), std::string::npos) << rd;
  ASSERT_EQ(std::system((base + " --free k2,kappa,motor_tau > " + out).c_str()), 0);
  EXPECT_NE(slurp(out).find("motor_tau"), std::string::npos) << slurp(out);
  EXPECT_NE(std::system((base + " --free k2,warp 2> " + err).c_str()), 0);
  for (const char* name : {"warp", "motor_tau", "actuator_c1"}) EXPECT_NE(slurp(err).find(name), std::string::npos) << slurp(err);
  ASSERT_EQ(std::system((std::string(LIEDYN_CLI) + " identify --help > " + out).c_str()), 0);
  for (const char* name : {"motor_tau", "actuator_c<k>", "--motor-lag"})
    EXPECT_NE(slurp(out).find(name), std::string::npos) << slurp(out);
}

}  // namespace
}  // namespace liedyn::ident
#endif
