#include <gtest/gtest.h>
#include <iostream>
#include <chrono>
#include "liedyn/ident/estimators.hpp"
#include "synthetic.hpp"

using namespace liedyn;
using namespace liedyn::ident;

// TEMPORARY stand-in until the readers' differentiator is merged: the
// model's exact domega/dt of the true log.
static std::vector<Eigen::Vector3d> exactWdot(const quad::VehicleParams& p, const quad::FlightLog& truth) {
  std::vector<Eigen::Vector3d> out;
  quad::Mixer mix(p);
  for (const auto& r : truth.rows) {
    Eigen::Vector4d c = quad::rotorThrusts(p, r.rotor_speed);
    Eigen::Vector4d w = mix.allocation() * c;
    Eigen::Vector3d J = p.inertia;
    Eigen::Vector3d om = r.omega_B;
    out.push_back(((w.tail<3>() - om.cross(J.cwiseProduct(om))).array() / J.array()).matrix());
  }
  return out;
}

TEST(Dev, EquationError) {
  for (auto p : {quad::presets::crazyflie2(), quad::presets::iris()}) {
    auto t0 = std::chrono::steady_clock::now();
    auto truth = synthetic::trueFlight(p, synthetic::Flight::kExcitation, 30.0);
    std::cout << "sim " << std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count() << " s\n";
    int sat = 0; for (auto& r : truth.rows) sat += r.saturated;
    std::cout << "saturated rows " << sat << " of " << truth.rows.size() << " rms pos err " << truth.rmsPositionError() << "\n";
    double maxyaw=0; for (auto& r: truth.rows) maxyaw = std::max(maxyaw, std::abs(r.omega_B.z()));
    std::cout << "max yaw rate " << maxyaw << "\n";
    auto d = synthetic::measuredFlight(truth, 3);
    auto wd = exactWdot(p, truth);
    EquationErrorOptions ee;
    ee.body_rate_derivative = [&](const std::vector<double>&, const std::vector<Eigen::Vector3d>&) { return wd; };
    quad::VehicleParams guess = p; guess.k2 *= 1.2; guess.k1 = guess.k2 * p.kappa() * 0.8;
    ProblemOptions po;
    auto prob = Problem::equationError({d}, guess, po, ee);
    auto s = prob.solve();
    std::cout << s.report.text();
  }
}
