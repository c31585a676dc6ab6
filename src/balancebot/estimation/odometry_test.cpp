#include "balancebot/estimation/odometry.hpp"

#include "balancebot/model/robot_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {


/// Geometry with round numbers: N = 1000 counts/rev and r = 1/(2 pi) m, so one
/// count is 2 pi r / N = 1 mm of travel; baseline b = 0.2 m.
WheelGeometry mm_per_count() { return {1.0 / (2.0 * std::numbers::pi), 1.0 / (2.0 * std::numbers::pi), 0.2, 1000.0}; }

void expect_pose(const Pose2& p, double x, double y, double psi, double tol = 1e-12) {
  EXPECT_NEAR(p.x_m, x, tol);
  EXPECT_NEAR(p.y_m, y, tol);
  EXPECT_NEAR(p.psi_rad, psi, tol);
}

/// From the origin facing +x, `ds` along an arc turning by `dpsi`: the chord
/// ds sin(dpsi/2) / (dpsi/2) at heading dpsi/2, to 1e-15.
void expect_arc_from_origin(const Pose2& p, double ds, double dpsi) {
  const double half = dpsi / 2;
  EXPECT_NEAR(p.psi_rad, dpsi, 1e-15);
  const double chord = ds * std::sin(half) / half;
  EXPECT_NEAR(p.x_m, chord * std::cos(half), 1e-15);
  EXPECT_NEAR(p.y_m, chord * std::sin(half), 1e-15);
}

// ---- wheel travel (corrected eq. 37) ----

TEST(Odometry, WheelTravelIncludesTheRadius) {
  // Seed robot: ds = 2 pi r dE / N = 2 pi * 0.04025 * 979.62 / 979.62 = 0.252898 m per revolution.
  const WheelGeometry g;
  const WheelTravel w = wheel_travel(g, 979.62, -979.62 / 2);
  EXPECT_NEAR(w.left_m, 2 * std::numbers::pi * 0.04025, 1e-12);
  EXPECT_NEAR(w.right_m, -std::numbers::pi * 0.04025, 1e-12);
}

TEST(Odometry, PitchingInPlaceIsNoTravel) {
  // The body leans forward 0.1 rad over a wheel that stays put: the encoder sees the
  // wheel turn back by 0.1 rad relative to the body (dE = -0.1 N / 2 pi), the world
  // wheel angle is unchanged, so ds = r (2 pi dE / N + dtheta) = r (-0.1 + 0.1) = 0.
  const WheelGeometry g = mm_per_count();
  const double de = -0.1 * g.counts_per_rev / (2 * std::numbers::pi);
  const WheelTravel w = wheel_travel(g, de, de, 0.1);
  EXPECT_NEAR(w.left_m, 0.0, 1e-15);
  EXPECT_NEAR(w.right_m, 0.0, 1e-15);
}

// ---- (a) motion / arc model ----

TEST(ArcModel, StraightLineBranch) {
  // dE_L = dE_R = 100 counts -> ds_L = ds_R = 0.1 m; dpsi = (0.1 - 0.1)/0.2 = 0 -> straight branch.
  const WheelGeometry g = mm_per_count();
  expect_pose(arc_model_update({}, g, 100, 100), 0.1, 0.0, 0.0);
  // Facing +y (psi = pi/2) the same step moves +0.1 m in y.
  expect_pose(arc_model_update({1.0, 2.0, std::numbers::pi / 2}, g, 100, 100), 1.0, 2.1, std::numbers::pi / 2);
  // Backwards: -0.05 m along -x.
  expect_pose(arc_model_update({}, g, -50, -50), -0.05, 0.0, 0.0);
}

TEST(ArcModel, TurnInPlaceIsCounterClockwiseWhenTheRightWheelGoesForward) {
  // REP-103: dE_L = -100, dE_R = +100 -> ds_L = -0.1, ds_R = +0.1 m;
  // dpsi = (0.1 - (-0.1)) / 0.2 = +1 rad (counter-clockwise); ds = 0 -> no translation.
  const WheelGeometry g = mm_per_count();
  expect_pose(arc_model_update({0.3, -0.2, 0.5}, g, -100, 100), 0.3, -0.2, 1.5);
  expect_pose(arc_model_update({}, g, 100, -100), 0.0, 0.0, -1.0);
}

TEST(ArcModel, QuarterCircleOfRadiusHalfAMetre) {
  // Left turn of radius R = 0.5 m through dpsi = pi/2 (centre at (0, 0.5)):
  // ds_L = (R - b/2) dpsi = 0.4 * pi/2 = 0.628319 m -> 628.319 counts,
  // ds_R = (R + b/2) dpsi = 0.6 * pi/2 = 0.942478 m -> 942.478 counts.
  // Check: dpsi = (0.942478 - 0.628319)/0.2 = pi/2; ds = 0.785398 = R dpsi.
  // End: (R, R) = (0.5, 0.5), psi = pi/2; the chord is R sqrt(2) = 0.707107 at pi/4.
  const WheelGeometry g = mm_per_count();
  const double l = 400 * std::numbers::pi / 2, r = 600 * std::numbers::pi / 2;
  expect_pose(arc_model_update({}, g, l, r), 0.5, 0.5, std::numbers::pi / 2);
  // Mirror image: a right turn ends at (0.5, -0.5) facing -pi/2.
  expect_pose(arc_model_update({}, g, r, l), 0.5, -0.5, -std::numbers::pi / 2);
}

TEST(ArcModel, ExactArcDoesNotDependOnTheStepSize) {
  // The same quarter circle in 1000 steps lands on the same point (the exact arc
  // has no discretisation error on a constant-curvature path).
  const WheelGeometry g = mm_per_count();
  Pose2 p;
  const int n = 1000;
  for (int i = 0; i < n; ++i) p = arc_model_update(p, g, 400 * std::numbers::pi / 2 / n, 600 * std::numbers::pi / 2 / n);
  expect_pose(p, 0.5, 0.5, std::numbers::pi / 2, 1e-10);
}

TEST(ArcModel, BranchesAgreeAtTheThreshold) {
  // Just above and just below the threshold the arc and straight branches differ by
  // ds * dpsi^2 / 24 (the chord's Taylor term): below 1e-15 m for ds = 0.1 m.
  const WheelGeometry g = mm_per_count();
  const double below = 0.5 * kStraightLineThresholdRad * g.baseline_m * 1000;  // counts of differential
  const double above = 2.0 * kStraightLineThresholdRad * g.baseline_m * 1000;
  const Pose2 a = arc_model_update({}, g, 100 - below / 2, 100 + below / 2);
  const Pose2 b = arc_model_update({}, g, 100 - above / 2, 100 + above / 2);
  EXPECT_LT(std::abs(a.psi_rad), kStraightLineThresholdRad);
  EXPECT_GT(std::abs(b.psi_rad), kStraightLineThresholdRad);
  // y = ds sin(dpsi/2) ~ 0.1 * dpsi / 2 on both branches.
  EXPECT_NEAR(a.y_m, 0.1 * a.psi_rad / 2, 1e-15);
  EXPECT_NEAR(b.y_m, 0.1 * b.psi_rad / 2, 1e-15);
  // x = ds cos(dpsi/2) sinc(dpsi/2) ~ ds (1 - dpsi^2/6): within 1e-12 of 0.1 m.
  EXPECT_NEAR(a.x_m, 0.1, 1e-12);
  EXPECT_NEAR(b.x_m, 0.1, 1e-12);
}

TEST(ArcModel, UsesEachSidesRadiusAndTheBaseline) {
  // Right wheel radius 1 % larger: equal counts (100 each) give ds_L = 0.1,
  // ds_R = 0.101 m; dpsi = 0.001 / 0.2 = 0.005 rad; ds = 0.1005 m.
  WheelGeometry g = mm_per_count();
  g.right_radius_m *= 1.01;
  expect_arc_from_origin(arc_model_update({}, g, 100, 100), 0.1005, 0.005);
}

// ---- (b) velocity / instantaneous-centre model ----

TEST(IcrModel, StraightLineFallsBackToTheMotionModel) {
  // v_L = v_R = 0.1 m / 0.01 s = 10 m/s: R infinite -> motion model, straight line.
  const WheelGeometry g = mm_per_count();
  expect_pose(icr_model_update({}, g, 100, 100, 0.01), 0.1, 0.0, 0.0);
  expect_pose(icr_model_update({0, 0, std::numbers::pi}, g, 100, 100, 0.01), -0.1, 0.0, std::numbers::pi);
}

TEST(IcrModel, TurnInPlaceRotatesAboutTheRobot) {
  // v_L = -10, v_R = +10 m/s (dt = 0.01 s): R = b (v_R + v_L) / (2 (v_R - v_L)) = 0,
  // omega = 20 / 0.2 = 100 rad/s, omega dt = 1 rad; C_R = (x, y): pose rotates in place.
  const WheelGeometry g = mm_per_count();
  expect_pose(icr_model_update({0.3, -0.2, 0.5}, g, -100, 100, 0.01), 0.3, -0.2, 1.5);
}

TEST(IcrModel, QuarterCircleAboutTheCentre) {
  // dt = 1 s: v_L = 0.628319, v_R = 0.942478 m/s;
  // R = 0.2 (1.570796) / (2 * 0.314159) = 0.5 m; omega = 0.314159 / 0.2 = pi/2 rad/s;
  // C_R = (0 - 0.5 sin 0, 0 + 0.5 cos 0) = (0, 0.5) (eq. 41 with psi);
  // rotating (0, -0.5) about C_R by pi/2 gives (0.5, 0) + C_R = (0.5, 0.5).
  const WheelGeometry g = mm_per_count();
  const double l = 400 * std::numbers::pi / 2, r = 600 * std::numbers::pi / 2;
  expect_pose(icr_model_update({}, g, l, r, 1.0), 0.5, 0.5, std::numbers::pi / 2);
  expect_pose(icr_model_update({}, g, r, l, 1.0), 0.5, -0.5, -std::numbers::pi / 2);
  // Starting facing +y at (1, 1): centre (1 - 0.5 sin(pi/2), 1 + 0.5 cos(pi/2)) = (0.5, 1);
  // after a quarter turn the robot is at (0.5, 1.5) facing -x.
  expect_pose(icr_model_update({1, 1, std::numbers::pi / 2}, g, l, r, 1.0), 0.5, 1.5, std::numbers::pi, 1e-12);
}

TEST(IcrModel, AgreesWithTheArcModelOnEveryStep) {
  // The ICR rotation and the exact arc are the same motion: both models fed the same
  // counts stay together (up to rounding).
  const WheelGeometry g;
  Pose2 a, b;
  for (int i = 0; i < 2000; ++i) {
    const double dl = 10.0 + 7.0 * std::sin(i * 0.01), dr = 10.0 + 5.0 * std::cos(i * 0.013);
    a = arc_model_update(a, g, dl, dr);
    b = icr_model_update(b, g, dl, dr, 0.01);
  }
  expect_pose(b, a.x_m, a.y_m, a.psi_rad, 1e-9);
  EXPECT_GT(std::hypot(a.x_m, a.y_m), 1.0);  // it really went somewhere
}

TEST(IcrModel, NonPositivePeriodLeavesThePose) {
  const WheelGeometry g = mm_per_count();
  expect_pose(icr_model_update({1, 2, 3}, g, 100, 200, 0.0), 1, 2, 3);
}

// ---- (c) gyro-fused model ----

TEST(GyroModel, TurnRateFromTheGyroWithItsBiasRemoved) {
  // Wheels report a straight 0.1 m (dE = 100 each), the gyro reads 0.52 rad/s with a
  // 0.02 rad/s bias: dpsi = (0.52 - 0.02) * 0.01 = 0.005 rad; the pose moves along the
  // arc of R = ds / dpsi = 20 m: chord = 0.1 sin(0.0025)/0.0025 at heading 0.0025.
  const WheelGeometry g = mm_per_count();
  expect_arc_from_origin(gyro_model_update({}, g, 100, 100, 0.52, 0.02, 0.01), 0.1, 0.005);
}

TEST(GyroModel, StraightBranchWhenTheGyroReadsItsBias) {
  const WheelGeometry g = mm_per_count();
  expect_pose(gyro_model_update({}, g, 100, 100, 0.02, 0.02, 0.01), 0.1, 0.0, 0.0);
}

TEST(GyroModel, QuarterCircleAndTurnInPlace) {
  // Quarter circle: ds = 0.785398 m from the wheels, gyro pi/2 rad/s for 1 s -> (0.5, 0.5).
  const WheelGeometry g = mm_per_count();
  const double l = 400 * std::numbers::pi / 2, r = 600 * std::numbers::pi / 2;
  expect_pose(gyro_model_update({}, g, l, r, std::numbers::pi / 2, 0.0, 1.0), 0.5, 0.5, std::numbers::pi / 2);
  // Turn in place: ds = 0, gyro -1 rad/s for 1 s -> heading -1, no translation.
  expect_pose(gyro_model_update({0.2, 0.1, 0}, g, 100, -100, -1.0, 0.0, 1.0), 0.2, 0.1, -1.0);
}

TEST(GyroModel, YawRateProjection) {
  // Pitched by theta, a pure yaw rate psi_dot appears as omega_z = psi_dot cos(theta),
  // omega_x = -psi_dot sin(theta); the projection recovers psi_dot = 1.
  const double th = 0.3;
  EXPECT_NEAR(yaw_rate_from_gyro(-std::sin(th), std::cos(th), 0.0, th), 1.0, 1e-15);
  EXPECT_NEAR(yaw_rate_from_gyro(0.0, 0.7, 0.2, 0.0), 0.5, 1e-15);
}

// ---- tracker ----

TEST(OdometryTracker, RunsThreeModelsAndTheTravelledDistance) {
  OdometryParams p;
  p.model = OdometryModel::icr;
  p.gyro_bias_window_s = 0.0;
  OdometryTracker t(mm_per_count(), p);
  OdometryInput in;
  in.enc_left = 1000;
  in.enc_right = 1000;
  t.update(in);  // first call: latches the encoders, no motion
  expect_pose(t.arc(), 0, 0, 0);
  // Turn in place in one 1 s step: dE = -/+100 -> dpsi = 0.2/0.2 = 1 rad; gyro agreeing (1 rad/s).
  in.dt_s = 1.0;
  in.enc_left = 1000 - 100;
  in.enc_right = 1000 + 100;
  in.gyro_z_radps = 1.0;
  t.update(in);
  expect_pose(t.arc(), 0, 0, 1.0);
  expect_pose(t.icr(), 0, 0, 1.0);
  expect_pose(t.gyro(), 0, 0, 1.0);
  EXPECT_EQ(&t.pose(), &t.icr());
  // Then 200 counts forward on both: 0.2 m along heading 1 rad; d = 0.2 m.
  in.enc_left += 200;
  in.enc_right += 200;
  in.gyro_z_radps = 0.0;
  t.update(in);
  expect_pose(t.arc(), 0.2 * std::cos(1.0), 0.2 * std::sin(1.0), 1.0);
  EXPECT_NEAR(t.distance_m(), 0.2, 1e-15);
}

TEST(OdometryTracker, LearnsTheGyroBiasWhileStillThenFreezesIt) {
  OdometryParams p;
  p.gyro_bias_radps = 0.01;
  p.gyro_bias_window_s = 0.5;
  OdometryTracker t(mm_per_count(), p);
  OdometryInput in;
  in.still = true;
  in.gyro_z_radps = 0.04;  // true bias 0.04 = configured 0.01 + learned 0.03
  for (int i = 0; i < 100; ++i) t.update(in);
  EXPECT_NEAR(t.gyro_bias_radps(), 0.04, 1e-12);
  expect_pose(t.gyro(), 0, 0, 0, 1e-12);  // the still robot's gyro heading stays put
  in.still = false;
  in.gyro_z_radps = 0.5;  // now turning: the estimate must not move
  t.update(in);
  EXPECT_NEAR(t.gyro_bias_radps(), 0.04, 1e-12);
  EXPECT_NEAR(t.gyro().psi_rad, (0.5 - 0.04) * 0.01, 1e-12);
}

TEST(OdometryTracker, GyroDropoutBorrowsTheEncoderTurn) {
  OdometryParams p;
  p.gyro_bias_window_s = 0.0;
  OdometryTracker t(mm_per_count(), p);
  OdometryInput in;
  t.update(in);
  in.enc_left = -100;
  in.enc_right = 100;
  in.gyro_valid = false;
  in.gyro_z_radps = 123.0;  // garbage on a dropout
  t.update(in);
  EXPECT_NEAR(t.gyro().psi_rad, 1.0, 1e-12);
}

TEST(Odometry, GeometryFromTheConfiguration) {
  RobotParams robot;
  OdometryParams o;
  WheelGeometry g = odometry_geometry(o, robot);
  EXPECT_EQ(g.left_radius_m, robot.wheel_radius_m);
  EXPECT_EQ(g.right_radius_m, robot.wheel_radius_m);
  EXPECT_EQ(g.baseline_m, robot.baseline_m);
  EXPECT_EQ(g.counts_per_rev, robot.encoder_counts_per_rev);
  o.left_wheel_radius_m = 0.0405;
  o.baseline_m = 0.21;
  g = odometry_geometry(o, robot);
  EXPECT_EQ(g.left_radius_m, 0.0405);
  EXPECT_EQ(g.right_radius_m, robot.wheel_radius_m);
  EXPECT_EQ(g.baseline_m, 0.21);
}

TEST(Odometry, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-3 * std::numbers::pi / 2), std::numbers::pi / 2, 1e-15);
  EXPECT_DOUBLE_EQ(wrap_angle(std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(wrap_angle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(wrap_angle(0.1 + 8 * std::numbers::pi), 0.1, 1e-14);
}

}  // namespace
}  // namespace bb
