// identify_from_log — k2 and kappa from a flight log, the pipeline of
// docs/identification.md: log -> FlightData -> problem -> solve -> report,
// equation error for the start, then output error by multiple shooting.
//
// Equations exercised:
//  - rotor thrust f_i = k2 phi_dot_i^2 and reaction torque tau_i = k1 phi_dot_i^2
//    with kappa = k1 / k2 (seed 001 eqs 3-6, seed 000 eq 5.3);
//  - the specific force along 3^B, (k2 / m) sum phi_dot_i^2 (seed 000 eq 5.11,
//    seed 001 eqs 47-49);
//  - the rotational equations J domega/dt = tau - omega x J omega (seed 000
//    eq 5.15d, with the gyroscopic term that seed 001's (50)-(52) drop,
//    docs/seed-errata.md), with domega/dt from a Savitzky-Golay differentiator.
//
// The log is made here so the truth is known: the Iris preset flies the
// `excitation` scenario (multisines on roll, pitch, yaw and collective; yaw
// is what makes kappa identifiable), the sensor model adds noise, and the
// log goes through the CSV writer and reader as a user's would. Replace the
// first block by quad::readCsvFile(path) (or ident::readLogFile with a column
// map for a foreign log) to run it on your own.
//
// Exits 1 unless the output error's k2 is within 0.5 % and kappa within 2 %
// of the truth (issue 8's bounds). It prints how many reported standard
// deviations the truth lies away but does not require 3: on this flight
// the reported sigma of k2 is too small for some noise seeds (seed 1: the
// truth 5.9 sigma away, k2 off by 0.14 %; seeds 2 and 3: 0.7 and 0.4 sigma),
// an open point of issue 8 (docs/identification.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "liedyn/ident/estimators.hpp"
#include "liedyn/ident/flight_data.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/quad/simulator.hpp"

using namespace liedyn;

namespace {
constexpr double kFlightSeconds = 12.0;  // enough for the output error (tests/ident)
constexpr double kStep = 0.002;           // RKMK4 step [s]
constexpr double kLogInterval = 0.01;     // 100 Hz, as the published datasets
constexpr double kK2Bound = 0.005, kKappaBound = 0.02, kSigmas = 3.0;  // issue 8
constexpr double kGuessFactor = 1.15;     // the fit starts 15 % off the truth
}  // namespace

int main() {
  // 1. A measured flight log, written and read back as CSV.
  const quad::VehicleParams truth = quad::presets::iris();
  const quad::ScenarioSetup s = quad::buildScenario("excitation", truth);
  const quad::FlightLog flown = quad::simulate(truth, quad::GeometricController(truth), s.trajectory, s.y0,
                                              kFlightSeconds, kStep, kLogInterval, Rkmk4{});
  const quad::SensorModel sensors = quad::realisticSensors(/*seed=*/1);
  const std::string path = (std::filesystem::temp_directory_path() / "liedyn_identify_example.csv").string();
  quad::measure(flown, sensors).writeCsvFile(path, {.lossless = true});
  const ident::FlightData data = ident::fromFlightLog(quad::readCsvFile(path), path);
  std::filesystem::remove(path);
  std::printf("log: %zu rows of %s flying '%s' (%.0f s), measured with realistic noise\n", data.size(),
              truth.name.c_str(), s.name.c_str(), kFlightSeconds);

  // 2. Equation error first (fast): mass, geometry and inertia known, k2
  //    and kappa free, starting 15 % off, and the accelerometer's bias (the
  //    sensor model draws one per flight, 0.05 m/s^2: left out, it would pass
  //    into k2 as 0.05 / 9.81 = 0.5 %). It is the output error's start.
  quad::VehicleParams guess = truth;
  guess.k2 = kGuessFactor * truth.k2;
  guess.k1 = truth.kappa() * guess.k2 / kGuessFactor;
  ident::ProblemOptions po;
  po.free = {"k2", "kappa", "accel_bias"};
  const ident::Solution ee = ident::Problem::equationError({data}, guess, po, ident::EquationErrorOptions{}).solve();
  std::printf("equation error: k2 = %.6g, kappa = %.6g (%d iterations)\n", ee.report.find("k2")->value,
              ee.report.find("kappa")->value, ee.report.iterations);

  // 3. Output error by multiple shooting (RKMK4 over 0.5 s windows from the
  //    logged states, driven by the logged rotor speeds), with the gyro bias.
  //    Residuals in position, attitude and body rate: the sensor model
  //    measures those and leaves the logged velocity exact, which as a
  //    channel would claim a precision no real log has.
  po.free = {"k2", "kappa", "gyro_bias"};
  ident::OutputErrorOptions oe;
  oe.integrator = "rkmk4";
  oe.use_velocity = false;
  const ident::Solution sol =
      ident::Problem::outputError({data}, ee.vehicle_valid ? ee.vehicle : guess, po, oe).solve();

  // 4. The report, and the check against the truth.
  std::printf("%s\n", sol.report.text().c_str());
  const ident::Estimate* k2 = sol.report.find("k2");
  const ident::Estimate* kappa = sol.report.find("kappa");
  if (k2 == nullptr || kappa == nullptr || !k2->identifiable || !kappa->identifiable) {
    std::printf("FAIL: k2 or kappa not estimated\n");
    return 1;
  }
  const double e_k2 = k2->value / truth.k2 - 1.0, e_kappa = kappa->value / truth.kappa() - 1.0;
  const double z_k2 = std::abs(k2->value - truth.k2) / k2->sigma;
  const double z_kappa = std::abs(kappa->value - truth.kappa()) / kappa->sigma;
  std::printf("truth k2 = %.6g, kappa = %.6g: errors %+.3f %% (%.1f sigma) and %+.3f %% (%.1f sigma)\n", truth.k2,
              truth.kappa(), 100 * e_k2, z_k2, 100 * e_kappa, z_kappa);
  const bool ok = std::abs(e_k2) <= kK2Bound && std::abs(e_kappa) <= kKappaBound;
  std::printf("%s: k2 within %.1f %%, kappa within %.0f %%\n", ok ? "OK" : "FAIL", 100 * kK2Bound,
              100 * kKappaBound);
  if (z_k2 > kSigmas || z_kappa > kSigmas)
    std::printf("note: the truth is more than %.0f reported sigma away (see the header)\n", kSigmas);
  return ok ? 0 : 1;
}
