// The equation-error estimator and the report on synthetic flights
// (tests/ident/synthetic.hpp): recovery of k2 and kappa with honest
// standard deviations, identifiability verdicts, robust loss, joint fits.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "liedyn/ident/estimators.hpp"
#include "../../src/ident/problem_impl.hpp"  // internal::BlockArena
#include "liedyn/quad/scenario_registry.hpp"
#include "synthetic.hpp"

namespace liedyn::ident {
namespace {

using synthetic::Flight;

using synthetic::kK2Bound;
using synthetic::kKappaBound;
using synthetic::kSigmas;
constexpr double kFlightSeconds = 30.0;

/// An initial guess off the truth by +15 % in k2 and -15 % in kappa (a
/// vehicle that still hovers within its rotor limit).
quad::VehicleParams offGuess(const quad::VehicleParams& truth) {
  quad::VehicleParams g = truth;
  g.k2 = 1.15 * truth.k2;
  g.k1 = 0.85 * truth.kappa() * g.k2;
  g.validate();
  return g;
}

Solution identify(const std::vector<FlightData>& logs, const quad::VehicleParams& guess, ProblemOptions po,
                  bool smooth = true, double rotor_noise = 0.0) {
  EquationErrorOptions ee;
  ee.smooth_regressors = smooth;
  ee.rotor_speed_relative_sigma = rotor_noise;
  return Problem::equationError(logs, guess, po, ee).solve();
}

struct Case {
  const char* vehicle;
  quad::VehicleParams (*preset)();
};
const Case kCases[] = {{"crazyflie2", &quad::presets::crazyflie2}, {"iris", &quad::presets::iris}};

void expectRecovered(const Report& r, const quad::VehicleParams& truth, const std::string& what) {
  const Estimate* k2 = r.find("k2");
  const Estimate* kappa = r.find("kappa");
  ASSERT_NE(k2, nullptr);
  ASSERT_NE(kappa, nullptr);
  EXPECT_TRUE(k2->identifiable && kappa->identifiable) << what << "\n" << r.text();
  EXPECT_LT(std::abs(k2->value / truth.k2 - 1), kK2Bound) << what << "\n" << r.text();
  EXPECT_LT(std::abs(kappa->value / truth.kappa() - 1), kKappaBound) << what << "\n" << r.text();
  EXPECT_LT(std::abs(k2->value - truth.k2), kSigmas * k2->sigma) << what << "\n" << r.text();
  EXPECT_LT(std::abs(kappa->value - truth.kappa()), kSigmas * kappa->sigma) << what << "\n" << r.text();
}

// Iris-size only: on the Crazyflie the equation error is biased (k2 -2.1 %,
// kappa +2.1 %, tens of sigma; docs/identification.md, "Results"): its roll
// and pitch torques are so small that 0.2 % rotor-speed noise in the
// regressors attenuates the slope (errors in variables), and the thrust
// channel cannot separate k2 from the accelerometer bias. The output error
// recovers both vehicles (estimators_output_error_test), and so does the
// equation error with the rotor-noise model or with the torque rows in
// rotor units (the two tests after this one).
TEST(EquationError, RecoversK2AndKappaOverSeedsOnIris) {
  for (const Case& c : {kCases[1]}) {
    const quad::VehicleParams truth = c.preset();
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      ProblemOptions po;
      po.free = {"k2", "kappa", "accel_bias"};
      const Solution s = identify({synthetic::measuredFlight(log, seed)}, offGuess(truth), po);
      expectRecovered(s.report, truth, std::string(c.vehicle) + " seed " + std::to_string(seed));
      EXPECT_TRUE(s.report.converged);
      EXPECT_TRUE(s.vehicle_valid);
      EXPECT_NEAR(s.vehicle.k2, s.report.find("k2")->value, 0.0);
    }
  }
}

/// Both vehicles, seeds 1-4, free k2, kappa, accel_bias, the options `ee`
/// (with the rotor-noise level of the seed's sensor model when `noise_model`):
/// the bounds hold, and check(report) on each.
template <typename Check>
void expectRecoveredOverSeeds(EquationErrorOptions ee, bool noise_model, const std::string& what, Check check) {
  for (const Case& c : kCases) {
    const quad::VehicleParams truth = c.preset();
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
    for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
      ProblemOptions po;
      po.free = {"k2", "kappa", "accel_bias"};
      if (noise_model) ee.rotor_speed_relative_sigma = synthetic::realisticSensors(seed).rotor_speed_relative_sigma;
      const Solution s = Problem::equationError({synthetic::measuredFlight(log, seed)}, offGuess(truth), po, ee).solve();
      expectRecovered(s.report, truth, std::string(c.vehicle) + " " + what + ", seed " + std::to_string(seed));
      EXPECT_TRUE(s.report.converged);
      check(s.report);
    }
  }
}

// Both vehicles, with the telemetry's noise level given (the sensor model's
// 0.2 %): the errors-in-variables correction (corrected least squares)
// removes the attenuation that biases the Crazyflie's torque rows.
TEST(EquationError, RecoversK2AndKappaOverSeedsOnBothVehiclesWithTheRotorNoiseModel) {
  expectRecoveredOverSeeds(EquationErrorOptions{}, true, "noise model", [](const Report& r) {
    EXPECT_NE(r.preprocessing.find("errors-in-variables"), std::string::npos) << r.preprocessing;
  });
}

// The torque rows in rotor units (reverse regression: the gyro-derived
// torque is the regressor, the telemetry's sum r_y u the measured side) need
// no rotor-noise model: both vehicles, four seeds.
TEST(EquationError, TorqueRowsInRotorUnitsRecoverBothVehiclesWithoutANoiseModel) {
  EquationErrorOptions rotor_units;
  rotor_units.torque_rows_in_rotor_units = true;
  expectRecoveredOverSeeds(rotor_units, false, "rotor units",
                           [](const Report& r) { EXPECT_EQ(r.channels[1].name, "roll_rotor_regressor"); });
  // The scaling null space survives the change of units.
  const quad::VehicleParams iris = quad::presets::iris();
  ProblemOptions po;
  po.free = {"k2", "mass", "Jxx", "Jyy", "Jzz"};
  EquationErrorOptions ee;
  ee.torque_rows_in_rotor_units = true;
  const Report r = Problem::equationError({synthetic::measuredFlight(synthetic::trueFlight(iris, Flight::kExcitation, 10.0), 5)},
                                          iris, po, ee)
                       .solve()
                       .report;
  EXPECT_TRUE(r.rank_deficient) << r.text();
  ee.compress = false;
  EXPECT_THROW(Problem::equationError({synthetic::measuredFlight(synthetic::trueFlight(iris, Flight::kHover, 1.0), 1)},
                                      iris, po, ee),
               InvalidArgument);
}

// Without the noise model the Crazyflie's k2 is attenuated (the bias the
// correction removes): the bounds fail, so the test above shows the
// correction matters.
TEST(EquationError, WithoutTheRotorNoiseModelTheCrazyflieIsBiased) {
  const quad::VehicleParams truth = quad::presets::crazyflie2();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  const Report r = identify({synthetic::measuredFlight(log, 1)}, offGuess(truth), po).report;
  EXPECT_LT(r.find("k2")->value / truth.k2 - 1, -kK2Bound) << r.text();
  EXPECT_GT(std::abs(r.find("k2")->value - truth.k2), kSigmas * r.find("k2")->sigma) << r.text();
}

// The compressed formulation (one p x p factor per log and channel) and one
// residual block per sample minimise the same cost: the same estimates and
// standard deviations.
TEST(EquationError, CompressedEqualsOneBlockPerSample) {
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, 10.0);
  const FlightData d = synthetic::measuredFlight(log, 3);
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias", "drag_z", "Jzz"};
  EquationErrorOptions ee;
  const Report compressed = Problem::equationError({d}, offGuess(truth), po, ee).solve().report;
  ee.compress = false;
  const Report per_sample = Problem::equationError({d}, offGuess(truth), po, ee).solve().report;
  ASSERT_EQ(compressed.estimates.size(), per_sample.estimates.size());
  EXPECT_EQ(compressed.residuals, per_sample.residuals);
  for (std::size_t i = 0; i < compressed.estimates.size(); ++i) {
    const Estimate &a = compressed.estimates[i], &b = per_sample.estimates[i];
    EXPECT_EQ(a.name, b.name);
    const double scale = std::max(std::abs(b.value), b.sigma);
    EXPECT_NEAR(a.value, b.value, 1e-6 * scale) << a.name;
    EXPECT_NEAR(a.sigma, b.sigma, 1e-6 * b.sigma) << a.name;
  }
  for (std::size_t c = 0; c < compressed.channels.size(); ++c)
    EXPECT_NEAR(compressed.channels[c].rms, per_sample.channels[c].rms, 1e-9 * per_sample.channels[c].rms);
  ee.rotor_speed_relative_sigma = 0.002;  // the correction needs the compressed form
  EXPECT_THROW(Problem::equationError({d}, truth, po, ee), InvalidArgument);
  ee.compress = true;
  ee.rotor_speed_relative_sigma = -1.0;
  EXPECT_THROW(Problem::equationError({d}, truth, po, ee), InvalidArgument);
}

TEST(EquationError, FigureEightExcitationAlsoRecovers) {
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitationFigureEight, kFlightSeconds);
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  expectRecovered(identify({synthetic::measuredFlight(log, 7)}, offGuess(truth), po).report, truth, "figure-eight");
}

TEST(EquationError, HoverLogReportsKappaUnidentifiable) {
  const quad::VehicleParams truth = quad::presets::crazyflie2();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kHover, 10.0);
  ProblemOptions po;
  po.free = {"k2", "kappa"};
  const Report r = identify({synthetic::measuredFlight(log, 4)}, offGuess(truth), po).report;
  const Estimate* kappa = r.find("kappa");
  ASSERT_NE(kappa, nullptr);
  EXPECT_FALSE(kappa->identifiable) << r.text();
  bool named = false;
  for (const std::string& s : r.identifiability) named = named || s.rfind("kappa", 0) == 0;
  EXPECT_TRUE(named) << r.text();
  EXPECT_NE(r.text().find("NOT IDENTIFIABLE"), std::string::npos);
  EXPECT_NE(r.json().find("\"identifiable\": false"), std::string::npos);
}

TEST(EquationError, ExcitedLogHasNoIdentifiabilityVerdict) {
  const quad::VehicleParams truth = quad::presets::crazyflie2();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
  ProblemOptions po;
  po.free = {"k2", "kappa"};
  const Report r = identify({synthetic::measuredFlight(log, 4)}, offGuess(truth), po).report;
  EXPECT_TRUE(r.identifiability.empty()) << r.text();
  EXPECT_FALSE(r.rank_deficient);
}

TEST(EquationError, K2AndMassWithInertiaFreeIsRankDeficientByName) {
  // Thrust and torque constants, mass and inertia scale together: the
  // translation sees k2/m, the rotation k2/J, so (k2, m, J) -> s (k2, m, J)
  // leaves every residual unchanged.
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, 10.0);
  ProblemOptions po;
  po.free = {"k2", "mass", "Jxx", "Jyy", "Jzz"};
  const Report r = identify({synthetic::measuredFlight(log, 5)}, truth, po).report;
  EXPECT_TRUE(r.rank_deficient) << r.text();
  ASSERT_FALSE(r.identifiability.empty());
  const std::string& v = r.identifiability.front();
  EXPECT_EQ(v.rfind("rank-deficient", 0), 0u) << v;
  for (const char* name : {"k2", "mass", "Jxx", "Jyy", "Jzz"}) {
    EXPECT_NE(v.find(name), std::string::npos) << v;
    EXPECT_FALSE(r.find(name)->identifiable) << name;
  }
}

TEST(EquationError, K2AndMassOnHoverIsBadlyConditioned) {
  // In hover the torques do not vary, so only k2/m is seen.
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kHover, 10.0);
  ProblemOptions po;
  po.free = {"k2", "mass"};
  const Report r = identify({synthetic::measuredFlight(log, 6)}, truth, po).report;
  // One verdict names the pair together and says what it is.
  bool flagged = false;
  for (const std::string& s : r.identifiability) {
    const bool kind = s.rfind("rank-deficient", 0) == 0 || s.rfind("badly conditioned", 0) == 0;
    flagged = flagged || (kind && s.find("k2") != std::string::npos && s.find("mass") != std::string::npos);
  }
  EXPECT_TRUE(flagged) << r.text();
}

/// 5 % of the samples with a gross error: one rotor's telemetry reads 1.3 to
/// 1.6 times its speed (a glitched eRPM frame).
/// `glitched`, when given, receives the number of samples glitched.
FlightData withOutliers(FlightData d, std::uint64_t seed, std::size_t* glitched = nullptr) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), scale(1.3, 1.6);
  std::uniform_int_distribution<int> rotor(0, 3);
  std::size_t n = 0;
  for (auto& w : d.rotor_speed)
    if (u(rng) < 0.05) {
      w(rotor(rng)) *= scale(rng);
      ++n;
    }
  if (glitched != nullptr) *glitched = n;
  return d;
}

// Both vehicles (Crazyflie-size and Iris-size); the regressors are not
// smoothed here, because the smoother would spread each glitch over its 11
// samples (55 % of the samples would then be contaminated, beyond any loss
// function). The robust loss is followed by the refit (robust-then-refit,
// EquationErrorOptions::refit_inliers, the default): the outliers are
// flagged at the robust estimate and the inliers fitted without a loss, so
// that the errors-in-variables correction (which assumes weights independent
// of the noise) is consistent again. Without the refit the Crazyflie misses
// the bound (k2 -1.9 %, 5.6 sigma: docs/identification.md, "The Crazyflie's
// robust equation error"), and without a loss the bounds fail on both.
TEST(EquationError, RobustLossHoldsTheBoundsWithOutliersAndNoLossDoesNot) {
  for (const Case& c : kCases) {
    const quad::VehicleParams truth = c.preset();
    const bool crazyflie = std::string(c.vehicle) == "crazyflie2";
    const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
    // Noise seed 11, glitch seed 99; on the Crazyflie also a second glitch
    // seed (7) and a second noise seed (12).
    std::vector<std::pair<std::uint64_t, std::uint64_t>> seeds = {{11, 99}};
    if (crazyflie) seeds.insert(seeds.end(), {{11, 7}, {12, 99}});
    for (const auto& [noise_seed, glitch_seed] : seeds) {
      const std::string what = std::string(c.vehicle) + " noise seed " + std::to_string(noise_seed) +
                               ", glitch seed " + std::to_string(glitch_seed);
      std::size_t glitched = 0;
      const FlightData clean = synthetic::measuredFlight(log, noise_seed);
      const FlightData d = withOutliers(clean, glitch_seed, &glitched);
      ProblemOptions po;
      po.free = {"k2", "kappa", "accel_bias"};
      // The telemetry's noise model (0.2 %) is given, as in the accuracy
      // tests: without smoothing its errors-in-variables bias is -0.2 % in k2
      // here, several sigma.
      const double noise = synthetic::realisticSensors(noise_seed).rotor_speed_relative_sigma;
      // The same fit on the log without the glitches: the glitches should
      // not move the result (measured: by at most 0.09 % of k2, 0.35 sigma).
      // Against least squares on the clean log the refit differs by up to
      // 1.5 sigma on the Iris (-0.05 % against +0.04 %), as the refit of the
      // clean log does: its 0.7 % rejected clean samples carry that much.
      po.loss = Loss::kCauchy;
      const Report reference = identify({clean}, offGuess(truth), po, false, noise).report;
      constexpr double kReferenceSigmas = 0.5;
      // Cauchy at its default scale and at c = 1 and 4; Huber at its default
      // (its robust fit alone is far off: -99.5 % on the Crazyflie, -3 % on
      // the Iris; the refit from there holds the bounds).
      for (const auto& [loss, scale] : {std::pair<Loss, double>{Loss::kCauchy, 0.0}, {Loss::kCauchy, 1.0},
                                        {Loss::kCauchy, 4.0}, {Loss::kHuber, 0.0}}) {
        po.loss = loss;
        po.loss_scale = scale;
        const Report r = identify({d}, offGuess(truth), po, false, noise).report;
        const std::string how = what + ", " + lossName(loss) + " c = " + std::to_string(scale);
        expectRecovered(r, truth, how);
        EXPECT_TRUE(r.converged) << how;
        // Every glitch is rejected, and few clean samples besides (measured:
        // 0.5 % of the clean samples on both vehicles, 5x the Gaussian 0.1 %).
        EXPECT_TRUE(r.refit) << how;
        EXPECT_GE(r.rejected_samples, glitched) << how << "\n" << r.text();
        EXPECT_LE(r.rejected_samples, glitched + r.samples / 100) << how << "\n" << r.text();
        EXPECT_EQ(r.rejected_residuals, 6 * r.rejected_samples) << how;  // pooled: the sample's 6 channels
        EXPECT_LT(std::abs(r.find("k2")->value - reference.find("k2")->value), kReferenceSigmas * r.find("k2")->sigma)
            << how << "\n" << r.text() << reference.text();
      }
    }
    const FlightData d = withOutliers(synthetic::measuredFlight(log, 11), 99);
    const double noise = synthetic::realisticSensors(11).rotor_speed_relative_sigma;
    ProblemOptions po;
    po.free = {"k2", "kappa", "accel_bias"};
    if (crazyflie) {
      // With one weight per sample in the robust start the bounds hold too,
      // at c = 1, 2.385, 4 (with Huber it does not: docs).
      EquationErrorOptions ee;
      ee.smooth_regressors = false;
      ee.rotor_speed_relative_sigma = noise;
      ee.robust_weight_per_sample = true;
      po.loss = Loss::kCauchy;
      for (double scale : {1.0, 2.385, 4.0}) {
        po.loss_scale = scale;
        expectRecovered(Problem::equationError({d}, offGuess(truth), po, ee).solve().report, truth,
                        "crazyflie per-sample weights, c = " + std::to_string(scale));
      }
      // Without the refit the robust fit misses the k2 bound (-1.9 %): the refit is what holds it.
      ee.robust_weight_per_sample = false;
      ee.refit_inliers = false;
      po.loss_scale = 0.0;
      const Report no_refit = Problem::equationError({d}, offGuess(truth), po, ee).solve().report;
      EXPECT_FALSE(no_refit.refit);
      EXPECT_GT(std::abs(no_refit.find("k2")->value / truth.k2 - 1), kK2Bound) << no_refit.text();
    }
    po.loss = Loss::kNone;
    po.loss_scale = 0.0;
    const Report plain = identify({d}, offGuess(truth), po, false, noise).report;
    EXPECT_FALSE(plain.refit);
    const Estimate* k2 = plain.find("k2");
    const bool within = std::abs(k2->value / truth.k2 - 1) < kK2Bound &&
                        std::abs(k2->value - truth.k2) < kSigmas * k2->sigma;
    EXPECT_FALSE(within) << c.vehicle << ": without a robust loss the outliers should break the k2 bounds\n"
                         << plain.text();
  }
}

// The refit's cutoff is the chi-square quantile of the pooled statistic
// (6 channels with the lateral rows, 4 without), and the report states the
// count in text and JSON.
TEST(EquationError, RefitCutoffIsTheChiSquareQuantileAndTheReportCountsTheRejected) {
  const quad::VehicleParams truth = quad::presets::iris();
  const FlightData d =
      withOutliers(synthetic::measuredFlight(synthetic::trueFlight(truth, Flight::kExcitation, 10.0), 3), 5);
  ProblemOptions po;
  po.loss = Loss::kCauchy;
  EquationErrorOptions ee;
  ee.smooth_regressors = false;
  // Published upper 0.001 points of chi-square (e.g. NIST/SEMATECH
  // e-Handbook, table 1.3.6.7.4): 22.458 for 6 degrees of freedom, 18.467 for 4.
  constexpr double kChi2Six = 22.458, kChi2Four = 18.467, kTableResolution = 5e-4;
  po.free = {"k2", "kappa", "accel_bias"};
  const Report six = Problem::equationError({d}, truth, po, ee).solve().report;
  EXPECT_NEAR(six.refit_cutoff, kChi2Six, kTableResolution);
  EXPECT_GT(six.rejected_samples, 0u);
  EXPECT_NE(six.text().find("samples rejected"), std::string::npos) << six.text();
  EXPECT_NE(six.json().find("\"rejected_samples\": " + std::to_string(six.rejected_samples)), std::string::npos)
      << six.json();
  EXPECT_NE(six.preprocessing.find("refitted without a loss"), std::string::npos) << six.preprocessing;
  po.free = {"k2", "kappa"};
  EXPECT_NEAR(Problem::equationError({d}, truth, po, ee).solve().report.refit_cutoff, kChi2Four, kTableResolution);
  // Per channel: |z| with P(|z| > cutoff) = 0.001 / 4 (Bonferroni), 3.6623.
  ee.refit_rule = EquationErrorOptions::RefitRule::kPerChannel;
  constexpr double kNormalFour = 3.6623;
  const Report per_channel = Problem::equationError({d}, truth, po, ee).solve().report;
  EXPECT_NEAR(per_channel.refit_cutoff, kNormalFour, 1e-4);
  EXPECT_LT(per_channel.rejected_residuals, 4 * per_channel.rejected_samples);
}

// The actuator-map path has its own refit (the same rule on its residuals):
// commands inverted exactly from glitched rotor speeds through a fixed
// affine map give the same rejected samples and estimates as those rotor
// speeds logged (no telemetry noise, so no errors-in-variables correction
// on either side).
TEST(EquationError, RefitOnTheActuatorMapPathEqualsTheRotorSpeedPath) {
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, 10.0);
  FlightData speeds = synthetic::measuredFlight(log, 2);
  for (std::size_t i = 0; i < speeds.size(); ++i) speeds.rotor_speed[i] = log.rows[i].rotor_speed;
  speeds = withOutliers(speeds, 17);
  // |phi_dot| = c0 + c1 (pwm - 1000) / 1000 with c0 a tenth of the hover
  // speed and pwm 1500 hovering (the shape of estimators_actuator_test's map).
  const double hover = std::sqrt(truth.mass * 9.80665 / (4.0 * truth.k2));
  ActuatorMap map;
  map.coefficients = {0.1 * hover, 0.9 * hover / 0.5};
  map.free = {false, false};
  map.command_offset = 1000.0;
  map.command_scale = 1000.0;
  FlightData commands = speeds;
  commands.command.resize(speeds.size());
  for (std::size_t i = 0; i < speeds.size(); ++i)
    for (int k = 0; k < 4; ++k)
      commands.command[i](k) = map.command_offset + map.command_scale *
                                                        (std::abs(speeds.rotor_speed[i](k)) - map.coefficients[0]) /
                                                        map.coefficients[1];
  commands.rotor_speed.clear();
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  po.loss = Loss::kCauchy;
  EquationErrorOptions ee;
  ee.smooth_regressors = false;
  const Report a = Problem::equationError({speeds}, offGuess(truth), po, ee).solve().report;
  ee.actuator_map = map;
  const Report b = Problem::equationError({commands}, offGuess(truth), po, ee).solve().report;
  EXPECT_TRUE(a.refit && b.refit);
  EXPECT_GT(a.rejected_samples, 0u);
  EXPECT_EQ(a.rejected_samples, b.rejected_samples);
  EXPECT_EQ(a.rejected_residuals, b.rejected_residuals);
  EXPECT_DOUBLE_EQ(a.refit_cutoff, b.refit_cutoff);
  for (const char* name : {"k2", "kappa"}) {
    EXPECT_NEAR(a.find(name)->value, b.find(name)->value, 1e-6 * std::abs(a.find(name)->value)) << name;
    EXPECT_NEAR(a.find(name)->sigma, b.find(name)->sigma, 1e-4 * a.find(name)->sigma) << name;
  }
  expectRecovered(b, truth, "actuator map, cauchy then refit");
}

// Why the Crazyflie's robust fit misses the bound (docs/identification.md,
// "Results"): on its log WITHOUT glitches, the per-channel Cauchy weights
// with the errors-in-variables correction bias k2 upwards, the more the
// smaller the loss scale c. The weights fall with |r_i|, which grows with
// the sample's rotor-speed noise e_i, so sum w_i e_i^2 < sum w_i var_i: the
// correction (corrected least squares, which assumes weights independent
// of the noise) over-subtracts. One weight per sample from all channels
// (robust_weight_per_sample) depends far less on one channel's noise and
// removes that bias; with the glitches it does not hold the bound either
// (measured, docs).
TEST(EquationError, CrazyflieCauchyWithTheNoiseCorrectionIsBiasedByTheLossScale) {
  const quad::VehicleParams truth = quad::presets::crazyflie2();
  const quad::FlightLog log = synthetic::trueFlight(truth, Flight::kExcitation, kFlightSeconds);
  const FlightData clean = synthetic::measuredFlight(log, 11);
  const double noise = synthetic::realisticSensors(11).rotor_speed_relative_sigma;
  const auto k2Error = [&](double scale, bool per_sample) {
    ProblemOptions po;
    po.free = {"k2", "kappa", "accel_bias"};
    po.loss = Loss::kCauchy;
    po.loss_scale = scale;
    EquationErrorOptions ee;
    ee.smooth_regressors = false;
    ee.rotor_speed_relative_sigma = noise;
    ee.robust_weight_per_sample = per_sample;
    ee.refit_inliers = false;  // the reweighting alone, whose bias this measures
    const Report r = Problem::equationError({clean}, offGuess(truth), po, ee).solve().report;
    std::printf("crazyflie clean, Cauchy c = %.3f, %s: k2 %+.3f %% (%.1f sigma)\n", scale,
                per_sample ? "per sample" : "per channel", 100 * (r.find("k2")->value / truth.k2 - 1),
                (r.find("k2")->value - truth.k2) / r.find("k2")->sigma);
    return r.find("k2")->value / truth.k2 - 1;
  };
  constexpr double kCauchyDefault = 2.385;  // 95 % efficiency at the normal
  const double e1 = k2Error(1.0, false), e2 = k2Error(kCauchyDefault, false), e4 = k2Error(4.0, false);
  EXPECT_GT(e1, e2);
  EXPECT_GT(e2, e4);
  EXPECT_GT(e1, 4 * kK2Bound);  // +2.3 %
  EXPECT_LT(std::abs(e4), kK2Bound);
  for (double c : {1.0, kCauchyDefault, 4.0}) EXPECT_LT(std::abs(k2Error(c, true)), kK2Bound) << c;
}

// The parameter blocks' storage (src/ident/problem_impl.hpp): one buffer,
// handed out in declaration order, so that Ceres' address order of the
// blocks (ceres::Covariance, the Schur ordering) is the declaration order in
// every process whatever its heap; too small a reservation is a logic error.
TEST(BlockArena, HandsOutAscendingContiguousBlocksInDeclarationOrder) {
  internal::BlockArena arena;
  arena.reserve(1 + 7 + 6);
  double* a = arena.allocate(1, 2.5);
  double* pose = arena.allocate(7);
  double* vel = arena.allocate(6, -1.0);
  EXPECT_EQ(pose, a + 1);
  EXPECT_EQ(vel, pose + 7);
  EXPECT_EQ(*a, 2.5);
  EXPECT_EQ(pose[6], 0.0);
  EXPECT_EQ(vel[5], -1.0);
  EXPECT_EQ(arena.used(), 14u);
  EXPECT_THROW(arena.allocate(1), std::logic_error);
  EXPECT_THROW(arena.reserve(3), std::logic_error);
}

TEST(EquationError, JointFitOverTwoLogsTightensSigma) {
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::FlightLog a = synthetic::trueFlight(truth, Flight::kExcitation, 15.0);
  const quad::FlightLog b = synthetic::trueFlight(truth, Flight::kExcitationFigureEight, 15.0);
  ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  const FlightData da = synthetic::measuredFlight(a, 21), db = synthetic::measuredFlight(b, 22);
  const Report ra = identify({da}, offGuess(truth), po).report;
  const Report rb = identify({db}, offGuess(truth), po).report;
  const Report rj = identify({da, db}, offGuess(truth), po).report;
  for (const char* name : {"k2", "kappa"}) {
    EXPECT_LT(rj.find(name)->sigma, ra.find(name)->sigma) << rj.text();
    EXPECT_LT(rj.find(name)->sigma, rb.find(name)->sigma) << rj.text();
  }
  // Per-log nuisance parameters, shared constants.
  EXPECT_NE(rj.find("accel_bias_z[log 1]"), nullptr);
  EXPECT_NE(rj.find("accel_bias_z[log 2]"), nullptr);
  EXPECT_EQ(rj.sources.size(), 2u);
  // The bounds hold; the truth is 3.6 sigma off in k2 here (the sigma of a
  // joint fit is tighter than the model errors of the equation error:
  // docs/identification.md), so the 3-sigma check is not made.
  EXPECT_LT(std::abs(rj.find("k2")->value / truth.k2 - 1), kK2Bound) << rj.text();
  EXPECT_LT(std::abs(rj.find("kappa")->value / truth.kappa() - 1), kKappaBound) << rj.text();
  // With the torque rows in rotor units (no attenuation by the telemetry's
  // noise) the joint fit also has the truth within 3 sigma (k2 -0.16 %,
  // 2.1 sigma; kappa +0.31 %, 2.7 sigma).
  EquationErrorOptions ee;
  ee.torque_rows_in_rotor_units = true;
  expectRecovered(Problem::equationError({da, db}, offGuess(truth), po, ee).solve().report, truth,
                  "joint, rotor units");
}

TEST(EquationError, BadInputIsAClearError) {
  const quad::VehicleParams truth = quad::presets::crazyflie2();
  FlightData d = synthetic::measuredFlight(synthetic::trueFlight(truth, Flight::kHover, 1.0), 1);
  ProblemOptions po;
  po.free = {"k2", "nonsense"};
  EXPECT_THROW(identify({d}, truth, po), InvalidArgument);
  po.free = {"k2"};
  FlightData no_rotors = d;
  no_rotors.rotor_speed.clear();
  try {
    identify({no_rotors}, truth, po);
    ADD_FAILURE() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("rotor_speed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(identify({}, truth, po), InvalidArgument);
  EXPECT_THROW(lossFromName("l1"), InvalidArgument);
  EXPECT_THROW(methodFromName("magic"), InvalidArgument);
}

}  // namespace
}  // namespace liedyn::ident

namespace liedyn::ident {
namespace {

// The excitation scenario stays (nearly) inside the rotor limits of every
// preset and moves the yaw: the mixer saturates in under 2 % of the rows
// (the multisine's worst-case peak is within the budget; the feedback on top
// of it is not), and the yaw rate reaches well above the hover's zero.
TEST(Excitation, StaysInsideRotorLimitsAndExcitesYaw) {
  ASSERT_GE(quad::vehiclePresets().size(), 3u);
  for (const quad::VehiclePresetInfo& c : quad::vehiclePresets()) {
    const std::string vehicle(c.name);
    const quad::VehicleParams p = c.make();
    const quad::FlightLog log = synthetic::trueFlight(p, Flight::kExcitation, kFlightSeconds);
    std::size_t saturated = 0;
    double max_yaw_rate = 0.0;
    for (const quad::LogRow& r : log.rows) {
      saturated += r.saturated ? 1 : 0;
      max_yaw_rate = std::max(max_yaw_rate, std::abs(r.omega_B.z()));
      if (p.max_rotor_speed > 0) {
        EXPECT_LE(r.rotor_speed.cwiseAbs().maxCoeff(), p.max_rotor_speed * (1 + 1e-12));
      }
    }
    EXPECT_LT(static_cast<double>(saturated) / static_cast<double>(log.rows.size()), 0.02) << vehicle;
    EXPECT_GT(max_yaw_rate, 0.5) << vehicle;
  }
  EXPECT_THROW(quad::scenarios::excitation(quad::presets::iris(), Eigen::Vector3d::Zero(),
                                           quad::scenarios::ExcitationOptions{.authority_fraction = 0.9}),
               InvalidArgument);
}

}  // namespace
}  // namespace liedyn::ident
