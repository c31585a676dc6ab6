#include "balancebot/analysis/umbmark.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

namespace bb {
namespace {


TEST(Umbmark, WorkedExample) {
  // L = 1 m, b = 0.2 m, one run each way:
  //   cw return error  (-0.05, -0.05), ccw return error (0.01, -0.01).
  // alpha = (x_cw + x_ccw)/(-4L) = (-0.05 + 0.01)/(-4) = 0.01 rad
  //       = (y_cw - y_ccw)/(-4L) = (-0.05 + 0.01)/(-4) = 0.01 rad
  // beta  = (x_cw - x_ccw)/(-4L) = (-0.05 - 0.01)/(-4) = 0.015 rad
  //       = (y_cw + y_ccw)/(-4L) = (-0.05 - 0.01)/(-4) = 0.015 rad
  // R = (L/2)/sin(beta/2) = 0.5 / sin(0.0075) = 0.5 / 0.00749993 = 66.6673 m
  // E_d = (R + b/2)/(R - b/2) = 66.7673 / 66.5673 = 1.0030045
  // E_b = 90 / (90 - 0.5730 deg) = 1.5707963 / 1.5607963 = 1.0064070
  // c_L = 2/(E_d + 1) = 2/2.0030045 = 0.9985000, c_R = 2/(1/E_d + 1) = 1.0015000
  // E_max,syst = max(|(-0.05,-0.05)|, |(0.01,-0.01)|) = 0.0707107 m
  const UmbmarkResult r = umbmark(1.0, 0.2, {{-0.05, -0.05}}, {{0.01, -0.01}});
  EXPECT_NEAR(r.alpha_x_rad, 0.01, 1e-15);
  EXPECT_NEAR(r.alpha_y_rad, 0.01, 1e-15);
  EXPECT_NEAR(r.beta_x_rad, 0.015, 1e-15);
  EXPECT_NEAR(r.beta_y_rad, 0.015, 1e-15);
  EXPECT_NEAR(r.alpha_rad, 0.01, 1e-15);
  EXPECT_NEAR(r.beta_rad, 0.015, 1e-15);
  EXPECT_NEAR(r.e_d, 1.0030045, 1e-7);
  EXPECT_NEAR(r.e_b, 1.0064070, 1e-7);
  EXPECT_NEAR(r.c_left, 0.9985000, 1e-7);
  EXPECT_NEAR(r.c_right, 1.0015000, 1e-7);
  EXPECT_NEAR(r.e_max_syst_m, 0.05 * std::sqrt(2.0), 1e-15);
  // The corrected geometry keeps the mean radius and scales the baseline.
  const WheelGeometry g = apply_umbmark({0.04, 0.04, 0.2, 1000}, r);
  EXPECT_NEAR(0.5 * (g.left_radius_m + g.right_radius_m), 0.04, 1e-15);
  EXPECT_NEAR(g.right_radius_m / g.left_radius_m, r.e_d, 1e-12);
  EXPECT_NEAR(g.baseline_m, 0.2 * 1.0064070, 1e-7);
}

TEST(Umbmark, CentresOfGravityAverageTheRuns) {
  // Two cw runs (-0.04, -0.06) and (-0.06, -0.04) have the centre (-0.05, -0.05): the
  // same answer as the worked example.
  const UmbmarkResult r = umbmark(1.0, 0.2, {{-0.04, -0.06}, {-0.06, -0.04}}, {{0.01, -0.01}});
  EXPECT_NEAR(r.cg_cw.x_m, -0.05, 1e-15);
  EXPECT_NEAR(r.alpha_rad, 0.01, 1e-15);
  EXPECT_NEAR(r.beta_rad, 0.015, 1e-15);
}

TEST(Umbmark, NoErrorMeansNoCorrection) {
  const UmbmarkResult r = umbmark(4.0, 0.3, {{0, 0}}, {{0, 0}});
  EXPECT_EQ(r.e_d, 1.0);
  EXPECT_EQ(r.e_b, 1.0);
  EXPECT_EQ(r.c_left, 1.0);
  EXPECT_EQ(r.c_right, 1.0);
}

TEST(Umbmark, RefusesBadInput) {
  EXPECT_THROW(umbmark(0.0, 0.2, {{0, 0}}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(umbmark(1.0, -0.2, {{0, 0}}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(umbmark(1.0, 0.2, {}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(umbmark(1.0, 0.2, {{0, 0}}, {{std::nan(""), 0}}), std::invalid_argument);
  EXPECT_THROW(umbmark(1.0, 0.2, {{-5, -5}}, {{5, -5}}), std::invalid_argument);
}

/// Kinematic square: the robot drives legs of `side` and 90 deg turns exactly as its
/// odometry (geometry `odo`) measures them, while the wheels really have geometry
/// `real`. Returns the true end position minus the odometry's (the origin).
Point2 kinematic_square(const WheelGeometry& real, const WheelGeometry& odo, double side, bool ccw) {
  Pose2 truth;
  const double turn_sign = ccw ? 1.0 : -1.0;
  for (int leg = 0; leg < 4; ++leg) {
    // Straight leg: both wheels turn by the angle that gives `side` in odometry.
    // (Odometry's own dpsi = (r_R - r_L) a / b would be non-zero for unequal odo radii; the
    // controller keeps the odometry straight, so the wheel angles are a_L r_L = a_R r_R = side.)
    const double a_l = side / odo.left_radius_m, a_r = side / odo.right_radius_m;
    const int steps = 200;
    for (int i = 0; i < steps; ++i) {
      const double dl = real.left_radius_m * a_l / steps, dr = real.right_radius_m * a_r / steps;
      truth = integrate_arc(truth, 0.5 * (dl + dr), (dr - dl) / real.baseline_m);
    }
    // Turn in place by 90 deg in odometry: r_R a_R + r_L a_L = b pi/2, with a_R r_R = a_L r_L.
    const double arc = odo.baseline_m * std::numbers::pi / 4;  // each wheel's odometry travel
    const double t_l = -turn_sign * arc / odo.left_radius_m, t_r = turn_sign * arc / odo.right_radius_m;
    for (int i = 0; i < steps; ++i) {
      const double dl = real.left_radius_m * t_l / steps, dr = real.right_radius_m * t_r / steps;
      truth = integrate_arc(truth, 0.5 * (dl + dr), (dr - dl) / real.baseline_m);
    }
  }
  return {truth.x_m, truth.y_m};
}

TEST(Umbmark, RecoversTheWheelRatioAndBaselineOfAKinematicRobot) {
  // Real robot: left wheel 1 % larger, baseline 2 % larger than the odometry assumes.
  // Expected E_d = D_R/D_L = 1/1.01 = 0.990099. The turns scale with the mean wheel
  // radius over the baseline, (1 + 1.01)/2 / 1.02, and UMBmark keeps the mean radius, so
  // the baseline it finds is relative to that: E_b = 1.02 / 1.005 = 1.014925 (first order).
  const WheelGeometry odo{0.04025, 0.04025, 0.206, 979.62};
  WheelGeometry real = odo;
  real.left_radius_m *= 1.01;
  real.baseline_m *= 1.02;
  const double side = 1.0;
  const Point2 cw = kinematic_square(real, odo, side, false);
  const Point2 ccw = kinematic_square(real, odo, side, true);
  const UmbmarkResult r = umbmark(side, odo.baseline_m, {cw}, {ccw});
  // Signs: the larger left wheel makes legs curve right (beta < 0); the wider real
  // baseline makes turns short (alpha > 0).
  EXPECT_LT(r.beta_rad, 0.0);
  EXPECT_GT(r.alpha_rad, 0.0);
  EXPECT_NEAR(r.e_d, 1.0 / 1.01, 2e-3);
  EXPECT_NEAR(r.e_b, 1.02 / 1.005, 1e-3);
  // After the correction the return error shrinks well over five-fold.
  const WheelGeometry fixed = apply_umbmark(odo, r);
  const Point2 cw2 = kinematic_square(real, fixed, side, false);
  const Point2 ccw2 = kinematic_square(real, fixed, side, true);
  const double before = std::max(std::hypot(cw.x_m, cw.y_m), std::hypot(ccw.x_m, ccw.y_m));
  const double after = std::max(std::hypot(cw2.x_m, cw2.y_m), std::hypot(ccw2.x_m, ccw2.y_m));
  EXPECT_GT(before, 0.05);
  EXPECT_LT(after * 5.0, before) << "before " << before << " after " << after;
  std::printf("kinematic UMBmark: E_d %.6f E_b %.6f, return error %.4f m -> %.4f m\n", r.e_d, r.e_b, before, after);
  // A second iteration (from the corrected geometry) gets closer still.
  const UmbmarkResult r2 = umbmark(side, fixed.baseline_m, {cw2}, {ccw2});
  const WheelGeometry fixed2 = apply_umbmark(fixed, r2);
  const Point2 cw3 = kinematic_square(real, fixed2, side, false);
  EXPECT_LT(std::hypot(cw3.x_m, cw3.y_m), std::hypot(cw2.x_m, cw2.y_m) + 1e-9);
}

}  // namespace
}  // namespace bb
