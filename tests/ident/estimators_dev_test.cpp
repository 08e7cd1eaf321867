#include <gtest/gtest.h>
#include <iostream>
#include <chrono>
#include "liedyn/ident/estimators.hpp"
#include "liedyn/ident/column_map.hpp"
#include "synthetic.hpp"

using namespace liedyn;
using namespace liedyn::ident;

TEST(Dev, EquationError) {
  for (auto p : {quad::presets::crazyflie2()}) {
    auto truth = synthetic::trueFlight(p, synthetic::Flight::kExcitation, 30.0);
    if (getenv("NONOISE")) { auto d0 = fromFlightLog(truth, "truth"); EquationErrorOptions ee; ProblemOptions po; po.free={"k2","kappa"};
      std::cout << Problem::equationError({d0}, p, po, ee).solve().report.text(); }
    auto d = synthetic::measuredFlight(truth, 3);
    EquationErrorOptions ee;
    ee.smooth_regressors = !getenv("NOSMOOTH");
    if (getenv("M")) ee.differentiator.half_window = atoi(getenv("M"));
    if (getenv("ORD")) ee.differentiator.order = atoi(getenv("ORD"));
    quad::VehicleParams guess = p; guess.k2 *= 1.2; guess.k1 = guess.k2 * p.kappa() * 0.8;
    ProblemOptions po; po.free = {"k2", "kappa", "accel_bias"}; if (getenv("NOBIAS")) po.free = {"k2","kappa"}; if (getenv("TORQUEONLY")) po.free = {"k2","kappa","accel_bias","mass"};
    auto prob = Problem::equationError({d}, guess, po, ee);
    auto s = prob.solve();
    std::cout << s.report.text();
    std::cout << "truth k2 " << p.k2 << " kappa " << p.kappa() << "\n";
  }
}
TEST(Dev, DISABLED_Stand) {
  auto map = ColumnMap::readFile(LIEDYN_TEST_DATA_DIR "/maps/crazyflie21-thrust-stand.json");
  ReadOptions ro; ro.vehicle_spin = std::array<int,4>{-1,1,-1,1};
  auto d = readLogFile("/work/shared/data/crazyflie21-thrust-stand/cf2.1-stock-prop.csv", map, ro);
  ProblemOptions po; po.free = {"k2"};
  auto s = Problem::thrustStand(d, quad::presets::crazyflie2(), po).solve();
  std::cout << s.report.text();
}
TEST(Dev, DISABLED_OutputError) {
  for (auto p : {quad::presets::crazyflie2()}) {
    auto truth = synthetic::trueFlight(p, synthetic::Flight::kExcitation, 10.0);
    auto d = synthetic::measuredFlight(truth, 3);
    OutputErrorOptions oe;
    quad::VehicleParams guess = p; guess.k2 *= 1.02; guess.k1 = guess.k2 * p.kappa() * 0.97;
    ProblemOptions po; po.free = {"k2", "kappa", "gyro_bias"};
    auto prob = Problem::outputError({d}, guess, po, oe);
    auto s = prob.solve();
    std::cout << s.report.text();
    std::cout << "truth k2 " << p.k2 << " kappa " << p.kappa() << "\n";
  }
}
