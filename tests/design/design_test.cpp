// Open-loop design by direct multiple shooting (liedyn/design/design.hpp):
// seed 001's square and take-off-forward found by the solver and flown open
// loop by simulateSchedule with several integrators and steps; a pitch flip,
// which the ZYX Euler-angle baseline cannot fly; an unreachable target
// reported with its limiting constraint; Jet derivatives of the terminal
// residual against central differences.
//
// Vehicle: the AscTec Hummingbird preset (RotorS values, max 838 rad/s, the
// vehicle of docs/quadcopter.md's hand-designed square). Few knots and a
// coarse design step keep the runtime to seconds; docs/open-loop-design.md
// has finer runs.
#include <cmath>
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
/// (none of them the design's), the end within the tolerances.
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

TEST(Design, IntervalDefectJacobianMatchesCentralDifferences) {
  // The hand-assembled defect Jacobian of the AutoDiff path (Jet through the
  // integrator for y0 and the knots, analytic for y1) against central
  // differences in the same tangent coordinates, on an interval away from
  // any solution: tilted, moving, spinning, y1 not the reached state.
  const DesignProblem p = takeOffProblem();
  const Eigen::Vector4d hover = hoverSpeeds(p.vehicle);
  const Eigen::Vector4d w0 = hover.cwiseProduct(Eigen::Vector4d(1.03, 0.98, 1.01, 1.0));
  const Eigen::Vector4d w1 = hover.cwiseProduct(Eigen::Vector4d(0.97, 1.02, 1.0, 1.04));
  const QuadState<double> y0{SO3xR3d::fromRotationTranslationUnchecked(SO3d::exp(Eigen::Vector3d(0.3, -0.2, 0.5)),
                                                                       Eigen::Vector3d(0.5, -1.0, 2.0)),
                             (Eigen::Matrix<double, 6, 1>() << 0.4, -0.3, 0.2, 0.5, -0.4, 0.3).finished()};
  const QuadState<double> y1{SO3xR3d::fromRotationTranslationUnchecked(SO3d::exp(Eigen::Vector3d(-0.1, 0.4, 0.2)),
                                                                       Eigen::Vector3d(0.7, -1.1, 2.3)),
                             (Eigen::Matrix<double, 6, 1>() << 0.1, 0.2, -0.3, 0.2, 0.1, -0.2).finished()};
  for (const char* integrator : {"rkmk4", "cf4", "lie-euler"}) {
    DesignOptions o;
    o.integrator = integrator;
    o.step = 0.05;
    o.defect_weight = 2.0;  // the weight must scale every column
    const double t0 = 1.0, t1 = 1.35;
    const DefectJacobian J = intervalDefect(p, o, t0, t1, y0, w0, w1, y1);
    // the residual column of a perturbation in column c
    const auto residual = [&](int c, double e) {
      QuadState<double> a = y0, b = y1;
      Eigen::Vector4d v0 = w0, v1 = w1;
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      if (c < 6) {
        d(c) = e;
        a.X = a.X.rplus(d);
      } else if (c < 12) {
        a.x(c - 6) += e;
      } else if (c < 16) {
        v0(c - 12) += e;
      } else if (c < 20) {
        v1(c - 16) += e;
      } else if (c < 26) {
        d(c - 20) = e;
        b.X = b.X.rplus(d);
      } else {
        b.x(c - 26) += e;
      }
      return intervalDefect(p, o, t0, t1, a, v0, v1, b).residual;
    };
    EXPECT_LT((J.residual - residual(0, 0.0)).norm(), 1e-12);
    for (int c = 0; c < 32; ++c) {
      // steps: 1e-5 in the states (rad, m, m/s, rad/s of order 1), 1e-3
      // rad/s on speeds ~440 rad/s; truncation ~ h^2 and round-off ~ eps/h
      // both far below 1e-6 of the columns
      const double h = (c >= 12 && c < 20) ? 1e-3 : 1e-5;
      const Eigen::Matrix<double, 12, 1> cd = (residual(c, h) - residual(c, -h)) / (2 * h);
      const double scale = std::max(cd.norm(), 1e-9);
      EXPECT_LT((J.d_tangent.col(c) - cd).norm() / scale, 1e-6)
          << integrator << " column " << c << "\nJacobian " << J.d_tangent.col(c).transpose() << "\nCD       "
          << cd.transpose();
    }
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
}

}  // namespace
}  // namespace liedyn::design
