// Controllers and scenarios: the Riccati solver, the LQR closed loop, and
// both controllers flying the circle, the figure-eight, a step and the
// square, with the RMS tracking errors bounded; the flight log.
#include <cmath>
#include <limits>
#include <vector>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "liedyn/integrate/adaptive.hpp"
#include "liedyn/integrate/baselines/euler_angles.hpp"
#include "liedyn/integrate/baselines/quaternion.hpp"
#include "liedyn/integrate/baselines/rotation_matrix.hpp"
#include "liedyn/integrate/commutator_free.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/integrate/variational.hpp"
#include "liedyn/core/random.hpp"
#include "liedyn/compare/flight.hpp"  // the by-name flights, compiled once in liedyn::compare
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/riccati.hpp"
#include "liedyn/quad/scenarios.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/quad/simulator.hpp"
#include "support/numerics.hpp"

namespace liedyn::quad {
namespace {

using Vec3 = Eigen::Vector3d;

State<SO3xR3d, 6> restAt(const Vec3& s) { return {SO3xR3d(SO3d(), s), Vector6::Zero()}; }

TEST(Riccati, SolvesTheEquationAndStabilises) {
  const VehicleParams p = presets::hummingbird();
  const LinearModel lm = hoverLinearization(p, 0.3);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(12, 12), R = Eigen::MatrixXd::Identity(4, 4);
  const RiccatiSolution sol = solveCare(lm.A, lm.B, Q, R);
  const double scale = sol.P.cwiseAbs().maxCoeff();
  EXPECT_LT(sol.residual, 1e-9 * scale) << "iterations " << sol.iterations;
  EXPECT_LT((sol.P - sol.P.transpose()).norm(), 1e-9 * scale);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(sol.P).eigenvalues().minCoeff(), 0.0);
  const Eigen::VectorXcd ev = (lm.A - lm.B * sol.K).eigenvalues();
  for (Eigen::Index i = 0; i < ev.size(); ++i) EXPECT_LT(ev(i).real(), 0.0);
  // a scalar case with a closed form: a = 1, b = 1, q = 1, r = 1 -> p = 1 + sqrt(2)
  const RiccatiSolution s1 = solveCare(Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 1.0),
                                       Eigen::MatrixXd::Constant(1, 1, 1.0), Eigen::MatrixXd::Constant(1, 1, 1.0));
  EXPECT_NEAR(s1.P(0, 0), 1 + std::sqrt(2.0), 1e-12);
}

TEST(Riccati, BadInputIsRejected) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2), B = Eigen::MatrixXd::Identity(2, 1);
  EXPECT_THROW(solveCare(A, B, Eigen::MatrixXd::Identity(2, 2), -Eigen::MatrixXd::Identity(1, 1)),
               InvalidArgument);
  EXPECT_THROW(solveCare(A, B, Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Identity(1, 1)),
               InvalidArgument);
  // an uncontrollable unstable mode: no stabilising solution
  Eigen::MatrixXd Bu(2, 1);
  Bu << 1, 0;
  // is bad input, so InvalidArgument (it was IntegrationError: nothing is integrated)
  EXPECT_THAT(test::messageOf<InvalidArgument>([&] {
                solveCare(A, Bu, Eigen::MatrixXd::Identity(2, 2), Eigen::MatrixXd::Identity(1, 1));
              }),
              ::testing::HasSubstr("stabilisable"));
}

TEST(Riccati, IndefiniteOrAsymmetricWeightsAreRejectedUpFrontByName) {
  const auto messageOf = [](const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
                            const Eigen::MatrixXd& R) {
    return test::messageOf<InvalidArgument>([&] { solveCare(A, B, Q, R); });
  };
  const Eigen::MatrixXd I2 = Eigen::MatrixXd::Identity(2, 2), I1 = Eigen::MatrixXd::Identity(1, 1);
  // the case: A = -I, Q = -0.01 I used to return P with eigenvalue -5e-3
  EXPECT_THAT(messageOf(-I2, I2, -0.01 * I2, I2), ::testing::HasSubstr("Q is not positive semidefinite"));
  // an indefinite Q used to be "not stabilisable or detectable"
  const Eigen::MatrixXd Q_indef = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  const std::string m = messageOf(I2, I2, Q_indef, I2);
  EXPECT_THAT(m, ::testing::HasSubstr("Q is not positive semidefinite"));
  EXPECT_THAT(m, ::testing::HasSubstr("-1"));
  EXPECT_THAT(m, ::testing::Not(::testing::HasSubstr("stabilisable")));
  // R indefinite, R singular, R or Q asymmetric: named
  EXPECT_THAT(messageOf(I2, I2, I2, Q_indef), ::testing::HasSubstr("R is not positive definite"));
  EXPECT_THAT(messageOf(I2, I2, I2, Eigen::Vector2d(1.0, 0.0).asDiagonal()),
              ::testing::HasSubstr("R is not positive definite"));
  Eigen::MatrixXd asym = I2;
  asym(0, 1) = 0.5;
  EXPECT_THAT(messageOf(I2, I2, asym, I2), ::testing::HasSubstr("Q is not symmetric"));
  EXPECT_THAT(messageOf(I2, I2, I2, asym), ::testing::HasSubstr("R is not symmetric"));
  // a semidefinite Q (a zero eigenvalue) is a valid weight: A = -1 is stable,
  // q = 0 gives P = 0
  const RiccatiSolution s = solveCare(-I1, I1, Eigen::MatrixXd::Zero(1, 1), I1);
  EXPECT_NEAR(s.P(0, 0), 0.0, 1e-12);
}

// Bound: the circle is 1 m in radius at 0.5 rad/s (0.5 m/s, 0.25 m/s^2).
// The LQR tracks it on a linear model whose attitude feed-forward is exact to
// first order in the tilt (0.025 rad here), the geometric controller without
// the Omega_d feed-forward; both leave a lag set by the reference's jerk
// (0.125 m/s^3) over the position bandwidth squared (~4 rad^2/s^2): ~3 cm/s^3
// scale, millimetres in practice. Measured RMS after the first 4 s (the
// transient from rest): LQR 1.5-1.7 mm, geometric 2.7 mm for the seed vehicle,
// the Hummingbird and the Iris. The bound, 1 cm, is ~4 times the worst.
constexpr double kCircleRmsBound = 0.01;

TEST(ClosedLoop, LqrAndGeometricTrackTheCircle) {
  for (const VehicleParams& p : {presets::seedGeneric(), presets::hummingbird(), presets::iris()}) {
    const Trajectory circle = scenarios::circle(Vec3(0, 0, 1), 1.0, 0.5);
    const State<SO3xR3d, 6> y0 = restAt(circle(0.0).s);
    const FlightLog lqr = simulate("rkmk4", {}, p, LqrController::withBrysonWeights(p), circle, y0,
                                          20.0, 2e-3, 0.01);
    const FlightLog geo = simulate("rkmk4", {}, p, GeometricController(p), circle, y0, 20.0, 2e-3, 0.01);
    const double e_lqr = lqr.rmsPositionError(4.0), e_geo = geo.rmsPositionError(4.0);
    std::printf("%s circle RMS error: LQR %.4f m, geometric %.4f m\n", p.name.c_str(), e_lqr, e_geo);
    EXPECT_LT(e_lqr, kCircleRmsBound) << p.name;
    EXPECT_LT(e_geo, kCircleRmsBound) << p.name;
  }
}

TEST(ClosedLoop, EveryScenarioWithEveryIntegratorIsFlown) {
  const VehicleParams p = presets::seedGeneric();
  const Trajectory scen[] = {scenarios::hover(Vec3(0, 0, 1), 0.3),
                             scenarios::step(Vec3(0, 0, 1), Vec3(1, -0.5, 1.5), 1.0),
                             scenarios::figureEight(Vec3(0, 0, 1), 1.0, 0.5),
                             scenarios::squareWaypoints(Vec3(0, 0, 1), 1.0, 2.0)};
  for (const Trajectory& traj : scen) {
    const State<SO3xR3d, 6> y0 = restAt(traj(0.0).s);
    const double e1 = simulate("rkmk4", {}, p, GeometricController(p), traj, y0, 12.0, 2e-3, 0.02).rmsPositionError(6.0);
    const double e2 = simulate("cf4", {}, p, GeometricController(p), traj, y0, 12.0, 2e-3, 0.02).rmsPositionError(6.0);
    const double e3 = simulate("lie-euler", {}, p, GeometricController(p), traj, y0, 12.0, 5e-4, 0.02).rmsPositionError(6.0);
    EXPECT_LT(e1, 0.1);
    EXPECT_NEAR(e1, e2, 1e-6);  // two fourth-order methods agree
    EXPECT_NEAR(e1, e3, 1e-2);  // Lie-Euler at a smaller step, close
    const double e4 = simulate("rkmk-dp45", {}, p, GeometricController(p), traj, y0, 12.0, 2e-3, 0.02).rmsPositionError(6.0);
    const double e5 = simulate("quaternion-rk4-renorm", {}, p, GeometricController(p), traj, y0, 12.0, 2e-3, 0.02).rmsPositionError(6.0);
    const double e6 = simulate("lgvi", {}, p, GeometricController(p), traj, y0, 12.0, 1e-3, 0.02).rmsPositionError(6.0);
    const double e7 = simulate("euler-angles-rk4", {}, p, GeometricController(p), traj, y0, 12.0, 2e-3, 0.02).rmsPositionError(6.0);
    const double e8 = simulate("rotation-matrix-rk4", {}, p, GeometricController(p), traj, y0, 12.0, 2e-3, 0.02).rmsPositionError(6.0);
    EXPECT_NEAR(e1, e7, 1e-6);
    EXPECT_NEAR(e1, e8, 1e-6);
    EXPECT_NEAR(e1, e4, 1e-4);  // the step jump of the step scenario limits the adaptive's accuracy
    EXPECT_NEAR(e1, e5, 1e-6);
    EXPECT_NEAR(e1, e6, 1e-3);
  }
}

TEST(ClosedLoop, GeometricControllerTracksYaw) {
  const VehicleParams p = presets::iris();
  const FlightLog log = simulate("rkmk4", {}, p, GeometricController(p), scenarios::hover(Vec3(0, 0, 1), 1.2),
                                        restAt(Vec3(0, 0, 1)), 6.0, 2e-3, 0.01);
  const double yaw = SO3d::fromQuaternionUnchecked(log.rows.back().q_EB).toYawPitchRoll().yaw;
  EXPECT_NEAR(yaw, 1.2, 1e-3);
  EXPECT_LT(log.rmsPositionError(3.0), 1e-3);
}

TEST(ClosedLoop, TheLgviFliesTheQuadcopterAtSecondOrder) {
  // The LGVI with rotor forces and torques (discrete Lagrange-d'Alembert,
  // velocity Verlet for the translation) under the geometric controller.
  const VehicleParams p = presets::hummingbird();
  const Trajectory circle = scenarios::circle(Vec3(0, 0, 1), 1.0, 0.5);
  const State<SO3xR3d, 6> y0 = restAt(circle(0.0).s);
  const QuadcopterSystem<ControlledThrusts<GeometricController>> sys(
      p, ControlledThrusts<GeometricController>(p, GeometricController(p), circle));
  Rkmk4 ref;
  const auto y_ref = ref.integrate(sys, y0, 0.0, 5.0, 2.5e-4);
  std::vector<double> hs, es;
  for (double h : {4e-3, 2e-3, 1e-3, 5e-4}) {
    Lgvi lgvi;
    const auto y = lgvi.integrate(sys, y0, 0.0, 5.0, h);
    hs.push_back(h);
    es.push_back(y.X.rminus(y_ref.X).norm() + (y.x - y_ref.x).norm());
  }
  const double order = test::logLogSlope(hs, es);
  std::printf("LGVI on the closed-loop quadcopter: measured order %.3f\n", order);
  EXPECT_NEAR(order, 2.0, 0.15);
  const FlightLog log = simulate("lgvi", {}, p, GeometricController(p), circle, y0, 20.0, 2e-3, 0.01);
  EXPECT_LT(log.rmsPositionError(4.0), kCircleRmsBound);
}

TEST(ClosedLoop, TheBaselinesFlyTheSameQuadcopter) {
  // Quaternion RK4 and Euler-angle RK4 on the SO(3) form of the same closed
  // loop agree with RKMK4 on SO3xR3 (all fourth order, h = 1e-3, 5 s).
  const VehicleParams p = presets::hummingbird();
  const Trajectory eight = scenarios::figureEight(Vec3(0, 0, 1), 1.0, 0.5);
  const QuadcopterSystem<ControlledThrusts<GeometricController>> sys(
      p, ControlledThrusts<GeometricController>(p, GeometricController(p), eight));
  const State<SO3xR3d, 6> y0 = restAt(eight(0.0).s);
  Rkmk4 lie;
  const auto y = lie.integrate(sys, y0, 0.0, 5.0, 1e-3);
  // the baselines take the same system and state (so3_split.hpp moves the
  // position into their vector part)
  QuaternionRk4<true> quat;
  const auto q = quat.integrate(sys, y0, 0.0, 5.0, 1e-3);
  EulerAngleRk4 euler;
  const auto e = euler.integrate(sys, y0, 0.0, 5.0, 1e-3);
  EXPECT_LT((q.X.translation() - y.X.translation()).norm(), 1e-8);
  EXPECT_LT((e.X.translation() - y.X.translation()).norm(), 1e-8);
  EXPECT_LT(q.X.rotation().rminus(y.X.rotation()).norm(), 1e-8);
  EXPECT_LT(e.X.rotation().rminus(y.X.rotation()).norm(), 1e-8);
}

TEST(FlightLog, TheLoggedSpecificForceUsesTheWindAtTheRowsTime) {
  // With drag and gusts, each row's specific force must be R^T (dv/dt + |g| e3)
  // of the dynamics at that row's time; the logger once used the wind at t = 0.
  VehicleParams p = presets::hummingbird();
  p.linear_drag = Vec3(0.3, 0.3, 0.1);
  const Wind wind(Vec3(2.0, -1.0, 0.0), 1.5, 7);
  const Trajectory hover = scenarios::hover(Vec3(0, 0, 1));
  const FlightLog log = simulate("rkmk4", {}, p, GeometricController(p), hover, restAt(Vec3(0, 0, 1)), 3.0,
                                        1e-3, 0.1, wind);
  const ControlledThrusts<GeometricController> input(p, GeometricController(p), hover);
  const QuadcopterSystem<ControlledThrusts<GeometricController>> sys(p, input, Gyroscopic::kIncluded, wind);
  ASSERT_EQ(log.rows.size(), 31u);
  double worst = 0.0, spread = 0.0;
  for (const LogRow& r : log.rows) {
    const State<SO3xR3d, 6> y{SO3xR3d(SO3d::fromQuaternion(r.q_EB), r.s_E),
                              (Vector6() << r.v_E, r.omega_B).finished()};
    const auto rates = sys.rates(r.t, y.X, y.x);
    const Vec3 f_B = y.X.rotation().inverse().act((rates.xdot.head<3>() + p.gravity * Vec3::UnitZ()).eval());
    worst = std::max(worst, (f_B - r.specific_force_B).norm());
    spread = std::max(spread, (wind.at(r.t) - wind.at(0.0)).norm());
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(spread, 0.5);  // the gusts change the wind enough for the old bug to show
}

TEST(FlightLog, CsvHasTheDocumentedColumnsAndPhysicalValues) {
  const VehicleParams p = presets::crazyflie2();
  const FlightLog log = simulate("rkmk4", {}, p, GeometricController(p), scenarios::hover(Vec3(0, 0, 1)),
                                        restAt(Vec3(0, 0, 1)), 1.0, 1e-3, 0.01);
  ASSERT_EQ(log.rows.size(), 101u);
  // hovering: the accelerometer reads +|g| along 3^B, rotors at hover speed
  const LogRow& r = log.rows.back();
  EXPECT_NEAR(r.specific_force_B.z(), p.gravity, 1e-6);
  const double hover_speed = std::sqrt(p.mass * p.gravity / 4 / p.k2);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(std::abs(r.rotor_speed(i)), hover_speed, 1e-3 * hover_speed);
  std::ostringstream csv;
  log.writeCsv(csv);
  EXPECT_THAT(csv.str(), ::testing::HasSubstr("\nt,s_x,s_y,s_z,v_x,v_y,v_z,q_w,q_x,q_y,q_z,"));
  int data_lines = 0;
  std::istringstream in(csv.str());
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#' && line[0] != 't') {
      ++data_lines;
      EXPECT_EQ(std::count(line.begin(), line.end(), ','), 28);
    }
  }
  EXPECT_EQ(data_lines, 101);
}

// Bound of the square's closure at any h and offset (Hummingbird, RKMK4):
// the model's own closure, flown at h = 1e-4, is 3.6e-9 m (the design's
// quadrature and linearisation, not the integrator); flown by flySchedule
// at h = 1e-3, 5e-4, 7e-4, 2e-3 and offsets 0, 3e-4 s it measured
// 2.8e-9 .. 3.6e-9 m, within 7.6e-10 m of it. 1e-8 m is ~3 times the worst.
// (One integrate() over the span measured 8.3e-7 m, 2.6e-4 m, 27 m, 5.2e-4 m
// at those h, offset 0.)
constexpr double kSquareClosureBound = 1e-8;

TEST(OpenLoop, Seed001SquareEndsNearItsStartAndTakeOffMovesForward) {
  for (const VehicleParams& p : {presets::hummingbird(), presets::seedGeneric()}) {
    const RotorSpeedSchedule square = squarePattern(p, 2.0);
    const State<SO3xR3d, 6> y0 = restAt(Vec3(0, 0, 1));
    Rkmk4 rk;
    Vec3 far_corner = Vec3::Zero();
    const std::vector<double> times = logTimes(square.duration() + 1.0, 0.01);
    const auto y = flySchedule(rk, square, y0, times, 1e-3, [&](std::size_t, double, const State<SO3xR3d, 6>& s) {
      if (s.X.translation().x() + s.X.translation().y() > far_corner.x() + far_corner.y()) {
        far_corner = s.X.translation();
      }
    });
    const double closure = (y.X.translation() - y0.X.translation()).norm();
    std::printf("%s open-loop square (2 m): ends %.1e m from its start, far corner (%.2f, %.2f)\n",
                p.name.c_str(), closure, far_corner.x(), far_corner.y());
    EXPECT_LT(closure, 0.01);  // 0.5% of the side (OpenLoop.SquareClosure... bounds it tightly)
    EXPECT_NEAR(far_corner.x(), 2.0, 0.1);  // and it did fly the square
    EXPECT_NEAR(far_corner.y(), 2.0, 0.1);

    const RotorSpeedSchedule forward = takeOffForward(p, 1.0, 3.0);
    Rkmk4 rk2;
    const double span[2] = {0.0, forward.duration()};
    const auto z = flySchedule(rk2, forward, restAt(Vec3::Zero()), span, 1e-3, [](std::size_t, double, const auto&) {});
    EXPECT_NEAR(z.X.translation().z(), 1.0, 0.05);
    EXPECT_NEAR(z.X.translation().x(), 3.0, 0.1);
    EXPECT_LT(z.x.head<3>().norm(), 0.05);  // at rest again
  }
}

// The order of the three draws of a random vector is fixed (core/random.hpp),
// not left to the compiler's order of argument evaluation: z first, then y,
// then x (GCC's order, so that every seeded log kept its values).
TEST(Sensors, RandomVectorsAreDrawnInAFixedOrder) {
  struct Counter {
    double next = 0.0;
    double operator()(int&) { return next += 1.0; }
  } count;
  int rng = 0;
  EXPECT_EQ(drawVector3(count, rng), Eigen::Vector3d(3.0, 2.0, 1.0));
  // and the noise of measure() is that order's: the gyro bias of seed 7 is the
  // first vector drawn, from std::normal_distribution on std::mt19937_64(7)
  SensorModel model;
  model.gyro_bias_sigma = 1.0;
  model.seed = 7;
  std::mt19937_64 gen(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double z = gauss(gen), y = gauss(gen), x = gauss(gen);
  SensorBiases b;
  measure(FlightLog{}, model, &b);
  EXPECT_EQ(b.gyro, Eigen::Vector3d(x, y, z));
}

TEST(Sensors, NoiseAndBiasesHaveTheirStatisticsAndAreReproducible) {
  const VehicleParams p = presets::crazyflie2();
  const FlightLog truth = simulate("rkmk4", {}, p, GeometricController(p), scenarios::circle(Vec3(0, 0, 1), 0.5, 1.0),
                                          restAt(Vec3(0.5, 0, 1)), 20.0, 1e-3, 0.005);
  SensorModel model;
  model.mocap_position_sigma = 1e-3;
  model.mocap_attitude_sigma = 2e-3;
  model.gyro_sigma = 0.01;
  model.gyro_bias_sigma = 0.02;
  model.accel_sigma = 0.1;
  model.accel_bias_sigma = 0.05;
  model.rotor_speed_relative_sigma = 0.01;
  model.seed = 7;
  SensorBiases b;
  const FlightLog a = measure(truth, model, &b);
  const FlightLog again = measure(truth, model);
  EXPECT_EQ(a.rows[100].omega_B, again.rows[100].omega_B);  // same seed, same log
  model.seed = 8;
  EXPECT_NE(measure(truth, model).rows[100].omega_B, a.rows[100].omega_B);
  // sample statistics over 4001 rows (standard errors ~1.6% of sigma)
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero();
  double pos_sq = 0, att_sq = 0, rotor_sq = 0;
  const double n = static_cast<double>(a.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    gyro_mean += (a.rows[k].omega_B - truth.rows[k].omega_B) / n;
    pos_sq += (a.rows[k].s_E - truth.rows[k].s_E).squaredNorm() / (3 * n);
    const SO3d Ra = SO3d::fromQuaternionUnchecked(a.rows[k].q_EB);
    att_sq += Ra.rminus(SO3d::fromQuaternionUnchecked(truth.rows[k].q_EB)).squaredNorm() / (3 * n);
    rotor_sq += std::pow(a.rows[k].rotor_speed(0) / truth.rows[k].rotor_speed(0) - 1, 2) / n;
  }
  EXPECT_LT((gyro_mean - b.gyro).norm(), 4 * 0.01 / std::sqrt(n) * std::sqrt(3.0));
  EXPECT_NEAR(std::sqrt(pos_sq), 1e-3, 1e-4);
  EXPECT_NEAR(std::sqrt(att_sq), 2e-3, 2e-4);
  EXPECT_NEAR(std::sqrt(rotor_sq), 0.01, 1e-3);
  SensorModel bad;
  bad.gyro_sigma = -1;
  EXPECT_THROW(measure(truth, bad), InvalidArgument);
}

/// Every field of every row equal (==: bit for bit but for the sign of 0).
void expectSameRows(const FlightLog& a, const FlightLog& b) {
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t k = 0; k < a.rows.size(); ++k) {
    const LogRow& x = a.rows[k];
    const LogRow& y = b.rows[k];
    ASSERT_TRUE(x.t == y.t && x.s_E == y.s_E && x.v_E == y.v_E && x.q_EB.coeffs() == y.q_EB.coeffs() &&
                x.omega_B == y.omega_B && x.specific_force_B == y.specific_force_B &&
                x.rotor_speed == y.rotor_speed && x.command == y.command && x.saturated == y.saturated &&
                x.s_ref_E == y.s_ref_E)
        << "row " << k;
  }
}

TEST(Sensors, MeasureInPlaceAndSimulateIntoAReusedLogEqualTheCopyingForms) {
  // The storage-reusing forms an ensemble's loop calls (python quad.fly):
  // a log flown before (longer, another vehicle) must leave nothing behind.
  const VehicleParams p = presets::crazyflie2();
  const VehicleParams q = presets::hummingbird();
  const Trajectory circle = scenarios::circle(Vec3(0, 0, 1), 0.5, 1.0);
  const FlightLog fresh = simulate("rkmk4", {}, p, GeometricController(p), circle, restAt(Vec3(0.5, 0, 1)), 2.0,
                                   1e-3, 0.01);
  FlightLog reused;
  simulateInto(reused, "cf4", {}, q, LqrController::withBrysonWeights(q), circle, restAt(Vec3(0.5, 0, 1)), 5.0,
               2e-3, 0.005);
  reused.scenario = "left over";
  ASSERT_GT(reused.rows.size(), fresh.rows.size());
  simulateInto(reused, "rkmk4", {}, p, GeometricController(p), circle, restAt(Vec3(0.5, 0, 1)), 2.0, 1e-3, 0.01);
  expectSameRows(reused, fresh);
  EXPECT_EQ(reused.vehicle, fresh.vehicle);
  EXPECT_EQ(reused.method, fresh.method);
  EXPECT_EQ(reused.scenario, "");
  const SensorModel model = realisticSensors(3);
  SensorBiases b1, b2;
  const FlightLog measured = measure(fresh, model, &b1);
  measureInPlace(reused, model, &b2);
  expectSameRows(reused, measured);
  EXPECT_EQ(b1.gyro, b2.gyro);
  EXPECT_EQ(b1.accel, b2.accel);
  SensorModel bad;
  bad.accel_sigma = std::numeric_limits<double>::quiet_NaN();
  const FlightLog before = reused;
  EXPECT_THROW(measureInPlace(reused, bad), InvalidArgument);
  expectSameRows(reused, before);  // checked before the first row is touched
}

TEST(GeometricController, ZeroRequestedForceStillHoldsTheAttitude) {
  // Reference acceleration -|g| e3 at the reference point: F = 0 exactly
  // (eq 15), so b3d = F/|F| (eq 17) is undefined. Tilted by 0.5 rad about
  // 1^B, the controller used to return a zero wrench; now c_Sigma = 0 and the
  // torque levels the vehicle, the same as for an F just above zero.
  const VehicleParams p = presets::hummingbird();
  const GeometricController geo(p);
  const SO3xR3d X(SO3d::fromAxisAngle(Vec3::UnitX(), 0.5), Vec3(0, 0, 1));
  Reference ref;
  ref.s = Vec3(0, 0, 1);
  ref.a = Vec3(0, 0, -p.gravity);
  const Eigen::Vector4d w = geo.wrench(0.0, X, Vector6::Zero(), ref);
  EXPECT_EQ(w(0), 0.0);
  EXPECT_LT(w(1), 0.0);  // a restoring roll torque against the +0.5 rad roll
  EXPECT_GT(std::abs(w(1)), 0.1 * p.inertia.mean() * 20.0 * 20.0 * 0.5);  // ~k_R sin(0.5): not round-off
  ref.a.z() = -p.gravity + 1e-6;  // F = m 1e-6 e3: b3d = e3 by eq (17) itself
  const Eigen::Vector4d w_up = geo.wrench(0.0, X, Vector6::Zero(), ref);
  EXPECT_LT((w.tail<3>() - w_up.tail<3>()).norm(), 1e-12 * w_up.tail<3>().norm());
}

TEST(OpenLoop, PatternArgumentsAreRejectedByName) {
  const VehicleParams p = presets::hummingbird();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const auto error = [](const auto& f) { return test::messageOf<InvalidArgument>(f); };
  for (const double tilt : {-0.1, 0.0, nan, inf, 1.0}) {
    EXPECT_THAT(error([&] { squarePattern(p, 2.0, tilt); }), ::testing::HasSubstr("squarePattern: tilt"))
        << tilt;
    EXPECT_THAT(error([&] { takeOffForward(p, 1.0, 3.0, tilt); }), ::testing::HasSubstr("takeOffForward: tilt"))
        << tilt;
  }
  for (const double side : {-2.0, 0.0, nan, inf}) {
    EXPECT_THAT(error([&] { squarePattern(p, side); }), ::testing::HasSubstr("squarePattern: side")) << side;
  }
  for (const double height : {-1.0, 0.0, nan, inf}) {
    EXPECT_THAT(error([&] { takeOffForward(p, height, 3.0); }), ::testing::HasSubstr("takeOffForward: height"))
        << height;
  }
  for (const double distance : {-1.0, nan, inf}) {
    EXPECT_THAT(error([&] { takeOffForward(p, 1.0, distance); }),
                ::testing::HasSubstr("takeOffForward: distance"))
        << distance;
  }
  // distance 0 is a take-off alone, a positive duration
  EXPECT_GT(takeOffForward(p, 1.0, 0.0).duration(), 0.0);
  // the durations of valid patterns are positive and finite
  for (const RotorSpeedSchedule& s : {squarePattern(p, 2.0), takeOffForward(p, 1.0, 3.0)}) {
    for (const ScheduleSegment& seg : s.segments()) EXPECT_TRUE(seg.duration > 0 && std::isfinite(seg.duration));
  }
}

TEST(OpenLoop, ScheduleSaturatesAtTheRotorSpeedLimitAndChecksItsSegments) {
  const VehicleParams p = presets::crazyflie2();
  ASSERT_GT(p.max_rotor_speed, 0.0);
  const Eigen::Vector4d w(1e5, -1e5, 1e5, -1e5);
  const RotorSpeedSchedule s(p, {{0.0, 1.0, w}});
  const Eigen::Vector4d got = s.rotorSpeeds(0.5);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(got(i), std::copysign(p.max_rotor_speed, w(i)));
  EXPECT_TRUE(s.saturatedAt(0.5));
  EXPECT_FALSE(s.saturatedAt(2.0));  // hover after the end
  const Eigen::Vector4d c = s(0.5, SO3xR3d(), Vector6::Zero());
  for (int i = 0; i < 4; ++i) EXPECT_LE(std::abs(c(i)), p.maxThrust() * (1 + 1e-12));  // was 230 N
  // segments: positive finite durations, finite speeds, contiguous
  const auto error = [&](std::vector<ScheduleSegment> segs) {
    return test::messageOf<InvalidArgument>([&] { RotorSpeedSchedule(p, std::move(segs)); });
  };
  const Eigen::Vector4d h = Eigen::Vector4d::Constant(1000.0);
  EXPECT_THAT(error({{0.0, -1.0, h}}), ::testing::HasSubstr("duration -1"));
  EXPECT_THAT(error({{0.0, std::numeric_limits<double>::infinity(), h}}), ::testing::HasSubstr("duration inf"));
  EXPECT_THAT(error({{0.0, 1.0, Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN())}}),
              ::testing::HasSubstr("non-finite rotor_speed"));
  EXPECT_THAT(error({{0.0, 1.0, h}, {1.5, 1.0, h}}), ::testing::HasSubstr("contiguous"));
}

TEST(OpenLoop, BreakpointsAreTheSegmentBoundariesAndABoundaryBelongsToTheNextSegment) {
  const VehicleParams p = presets::hummingbird();
  const RotorSpeedSchedule sq = squarePattern(p, 2.0);
  const std::vector<double>& b = sq.breakpoints();
  ASSERT_EQ(b.size(), sq.segments().size() + 1);
  for (std::size_t i = 0; i < sq.segments().size(); ++i) EXPECT_EQ(b[i], sq.segments()[i].t_begin);
  EXPECT_EQ(b.back(), sq.duration());
  for (std::size_t i = 1; i + 1 < b.size(); ++i) {
    const double below = std::nextafter(b[i], -1.0), above = std::nextafter(b[i], 1e9);
    EXPECT_EQ(sq.rotorSpeeds(below), sq.segments()[i - 1].rotor_speed) << i;
    EXPECT_EQ(sq.rotorSpeeds(b[i]), sq.segments()[i].rotor_speed) << i;
    EXPECT_EQ(sq.rotorSpeeds(above), sq.segments()[i].rotor_speed) << i;
  }
}

// The closure of seed 001's open-loop square is the model's own (flySchedule
// at h = 1e-4, RKMK4: measured in the test below) only if every run honours
// the breakpoints. Flown by one integrate() over the span, steps cross the
// boundaries and the closure was a coincidence of the grid: 9.3e-7 m at
// h = 1e-3, 2.6e-4 m at 5e-4, 3.7e-4 m with the grid shifted by 0.3 ms.
TEST(OpenLoop, SquareClosureIsTheModelsOwnForAnyStepAndOffset) {
  const VehicleParams p = presets::hummingbird();
  const RotorSpeedSchedule square = squarePattern(p, 2.0);
  const State<SO3xR3d, 6> y0 = restAt(Vec3(0, 0, 1));
  const auto closureOf = [&](double h, double offset) {
    Rkmk4 rk;
    const double span[2] = {-offset, square.duration()};  // hover before 0 shifts the step grid
    const auto y = flySchedule(rk, square, y0, span, h, [](std::size_t, double, const auto&) {});
    return (y.X.translation() - y0.X.translation()).norm();
  };
  const auto oneRunClosureOf = [&](double h, double offset) {  // the old way, for the record
    const QuadcopterSystem<RotorSpeedSchedule> sys(p, square);
    Rkmk4 rk;
    const auto y = rk.integrate(sys, y0, -offset, square.duration(), h);
    return (y.X.translation() - y0.X.translation()).norm();
  };
  const double own = closureOf(1e-4, 0.0);
  std::printf("model's own closure (h = 1e-4): %.3e m\n", own);
  for (const double h : {1e-3, 5e-4, 7e-4, 2e-3}) {
    for (const double offset : {0.0, 3e-4}) {
      const double c = closureOf(h, offset);
      std::printf("h = %.0e, offset %.0e s: closure %.3e m (one run over the span: %.3e m)\n", h, offset, c,
                  oneRunClosureOf(h, offset));
      EXPECT_LT(c, kSquareClosureBound) << "h " << h << " offset " << offset;
      EXPECT_LT(std::abs(c - own), kSquareClosureBound) << "h " << h << " offset " << offset;
    }
  }
}

TEST(OpenLoop, LogHasTheSpecificForceAndTheCommandedWrench) {
  const VehicleParams p = presets::hummingbird();
  const RotorSpeedSchedule square = squarePattern(p, 2.0);
  const FlightLog log = simulateOpenLoop<Rkmk4>(square, restAt(Vec3(0, 0, 1)), 1e-3, 0.01);
  ASSERT_EQ(log.rows.size(), logTimes(square.duration(), 0.01).size());
  const LogRow& r0 = log.rows.front();  // hovering for the first 0.5 s
  EXPECT_NEAR(r0.specific_force_B.z(), p.gravity, 1e-9);
  EXPECT_NEAR(r0.specific_force_B.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(r0.command(0), p.mass * p.gravity, 1e-9);
  EXPECT_NEAR(r0.command.tail<3>().norm(), 0.0, 1e-9);
  const double hover_speed = std::sqrt(p.mass * p.gravity / 4 / p.k2);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(std::abs(r0.rotor_speed(i)), hover_speed, 1e-9 * hover_speed);
  // during a doublet (0.5 .. 0.65 s) the command carries the pitch torque
  const LogRow& r = log.rows[55];
  EXPECT_GT(std::abs(r.command(2)), 1e-3);
  EXPECT_EQ(r.rotor_speed, square.rotorSpeeds(r.t));
  EXPECT_FALSE(r.saturated);
  EXPECT_EQ(log.rows.back().t, square.duration());
}

// Seed 001's patterns put breakpoints and log times a few ulps apart (1.6 as a
// sum of segment durations against 160 x 0.01): the adaptive methods once
// failed there with a step-size underflow on a 1e-16 s piece. Flown by
// name (compare::simulateOpenLoop), both adaptive methods now agree with a
// fixed-step RKMK4 at a small step. The second setting is `liedyn simulate
// --scenario take-off-forward --integrator rkmk-dp45 --dt 0.002` (default
// tolerances 1e-9): RKMK-DP5(4) stopped at t = 2.24 with a step-size
// underflow, a step of exactly 0.01 from 2.23 ending one ulp short of the
// log time and the one-ulp landing step then taken as the controller's
// proposal (adaptive.hpp; AdaptiveRkmk45.ALandingOneUlpShortDoesNotShrinkTheNextStep).
TEST(OpenLoop, AdaptiveMethodsFlyThePatternsAcrossTheirBreakpoints) {
  struct Setting {
    double h, tol;
  };
  for (const VehicleParams& p : {presets::seedGeneric(), presets::hummingbird()}) {
    for (const RotorSpeedSchedule& schedule : {squarePattern(p, 2.0), takeOffForward(p, 1.0, 2.0)}) {
      const State<SO3xR3d, 6> y0 = restAt(Vec3(0, 0, 1));
      const FlightLog ref = compare::simulateOpenLoop("rkmk4", {}, schedule, y0, 2.5e-4, 0.01, Wind());
      for (const Setting setting : {Setting{1e-3, 1e-10}, Setting{2e-3, 1e-9}}) {
        MethodOptions options;
        options.adaptive.atol = options.adaptive.rtol = setting.tol;
        for (const char* name : {"rkmk-dp45", "odeint-dopri5"}) {
          SCOPED_TRACE(::testing::Message() << p.name << ", " << name << ", h " << setting.h << ", tol "
                                            << setting.tol << ", " << schedule.duration() << " s pattern");
          const FlightLog log = compare::simulateOpenLoop(name, options, schedule, y0, setting.h, 0.01, Wind());
          ASSERT_EQ(log.rows.size(), ref.rows.size());
          double worst = 0.0;
          for (std::size_t i = 0; i < log.rows.size(); ++i) {
            ASSERT_EQ(log.rows[i].t, ref.rows[i].t);
            worst = std::max(worst, (log.rows[i].s_E - ref.rows[i].s_E).norm());
          }
          std::printf("%s, %s, h %.0e, tol %.0e, %.2f s pattern: worst |s - s_ref| %.2e m\n", p.name.c_str(), name,
                      setting.h, setting.tol, schedule.duration(), worst);
          // measured: 3e-13 .. 5e-11 m for both methods and settings (the printout)
          EXPECT_LT(worst, 1e-6);
        }
      }
    }
  }
}

TEST(Simulate, AnAbsurdLogGridIsRejected) {
  const VehicleParams p = presets::hummingbird();
  EXPECT_THAT(test::messageOf<InvalidArgument>([] { logTimes(1e30, 0.01); }),
              ::testing::HasSubstr("more than kMaxLogRows"));
  EXPECT_THAT(test::messageOf<InvalidArgument>([&] {
                simulate("rkmk4", {}, p, GeometricController(p), scenarios::hover(Vec3(0, 0, 1)), restAt(Vec3(0, 0, 1)),
                                1e30, 1e-3, 0.01);
              }),
              ::testing::HasSubstr("rows"));
  EXPECT_THAT(test::messageOf<InvalidArgument>([] { logTimes(1.0, 0.0); }), ::testing::HasSubstr("log_dt = 0"));
  EXPECT_EQ(logTimes(1.0, 0.25).size(), 5u);
}

}  // namespace
}  // namespace liedyn::quad
