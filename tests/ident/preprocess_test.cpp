// Windowing, resampling and the Savitzky-Golay differentiator (Savitzky &
// Golay 1964); the actuator-map schema; FlightDataSet's validation.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ident/ident_test_support.hpp"
#include "liedyn/ident/actuator_map.hpp"
#include "liedyn/ident/flight_data_set.hpp"
#include "liedyn/ident/preprocess.hpp"

namespace liedyn::ident {
namespace {

FlightData uniform(std::size_t n, double h, double t0 = 0.0) {
  FlightData d;
  d.source = "synthetic";
  for (std::size_t i = 0; i < n; ++i) d.t.push_back(t0 + static_cast<double>(i) * h);
  return d;
}

// ---- Savitzky-Golay

// The filter is exact for polynomials of degree <= order, at every sample
// including the ends (where the window is shifted, not shortened).
TEST(SavitzkyGolay, ExactOnPolynomialsOfItsOrder) {
  for (int order : {1, 2, 3, 4, 5})
    for (int m : {order / 2 + 1, 4, 7}) {
      if (order > 2 * m) continue;
      const double h = 0.01;
      const std::size_t n = 60;
      std::vector<double> t(n);
      Eigen::MatrixXd x(static_cast<Eigen::Index>(n), 1), dx(static_cast<Eigen::Index>(n), 1);
      for (std::size_t i = 0; i < n; ++i) {
        t[i] = 0.3 + static_cast<double>(i) * h;
        double p = 0, dp = 0;
        for (int j = 0; j <= order; ++j) {
          const double c = 1.0 + 0.5 * j;  // p(t) = sum (1 + j/2) t^j
          p += c * std::pow(t[i], j);
          if (j > 0) dp += c * j * std::pow(t[i], j - 1);
        }
        x(static_cast<Eigen::Index>(i), 0) = p;
        dx(static_cast<Eigen::Index>(i), 0) = dp;
      }
      const Eigen::MatrixXd d = savitzkyGolayDerivative(t, x, {m, order});
      const double err = (d - dx).cwiseAbs().maxCoeff() / dx.cwiseAbs().maxCoeff();
      // Round-off only: the weights grow like 1/h, the data are O(1).
      EXPECT_LT(err, 1e-9) << "order " << order << ", m " << m;
      // One degree more is not exact (the test can fail).
      if (order <= 3) {
        Eigen::MatrixXd y = x, dy = dx;
        for (std::size_t i = 0; i < n; ++i) {
          y(static_cast<Eigen::Index>(i), 0) += 50.0 * std::pow(t[i], order + 1);
          dy(static_cast<Eigen::Index>(i), 0) += 50.0 * (order + 1) * std::pow(t[i], order);
        }
        const Eigen::MatrixXd e = savitzkyGolayDerivative(t, y, {m, order});
        EXPECT_GT((e - dy).cwiseAbs().maxCoeff() / dy.cwiseAbs().maxCoeff(), 1e-7) << order << " " << m;
      }
    }
}

// The classic 5-point quadratic derivative weights of Savitzky & Golay's
// tables: (-2, -1, 0, 1, 2) / 10.
TEST(SavitzkyGolay, KnownWeights) {
  const std::vector<double> w = savitzkyGolayWeights(2, 2, 1, 0);
  const std::vector<double> expected = {-0.2, -0.1, 0.0, 0.1, 0.2};
  for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(w[k], expected[k], 1e-14);
  // Smoothing (derivative 0), 5-point quadratic: (-3, 12, 17, 12, -3) / 35.
  const std::vector<double> s = savitzkyGolayWeights(2, 2, 0, 0);
  const std::vector<double> smooth = {-3 / 35.0, 12 / 35.0, 17 / 35.0, 12 / 35.0, -3 / 35.0};
  for (std::size_t k = 0; k < 5; ++k) EXPECT_NEAR(s[k], smooth[k], 1e-14);
}

// On sin(w t) the interior error of the symmetric filter is bounded by
// C (w h)^(order+1) w for even order+1; measured, the bound with C = 1 holds
// and the error falls by about 2^4 when h halves (order 3).
TEST(SavitzkyGolay, SinusoidErrorBound) {
  const double w = 2.0 * std::numbers::pi * 2.0;  // 2 Hz, like a flight's attitude motion
  double previous = 0;
  for (double h : {0.01, 0.005, 0.0025}) {
    const std::size_t n = static_cast<std::size_t>(2.0 / h);
    std::vector<double> t(n);
    Eigen::MatrixXd x(static_cast<Eigen::Index>(n), 1);
    for (std::size_t i = 0; i < n; ++i) {
      t[i] = static_cast<double>(i) * h;
      x(static_cast<Eigen::Index>(i), 0) = std::sin(w * t[i]);
    }
    const int m = 5, order = 3;
    const Eigen::MatrixXd d = savitzkyGolayDerivative(t, x, {m, order});
    double err = 0;
    for (std::size_t i = static_cast<std::size_t>(m); i + static_cast<std::size_t>(m) < n; ++i)
      err = std::max(err, std::abs(d(static_cast<Eigen::Index>(i), 0) - w * std::cos(w * t[i])));
    const double bound = std::pow(w * h * m, order + 1) * w;
    EXPECT_LT(err, bound) << "h = " << h;
    if (previous > 0) {
      EXPECT_NEAR(previous / err, 16.0, 2.0) << "h = " << h;
    }
    previous = err;
  }
}

TEST(SavitzkyGolay, ErrorsAndTheDerivativesOfAFlightData) {
  FlightData d = uniform(40, 0.01);
  for (double t : d.t) {
    d.omega_B.emplace_back(t, t * t, 1.0);
    d.v_E.emplace_back(std::sin(t), 0.0, -t);
  }
  const Derivatives der = differentiate(d, {3, 2});
  ASSERT_EQ(der.omega_dot_B.size(), 40u);
  EXPECT_NEAR(der.omega_dot_B[10].x(), 1.0, 1e-10);
  EXPECT_NEAR(der.omega_dot_B[10].y(), 2.0 * d.t[10], 1e-10);
  EXPECT_NEAR(der.v_dot_E[20].z(), -1.0, 1e-10);
  EXPECT_NEAR(der.window_s, 0.06, 1e-12);
  test::expectInvalid([&] { (void)differentiate(d, {30, 2}); }, "shorter than the window of 61");
  test::expectInvalid([&] { (void)differentiate(d, {3, 7}); }, "1 <= order <= 2 half_window");
  FlightData g = d;
  g.t[7] += 0.004;
  test::expectInvalid([&] { (void)differentiate(g, {3, 2}); }, "not uniform at sample 7");
}

// ---- window and resampling

TEST(Preprocess, CutWindowKeepsEverySignal) {
  FlightData d = uniform(11, 0.1);
  for (double t : d.t) {
    d.battery_voltage.push_back(4.0 - t);
    d.q_EB.push_back(Eigen::Quaterniond::Identity());
  }
  d.extra["landed"] = std::vector<double>(11, 0.0);
  const FlightData w = cutWindow(d, 0.25, 0.75);
  EXPECT_EQ(w.t, (std::vector<double>{d.t[3], d.t[4], d.t[5], d.t[6], d.t[7]}));
  EXPECT_EQ(w.battery_voltage.size(), 5u);
  EXPECT_EQ(w.battery_voltage[0], d.battery_voltage[3]);
  EXPECT_EQ(w.extra.at("landed").size(), 5u);
  EXPECT_FALSE(w.has(Signal::kPosition));
  test::expectInvalid([&] { (void)cutWindow(d, 0.7, 0.25); }, "is not an interval");
  test::expectInvalid([&] { (void)cutWindow(d, 5.0, 6.0); }, "holds 0 samples");
}

TEST(Preprocess, ResampleLinearAndSlerp) {
  FlightData d;
  d.source = "irregular";
  d.t = {0.0, 0.013, 0.021, 0.05, 0.1};
  for (double t : d.t) {
    d.s_E.emplace_back(2.0 * t, -t, 1.0);  // linear: interpolation is exact
    // A constant rotation rate about z: slerp is exact.
    d.q_EB.emplace_back(Eigen::AngleAxisd(3.0 * t, Eigen::Vector3d::UnitZ()));
  }
  const FlightData r = resampleUniform(d, 100.0);
  ASSERT_EQ(r.size(), 11u);
  for (std::size_t i = 0; i < r.size(); ++i) {
    EXPECT_NEAR(r.t[i], 0.01 * static_cast<double>(i), 1e-15);
    EXPECT_NEAR(r.s_E[i].x(), 2.0 * r.t[i], 1e-14);
    const Eigen::Quaterniond q(Eigen::AngleAxisd(3.0 * r.t[i], Eigen::Vector3d::UnitZ()));
    EXPECT_LT(r.q_EB[i].angularDistance(q), 1e-12);
  }
  EXPECT_NE(r.metadata.at("resampling").find("slerp"), std::string::npos);
  test::expectInvalid([&] { (void)resampleUniform(d, -1.0); }, "must be finite and positive");
}

// ---- actuator map

TEST(ActuatorMapSchema, ParsesEvaluatesAndRoundTrips) {
  const ActuatorMap m = ActuatorMap::fromJson(
      R"({"output": "rotor_speed", "coefficients": [100, 2000, -300], "free": [false, true, true],
          "command_scale": 65535, "voltage": "scale_output"})",
      "act.json");
  const double u = 32768.0 / 65535.0;
  EXPECT_NEAR(m.evaluate(32768.0, 4.0), 4.0 * (100 + 2000 * u - 300 * u * u), 1e-9);
  EXPECT_TRUE(m.needsVoltage());
  EXPECT_EQ(m.free, (std::vector<bool>{false, true, true}));
  const ActuatorMap back = ActuatorMap::fromJson(m.toJson(), "round trip");
  EXPECT_EQ(back.coefficients, m.coefficients);
  EXPECT_EQ(back.free, m.free);
  EXPECT_EQ(back.command_scale, m.command_scale);
  EXPECT_EQ(back.voltage, m.voltage);
  // scale_input: p(u V); thrust output.
  const ActuatorMap t = ActuatorMap::fromJson(
      R"({"output": "thrust", "coefficients": [0, 0, 1], "voltage": "scale_input", "free": true})", "t.json");
  EXPECT_DOUBLE_EQ(t.evaluate(0.5, 4.0), 4.0);
  EXPECT_EQ(t.output, ActuatorMap::Output::kThrust);
  auto bad = [](const std::string& json, const std::string& needle) {
    test::expectInvalid([&] { (void)ActuatorMap::fromJson(json, "a.json"); }, needle);
  };
  bad(R"({"coefficients": [1]})", "'actuator_map.output' is required");
  bad(R"({"output": "rpm", "coefficients": [1]})", "must be \"rotor_speed\" or \"thrust\"");
  bad(R"({"output": "thrust", "coefficients": []})", "must list at least c_0");
  bad(R"({"output": "thrust", "coefficients": [1, 2], "free": [true]})", "one boolean per coefficient (2)");
  bad(R"({"output": "thrust", "coefficients": [1], "command_scale": 0})", "must not be zero");
  bad(R"({"output": "thrust", "coefficients": [1], "voltag": "none"})", "'actuator_map.voltag' is not a known key");
}

// ---- several logs

TEST(FlightDataSetTest, Validation) {
  FlightDataSet set;
  set.vehicle = "crazyflie2";
  test::expectInvalid([&] { set.validate(); }, "no logs");
  FlightData a = uniform(5, 0.1);
  a.source = "flight1.csv";
  a.omega_B.assign(5, Eigen::Vector3d::Zero());
  set.add(a);
  FlightData b = a;
  test::expectInvalid([&] {
    FlightDataSet s2 = set;
    s2.logs.push_back(b);
    s2.validate();
  }, "two logs are named 'flight1.csv'");
  b.source = "flight2.csv";
  b.omega_B.clear();
  set.add(b);
  set.validate();
  EXPECT_EQ(set.totalSamples(), 10u);
  test::expectInvalid([&] { set.require({Signal::kBodyRate}, "equation error"); },
                      "flight2.csv: the equation error needs body_rate, which is missing");
  FlightData bad = uniform(3, 0.1);
  bad.source = "bad";
  bad.battery_voltage = {1.0, 2.0};
  test::expectInvalid([&] { set.add(bad); }, "battery_voltage has 2 samples, time has 3");
}

}  // namespace
}  // namespace liedyn::ident
