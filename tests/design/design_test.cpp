// Open-loop design by direct multiple shooting (liedyn/design/design.hpp):
// seed 001's square and take-off-forward found by the solver and flown open
// loop by simulateSchedule with several integrators and steps; a pitch flip,
// which the ZYX Euler-angle baseline cannot fly; an unreachable target
// reported with its limiting constraint; Jet derivatives of the terminal
// residual and of the defects (linear and B-spline, with and without drag)
// against central differences; the square as a uniform cubic B-spline; a
// path followed in between.
//
// Vehicle: the AscTec Hummingbird preset (RotorS values, max 838 rad/s, the
// vehicle of docs/quadcopter.md's hand-designed square). Few knots and a
// coarse design step keep the runtime to seconds; docs/open-loop-design.md
// has finer runs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "liedyn/core/error.hpp"
#include "liedyn/design/design.hpp"
#include "liedyn/quad/open_loop.hpp"

namespace liedyn::design {
namespace {

// The requirements of issue 13: end within 1 mm and 1 mrad of the target, at
// rest (velocity and rates within 1 mm/s and 1 mrad/s); the flip within 1 cm
// and 5 mrad, "at hover" taken as velocity and rates within 5 mm/s and 5 mrad/s.
constexpr double kPositionTol = 1e-3, kAttitudeTol = 1e-3, kRestTol = 1e-3;
constexpr double kFlipPositionTol = 1e-2, kFlipAttitudeTol = 5e-3, kFlipRestTol = 5e-3;
// The design's own integrator step [s] for the square and the take-off:
// coarse, but the flights at h = 0.01 .. 0.0025 (checked below) end within
// the tolerances, so RKMK4's error at 0.05 s is far inside them.
constexpr double kDesignStep = 0.05;

QuadState<double> hoverAtOrigin() { return {SO3xR3d(), Eigen::Matrix<double, 6, 1>::Zero()}; }

StateTarget atRest(const Eigen::Vector3d& s, const SO3d& R = SO3d()) {
  StateTarget t;
  t.position = s;
  t.velocity = Eigen::Vector3d::Zero();
  t.attitude = R;
  t.angular_velocity = Eigen::Vector3d::Zero();
  return t;
}

Waypoint positionAt(double time, const Eigen::Vector3d& s) {
  Waypoint w;
  w.time = time;
  w.target.position = s;
  return w;
}

/// Seed 001's 2 m square at the hand-designed pattern's duration: corners as
/// waypoints at T/4, T/2, 3T/4, back at the start, at rest.
DesignProblem squareProblem(double side = 2.0) {
  DesignProblem p;
  p.vehicle = quad::presets::hummingbird();
  p.start = hoverAtOrigin();
  p.duration = quad::squarePattern(p.vehicle, side).duration();
  p.target = atRest(Eigen::Vector3d::Zero());
  p.waypoints = {positionAt(p.duration / 4, {side, 0, 0}), positionAt(p.duration / 2, {side, side, 0}),
                 positionAt(3 * p.duration / 4, {0, side, 0})};
  return p;
}

/// Take off by 1 m and move 3 m along 1^E, at the pattern's duration.
DesignProblem takeOffProblem() {
  DesignProblem p;
  p.vehicle = quad::presets::hummingbird();
  p.start = hoverAtOrigin();
  p.duration = quad::takeOffForward(p.vehicle, 1.0, 3.0).duration();
  p.target = atRest(Eigen::Vector3d(3.0, 0.0, 1.0));
  return p;
}

/// A full pitch flip (360 deg about 2^B) in 2 s, back where it started, at
/// rest: the attitude at the quarter times as waypoints (pitch 90, 180, 270
/// deg, the direction of the turn fixed by them).
constexpr double kFlipDuration = 2.0;
DesignProblem flipProblem() {
  DesignProblem p;
  p.vehicle = quad::presets::hummingbird();
  p.start = hoverAtOrigin();
  p.duration = kFlipDuration;
  p.target = atRest(Eigen::Vector3d::Zero());
  for (int q = 1; q <= 3; ++q) {
    Waypoint w;
    w.time = q * kFlipDuration / 4;
    w.target.attitude = SO3d::exp(Eigen::Vector3d(0, q * std::numbers::pi / 2, 0));
    p.waypoints.push_back(w);
  }
  return p;
}

struct Miss {
  double position, attitude, velocity, rate;
};
Miss missOf(const DesignProblem& p, const QuadState<double>& y) {
  return {(y.X.translation() - *p.target.position).norm(), y.X.rotation().rminus(*p.target.attitude).norm(),
          y.x.head<3>().norm(), y.x.tail<3>().norm()};
}

/// The schedule's speeds inside the limits and turning each rotor its own way.
void expectInsideLimits(const DesignProblem& p, const RotorSchedule& s) {
  for (std::size_t k = 0; k < s.speeds.size(); ++k) {
    for (int i = 0; i < 4; ++i) {
      const double own = p.vehicle.rotors[static_cast<std::size_t>(i)].spin * s.speeds[k](i);
      EXPECT_GE(own, 0.0) << "knot " << k << " rotor " << i;
      EXPECT_LE(own, p.vehicle.max_rotor_speed) << "knot " << k << " rotor " << i;
    }
  }
}

/// Flown open loop by two fourth-order Lie-group integrators at three steps
/// (0.01, 0.005, 0.0025 s; the flip is also designed at 0.01, the others at
/// coarser steps), the end within the tolerances.
void expectFlownOpenLoop(const DesignProblem& p, const RotorSchedule& s, double pos_tol, double att_tol,
                         double rest_tol) {
  for (const char* method : {"rkmk4", "cf4"}) {
    for (double h : {0.01, 0.005, 0.0025}) {
      const ScheduleFlight f = simulateSchedule(p.vehicle, s, p.start, h, method);
      const Miss m = missOf(p, f.final_state);
      EXPECT_LT(m.position, pos_tol) << method << " h = " << h;
      EXPECT_LT(m.attitude, att_tol) << method << " h = " << h;
      EXPECT_LT(m.velocity, rest_tol) << method << " h = " << h;
      EXPECT_LT(m.rate, rest_tol) << method << " h = " << h;
    }
  }
}

/// Designs on 8 intervals at the coarse step, requires the schedule reached,
/// inside the limits and flown open loop within the tolerances, and prints
/// its effort beside the hand-designed pattern's (docs/open-loop-design.md).
DesignReport expectDesignedAndFlown(const char* label, const DesignProblem& p, const quad::RotorSpeedSchedule& pattern,
                                    InitialGuess guess = InitialGuess::kHover) {
  DesignOptions o;
  o.intervals = 8;  // the square's corners fall on knots 2, 4, 6
  o.step = kDesignStep;
  o.initial_guess = guess;
  const DesignReport r = designSchedule(p, o);
  EXPECT_TRUE(r.reachable) << label << ": " << r.limiting << " (" << r.termination << ")";
  EXPECT_LT(r.position_miss, kPositionTol);
  EXPECT_LT(r.attitude_miss, kAttitudeTol);
  EXPECT_LE(r.peak_speed, p.vehicle.max_rotor_speed);
  expectInsideLimits(p, r.schedule);
  expectFlownOpenLoop(p, r.schedule, kPositionTol, kAttitudeTol, kRestTol);
  const double doublet_effort = scheduleFromSegments(pattern).effort(hoverSpeeds(p.vehicle));
  std::printf("%s: designed effort %.6g rad^2/s, hand-designed doublets %.6g rad^2/s; peak %.1f rad/s; %d "
              "iterations, %s\n",
              label, r.effort, doublet_effort, r.peak_speed, r.iterations, r.termination.c_str());
  return r;
}

TEST(Design, SeedSquareFoundAndFlownOpenLoop) {
  const DesignProblem p = squareProblem();
  const DesignReport r = expectDesignedAndFlown("square", p, quad::squarePattern(p.vehicle, 2.0));
  EXPECT_LT(r.waypoint_miss, kPositionTol);
  // the corners are visited (the waypoints are not ignored): at T/4 the
  // flight is within 1 mm of (2, 0, 0)
  const ScheduleFlight f = simulateSchedule(p.vehicle, r.schedule, p.start, 0.005, "rkmk4", p.duration / 8);
  ASSERT_EQ(f.log.rows.size(), 9u);
  EXPECT_LT((f.log.rows[2].s_E - Eigen::Vector3d(2, 0, 0)).norm(), kPositionTol);
  EXPECT_LT((f.log.rows[4].s_E - Eigen::Vector3d(2, 2, 0)).norm(), kPositionTol);
  EXPECT_LT((f.log.rows[6].s_E - Eigen::Vector3d(0, 2, 0)).norm(), kPositionTol);
}

TEST(Design, SeedTakeOffForwardFoundAndFlownOpenLoop) {
  const DesignProblem p = takeOffProblem();
  expectDesignedAndFlown("take-off", p, quad::takeOffForward(p.vehicle, 1.0, 3.0));
}

TEST(Design, TakeOffFromTheLinearModelsInitialGuess) {
  // seed 000 eq 5.22's speeds along the guess path as the start, not hover
  const DesignProblem p = takeOffProblem();
  expectDesignedAndFlown("take-off (linear guess)", p, quad::takeOffForward(p.vehicle, 1.0, 3.0),
                         InitialGuess::kLinear);
}

TEST(Design, SeedSquareAsBSplineFoundAndFlownOpenLoop) {
  // the same square with the schedule a uniform cubic B-spline (N + 3
  // control points, twice continuously differentiable): the same 1 mm /
  // 1 mrad requirements, flown by RKMK4 and CF4 at three steps. 12
  // intervals (the corners on knots 3, 6, 9): on 8, the C2 spline cannot
  // turn the corners within 1 mm (the solve stops 1.1 cm off, tried).
  const DesignProblem p = squareProblem();
  DesignOptions o;
  o.intervals = 12;
  o.step = kDesignStep;
  o.interpolation = Interpolation::kBSpline;
  const DesignReport r = designSchedule(p, o);
  ASSERT_TRUE(r.reachable) << r.limiting << " (" << r.termination << ")";
  EXPECT_EQ(r.schedule.interpolation, Interpolation::kBSpline);
  ASSERT_EQ(r.schedule.speeds.size(), 15u);  // 12 intervals: 15 control points
  EXPECT_LT(r.position_miss, kPositionTol);
  EXPECT_LT(r.attitude_miss, kAttitudeTol);
  EXPECT_LT(r.waypoint_miss, kPositionTol);
  // control points inside the limits bound the spline (convex hull); and its exact peak
  expectInsideLimits(p, r.schedule);
  EXPECT_LE(r.peak_speed, p.vehicle.max_rotor_speed);
  expectFlownOpenLoop(p, r.schedule, kPositionTol, kAttitudeTol, kRestTol);
  const ScheduleFlight f = simulateSchedule(p.vehicle, r.schedule, p.start, 0.005, "cf4", p.duration / 4);
  ASSERT_EQ(f.log.rows.size(), 5u);
  EXPECT_LT((f.log.rows[1].s_E - Eigen::Vector3d(2, 0, 0)).norm(), kPositionTol);
  EXPECT_LT((f.log.rows[2].s_E - Eigen::Vector3d(2, 2, 0)).norm(), kPositionTol);
  EXPECT_LT((f.log.rows[3].s_E - Eigen::Vector3d(0, 2, 0)).norm(), kPositionTol);
  // it ends in hover with zero slope: the last three control points are the hover speeds
  for (std::size_t j = 12; j < 15; ++j) EXPECT_EQ(r.schedule.speeds[j], hoverSpeeds(p.vehicle));
  std::printf("square (bspline, 12 intervals): effort %.6g rad^2/s, peak %.2f rad/s, %d iterations, %s\n", r.effort,
              r.peak_speed, r.iterations, r.termination.c_str());
}

/// The path of the path test: from the origin to (3, 0, 1) with a 1 m
/// sideways bulge, s(t) = (3 u, sin(pi u), u) with u(t) = 10 tau^3 - 15 tau^4 +
/// 6 tau^5 (tau = t/T; rest to rest, smooth: a path the vehicle can follow).
Eigen::Vector3d bulgePath(double t, double T) {
  const double tau = t / T, u = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
  return {3.0 * u, std::sin(std::numbers::pi * u), u};
}

TEST(Design, FollowsAPathInBetween) {
  // The take-off to (3, 0, 1) with a path in between: 9 timed positions of
  // bulgePath (interior times, not on knots), weight 10 per m. Required: the
  // designed schedule, flown open loop by RKMK4 and CF4 at three steps,
  // passes within kPathTol of every path point and ends within 1 mm / 1 mrad
  // of the target; without the path the same design ends up > 0.5 m from
  // the bulge (so the path is what the flight follows).
  constexpr double kPathTol = 1e-3;  // [m]
  DesignProblem p = takeOffProblem();
  for (int j = 1; j <= 9; ++j) {
    const double t = p.duration * (j - 0.5) / 9.5;
    p.path.push_back({t, bulgePath(t, p.duration)});
  }
  p.path_weight = 10.0;
  DesignOptions o;
  o.intervals = 16;  // on 12 the path and the target trade off ~8 mm (tried)
  o.step = kDesignStep;
  o.path_tolerance = kPathTol;
  const DesignReport r = designSchedule(p, o);
  ASSERT_TRUE(r.reachable) << r.limiting << " (" << r.termination << ")";
  EXPECT_LT(r.path_miss, kPathTol);
  EXPECT_LT(r.position_miss, kPositionTol);
  EXPECT_LT(r.attitude_miss, kAttitudeTol);
  expectInsideLimits(p, r.schedule);
  expectFlownOpenLoop(p, r.schedule, kPositionTol, kAttitudeTol, kRestTol);
  std::vector<double> times;
  for (const PathPoint& q : p.path) times.push_back(q.time);
  double worst = 0.0;
  for (const char* method : {"rkmk4", "cf4"}) {
    for (double h : {0.01, 0.005, 0.0025}) {
      const ScheduleFlight f = simulateScheduleAt(p.vehicle, r.schedule, p.start, h, method, times);
      ASSERT_EQ(f.log.rows.size(), times.size() + 1);
      for (std::size_t j = 0; j < times.size(); ++j) {
        const double m = (f.log.rows[j + 1].s_E - p.path[j].position).norm();
        worst = std::max(worst, m);
        EXPECT_LT(m, kPathTol) << method << " h = " << h << " path point " << j;
      }
    }
  }
  // the same design without the path goes straight: far from the bulge
  DesignProblem straight = p;
  straight.path.clear();
  DesignOptions so = o;
  so.path_tolerance = 0.0;
  const DesignReport rs = designSchedule(straight, so);
  ASSERT_TRUE(rs.reachable) << rs.limiting;
  const ScheduleFlight fs = simulateScheduleAt(p.vehicle, rs.schedule, p.start, 0.01, "rkmk4", times);
  double straight_worst = 0.0;
  for (std::size_t j = 0; j < times.size(); ++j) {
    straight_worst = std::max(straight_worst, (fs.log.rows[j + 1].s_E - p.path[j].position).norm());
  }
  EXPECT_GT(straight_worst, 0.5);
  std::printf("path: largest open-loop miss %.3g m over %zu path points (rms %.3g m; without the path %.3g m); "
              "effort %.6g rad^2/s, %d iterations\n",
              worst, times.size(), r.path_rms, straight_worst, r.effort, r.iterations);
}

TEST(Design, PitchFlipFlownByLieGroupMethodsNotByEulerAngles) {
  const DesignProblem p = flipProblem();
  DesignOptions o;
  o.intervals = 16;
  o.step = 0.01;
  o.position_tolerance = kFlipPositionTol;
  o.attitude_tolerance = kFlipAttitudeTol;
  o.velocity_tolerance = kFlipRestTol;
  const DesignReport r = designSchedule(p, o);
  ASSERT_TRUE(r.reachable) << r.limiting << " (" << r.termination << ")";
  // the quarter attitudes are met, not only the end (reachable counts them)
  EXPECT_LT(r.waypoint_attitude_miss, kFlipAttitudeTol);
  EXPECT_GT(r.waypoint_attitude_miss, 0.0);  // measured, not skipped
  expectInsideLimits(p, r.schedule);
  expectFlownOpenLoop(p, r.schedule, kFlipPositionTol, kFlipAttitudeTol, kFlipRestTol);
  // it is a flip: halfway, the vehicle is upside down (3^B within 0.1 rad of -3^E)
  const ScheduleFlight f = simulateSchedule(p.vehicle, r.schedule, p.start, 0.005, "rkmk4", p.duration / 2);
  ASSERT_EQ(f.log.rows.size(), 3u);
  const Eigen::Vector3d up_B_in_E = f.log.rows[1].q_EB * Eigen::Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::clamp(-up_B_in_E.z(), -1.0, 1.0)), 0.1);
  // ZYX Euler angles (seed 000 eq 5.20a) reach pitch 90 deg and stop there
  // (gimbal lock), at every step size
  for (double h : {0.01, 0.005, 0.0025}) {
    try {
      simulateSchedule(p.vehicle, r.schedule, p.start, h, "euler-angles-rk4");
      ADD_FAILURE() << "euler-angles-rk4 flew the flip at h = " << h;
    } catch (const IntegrationError& e) {
      EXPECT_EQ(e.status(), IntegrationStatus::kSingularity) << e.what();
      EXPECT_NE(std::string(e.what()).find("gimbal-lock"), std::string::npos) << e.what();
    }
  }
}

TEST(Design, UnreachableTargetIsReportedWithTheRotorLimits) {
  DesignProblem p;
  p.vehicle = quad::presets::hummingbird();
  p.start = hoverAtOrigin();
  p.duration = 0.5;
  p.target = atRest(Eigen::Vector3d(10.0, 0.0, 0.0));
  DesignOptions o;
  o.intervals = 5;
  o.step = kDesignStep;
  o.max_iterations = 50;
  const DesignReport r = designSchedule(p, o);
  EXPECT_FALSE(r.reachable);
  EXPECT_GT(r.position_miss, 1.0);  // 10 m in 0.5 s needs 160 m/s^2 at rest-to-rest; the vehicle has ~3.6 g
  EXPECT_GT(r.knots_at_upper + r.knots_at_lower, 0);
  EXPECT_NE(r.limiting.find("rotor speed limits"), std::string::npos) << r.limiting;
  EXPECT_NE(r.limiting.find("open-loop miss"), std::string::npos) << r.limiting;
  // the schedule is still the optimiser's, inside the limits
  expectInsideLimits(p, r.schedule);
}

TEST(Design, TerminalResidualJetDerivativesMatchCentralDifferences) {
  const DesignProblem p = takeOffProblem();
  DesignOptions o;
  o.intervals = 4;
  o.step = 0.05;
  // a schedule away from hover, so that every part of the residual moves
  const Eigen::Vector4d hover = hoverSpeeds(p.vehicle);
  std::vector<Eigen::Vector4d> w;
  for (int k = 0; k <= o.intervals; ++k) {
    w.push_back(hover.cwiseProduct(Eigen::Vector4d(1.0 + 0.02 * k, 1.0 - 0.01 * k, 1.0 + 0.015 * (k % 2), 1.0)));
  }
  // central differences of step 1e-3 rad/s on speeds ~440 rad/s: truncation
  // ~ d3r h^2 and round-off ~ eps r / h, both below 1e-8 of the derivatives
  constexpr double kH = 1e-3;
  for (int knot : {0, 2, 4}) {
    const TerminalJacobian J = terminalResidual(p, o, w, knot);
    for (int j = 0; j < 4; ++j) {
      std::vector<Eigen::Vector4d> wp = w, wm = w;
      wp[static_cast<std::size_t>(knot)](j) += kH;
      wm[static_cast<std::size_t>(knot)](j) -= kH;
      const Eigen::Matrix<double, 12, 1> cd =
          (terminalResidual(p, o, wp, knot).residual - terminalResidual(p, o, wm, knot).residual) / (2 * kH);
      const double scale = std::max(cd.norm(), 1e-12);
      EXPECT_LT((J.d_knot.col(j) - cd).norm() / scale, 1e-6) << "knot " << knot << " rotor " << j << "\nJet "
                                                             << J.d_knot.col(j).transpose() << "\nCD  "
                                                             << cd.transpose();
    }
  }
}

/// A tilted, moving, spinning start and an end that is not the reached
/// state: an interval away from any solution.
const QuadState<double> kY0{SO3xR3d::fromRotationTranslationUnchecked(SO3d::exp(Eigen::Vector3d(0.3, -0.2, 0.5)),
                                                                      Eigen::Vector3d(0.5, -1.0, 2.0)),
                            (Eigen::Matrix<double, 6, 1>() << 0.4, -0.3, 0.2, 0.5, -0.4, 0.3).finished()};
const QuadState<double> kY1{SO3xR3d::fromRotationTranslationUnchecked(SO3d::exp(Eigen::Vector3d(-0.1, 0.4, 0.2)),
                                                                      Eigen::Vector3d(0.7, -1.1, 2.3)),
                            (Eigen::Matrix<double, 6, 1>() << 0.1, 0.2, -0.3, 0.2, 0.1, -0.2).finished()};

/// The hand-assembled defect Jacobian (Jet through the integrator for the
/// start attitude, rate and controls; analytic for the start position and
/// velocity and for y1) against central differences in the same tangent
/// coordinates, every column: 12 for y0, 4 per control, 12 for y1.
void expectDefectJacobian(const DesignProblem& p, const DesignOptions& o, double t0, double t1, double ta, double tb,
                          const std::vector<Eigen::Vector4d>& controls, const std::string& label) {
  const DefectJacobianN J = intervalDefect(p, o, t0, t1, ta, tb, kY0, controls, kY1);
  const int nc = static_cast<int>(controls.size()), cols = 24 + 4 * nc;
  ASSERT_EQ(J.d_tangent.cols(), cols);
  const auto residual = [&](int col, double e) {
    QuadState<double> a = kY0, b = kY1;
    std::vector<Eigen::Vector4d> v = controls;
    Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
    if (col < 6) {
      d(col) = e;
      a.X = a.X.rplus(d);
    } else if (col < 12) {
      a.x(col - 6) += e;
    } else if (col < 12 + 4 * nc) {
      v[static_cast<std::size_t>((col - 12) / 4)]((col - 12) % 4) += e;
    } else if (col < 18 + 4 * nc) {
      d(col - 12 - 4 * nc) = e;
      b.X = b.X.rplus(d);
    } else {
      b.x(col - 18 - 4 * nc) += e;
    }
    return intervalDefect(p, o, t0, t1, ta, tb, a, v, b).residual;
  };
  EXPECT_LT((J.residual - residual(0, 0.0)).norm(), 1e-12) << label;
  for (int col = 0; col < cols; ++col) {
    // steps: 1e-5 in the states (rad, m, m/s, rad/s of order 1), 1e-3
    // rad/s on speeds ~440 rad/s; truncation ~ h^2 and round-off ~ eps/h
    // both far below 1e-6 of the columns
    const bool speed = col >= 12 && col < 12 + 4 * nc;
    const double h = speed ? 1e-3 : 1e-5;
    const Eigen::Matrix<double, 12, 1> cd = (residual(col, h) - residual(col, -h)) / (2 * h);
    const double scale = std::max(cd.norm(), 1e-9);
    EXPECT_LT((J.d_tangent.col(col) - cd).norm() / scale, 1e-6)
        << label << " column " << col << "\nJacobian " << J.d_tangent.col(col).transpose() << "\nCD       "
        << cd.transpose();
  }
}

TEST(Design, IntervalDefectJacobianMatchesCentralDifferences) {
  // Linear intervals, three integrators, and RKMK4 with drag (the start
  // velocity then goes through the integrator, a second Jet flight); the
  // 12 x 32 intervalDefect of the linear API is the general one.
  const DesignProblem p = takeOffProblem();
  DesignProblem dragged = p;
  dragged.vehicle.linear_drag = Eigen::Vector3d(0.1, 0.12, 0.2);
  const Eigen::Vector4d hover = hoverSpeeds(p.vehicle);
  const Eigen::Vector4d w0 = hover.cwiseProduct(Eigen::Vector4d(1.03, 0.98, 1.01, 1.0));
  const Eigen::Vector4d w1 = hover.cwiseProduct(Eigen::Vector4d(0.97, 1.02, 1.0, 1.04));
  for (const char* integrator : {"rkmk4", "cf4", "lie-euler", "rkmk4 with drag"}) {
    const bool drag = std::string(integrator) == "rkmk4 with drag";
    DesignOptions o;
    o.integrator = drag ? "rkmk4" : integrator;
    o.step = 0.05;
    o.defect_weight = 2.0;  // the weight must scale every column
    const double t0 = 1.0, t1 = 1.35;
    expectDefectJacobian(drag ? dragged : p, o, t0, t1, t0, t1, {w0, w1}, integrator);
    const DefectJacobian J = intervalDefect(drag ? dragged : p, o, t0, t1, kY0, w0, w1, kY1);
    EXPECT_EQ(J.d_tangent, intervalDefect(drag ? dragged : p, o, t0, t1, t0, t1, kY0, {w0, w1}, kY1).d_tangent);
  }
}

TEST(Design, BSplineDefectJacobianMatchesCentralDifferences) {
  // A B-spline interval reads four control blocks (two Jet flights); the
  // shooting interval [ta, tb] is a part of its knot interval [t0, t1] (as
  // when a path point splits it). All 40 tangent columns, with and without drag.
  DesignProblem p = takeOffProblem();
  const Eigen::Vector4d hover = hoverSpeeds(p.vehicle);
  const std::vector<Eigen::Vector4d> c{hover.cwiseProduct(Eigen::Vector4d(1.03, 0.98, 1.01, 1.0)),
                                       hover.cwiseProduct(Eigen::Vector4d(0.97, 1.02, 1.0, 1.04)),
                                       hover.cwiseProduct(Eigen::Vector4d(1.01, 1.0, 0.96, 1.02)),
                                       hover.cwiseProduct(Eigen::Vector4d(0.99, 1.05, 1.02, 0.97))};
  for (bool drag : {false, true}) {
    p.vehicle.linear_drag = drag ? Eigen::Vector3d(0.1, 0.12, 0.2) : Eigen::Vector3d::Zero();
    DesignOptions o;
    o.integrator = "cf4";
    o.step = 0.05;
    o.interpolation = Interpolation::kBSpline;
    expectDefectJacobian(p, o, 1.0, 1.4, 1.1, 1.37, c, drag ? "bspline, drag" : "bspline");
  }
}

TEST(Design, InvalidProblemsAreRefusedByName) {
  DesignProblem p = takeOffProblem();
  DesignOptions o;
  const auto expectError = [&](const DesignProblem& q, const DesignOptions& oo, const char* needle) {
    try {
      designSchedule(q, oo);
      ADD_FAILURE() << "accepted; expected an error with '" << needle << "'";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  DesignProblem q = p;
  q.duration = std::numeric_limits<double>::quiet_NaN();
  expectError(q, o, "duration");
  q = p;
  q.target = StateTarget{};
  expectError(q, o, "asks for nothing");
  q = p;
  q.waypoints = {positionAt(q.duration * 2, {0, 0, 0})};
  expectError(q, o, "waypoint 0");
  q = p;
  q.vehicle = quad::presets::seedGeneric();  // max_rotor_speed 0: unlimited
  expectError(q, o, "no rotor speed limit");
  q = p;
  q.max_speed = 100.0;  // below hover
  expectError(q, o, "cannot hover");
  DesignOptions bad = o;
  bad.integrator = "euler-angles-rk4";
  expectError(p, bad, "design integrators are");
  bad.integrator = "no-such-method";
  expectError(p, bad, "unknown integrator");
  bad = o;
  bad.interpolation = Interpolation::kZeroOrderHold;
  expectError(p, bad, "the design interpolations are: linear, bspline");
  bad = o;
  bad.interpolation = Interpolation::kBSpline;
  bad.numeric_diff = true;
  expectError(p, bad, "numeric_diff supports linear schedules only");
  q = p;
  q.path = {{q.duration * 0.5, Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0)}};
  expectError(q, o, "path point 0 position is not finite");
  q.path = {{0.0, Eigen::Vector3d::Zero()}};
  expectError(q, o, "path point 0 at t = 0 s is not inside");
  q.path = {{1.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d::Ones()}};
  expectError(q, o, "two path points at the same time");
  q.path = {{1.0, Eigen::Vector3d::Zero()}};
  q.path_weight = 0.0;
  expectError(q, o, "path_weight 0 must be positive");
  EXPECT_THROW(samplePath({{0.0, Eigen::Vector3d::Zero()}}, 3), InvalidArgument);
  EXPECT_THROW(samplePath({{1.0, Eigen::Vector3d::Zero()}, {0.5, Eigen::Vector3d::Ones()}}, 3), InvalidArgument);
  const std::vector<PathPoint> sampled = samplePath({{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(3, 0, 0)},
                                                     {2.0, Eigen::Vector3d(3, 3, 0)}}, 2);
  ASSERT_EQ(sampled.size(), 4u);
  EXPECT_DOUBLE_EQ(sampled[1].time, 2.0 / 3.0);
  EXPECT_LT((sampled[1].position - Eigen::Vector3d(2, 0, 0)).norm(), 1e-15);
  EXPECT_LT((sampled[2].position - Eigen::Vector3d(3, 1, 0)).norm(), 1e-15);
}

}  // namespace
}  // namespace liedyn::design
