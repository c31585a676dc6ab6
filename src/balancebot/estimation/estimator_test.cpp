#include "balancebot/estimation/estimator.hpp"

#include "balancebot/model/robot_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {

/// The sections the estimator is built from (seed robot by default).
struct Sections {
  EstimationParams estimation;
  RobotParams robot;
  MotorPair motors;
  struct {
    double dt_s = 0.01;
  } control;
};

EstimatorConstants make_estimator_constants(const Sections& c) {
  return bb::make_estimator_constants(c.estimation, c.robot, c.motors, c.control.dt_s);
}

SensorSample at_rest(double theta, double g = 9.81) {
  SensorSample s;
  s.accel_mps2 = {-g * std::sin(theta), 0.0, g * std::cos(theta)};
  s.battery_v = 12.0;
  return s;
}

TEST(Estimator, AccelerometerPitchIsAtan2OfMinusXOverZ) {
  // Leaning forward 0.2 rad: specific force g [-sin 0.2, 0, cos 0.2].
  EXPECT_NEAR(accel_pitch_rad(at_rest(0.2).accel_mps2), 0.2, 1e-12);
  EXPECT_NEAR(accel_pitch_rad(at_rest(-0.5).accel_mps2), -0.5, 1e-12);
}

TEST(Estimator, StartsAtTheAccelerometerAngleAndStaysThereAtRest) {
  const Sections cfg;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  for (int k = 0; k < 200; ++k) estimator_update(c, s, at_rest(0.1), true);
  EXPECT_NEAR(s.est.theta_rad, 0.1, 1e-9);
  EXPECT_NEAR(s.est.theta_dot_radps, 0.0, 1e-12);
}

TEST(Estimator, ComplementaryFilterFollowsTheGyroAboveCrossover) {
  // Gyro says 1 rad/s for 0.1 s while the accelerometer still reads 0 (e.g. a
  // fast tilt): with crossover 0.5 Hz (tau = 0.318 s) the estimate moves by
  // close to the integrated 0.1 rad: sum of a^(n-k) dt ~ tau (1 - exp(-0.1/tau)) = 0.0854 rad.
  Sections cfg;
  cfg.estimation.attitude_crossover_hz = 0.5;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  estimator_update(c, s, at_rest(0.0), false);
  SensorSample in = at_rest(0.0);
  in.gyro_radps[1] = 1.0;
  for (int k = 0; k < 10; ++k) estimator_update(c, s, in, false);
  const double tau = 1.0 / (2 * std::numbers::pi * 0.5), a = std::exp(-0.01 / tau);
  double expect = 0.0;
  for (int k = 0; k < 10; ++k) expect = a * (expect + 0.01);
  EXPECT_NEAR(s.est.theta_rad, expect, 1e-12);
  EXPECT_NEAR(expect, 0.0854, 2e-3);
}

TEST(Estimator, GyroBiasIsLearnedWhileStillAndRemoved) {
  Sections cfg;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  SensorSample in = at_rest(0.0);
  in.gyro_radps = {0.01, -0.03, 0.02};
  for (int k = 0; k < c.bias_samples; ++k) {
    EXPECT_FALSE(s.bias_ready(c));
    estimator_update(c, s, in, true);
  }
  EXPECT_TRUE(s.bias_ready(c));
  EXPECT_NEAR(s.bias_radps[1], -0.03, 1e-12);
  EXPECT_NEAR(s.bias_radps[2], 0.02, 1e-12);
  for (int k = 0; k < 300; ++k) estimator_update(c, s, in, false);
  EXPECT_NEAR(s.est.theta_dot_radps, 0.0, 1e-9);
  EXPECT_NEAR(s.est.theta_rad, 0.0, 1e-9);
}

TEST(Estimator, NoBiasLearningWhenNotStillOrNotAllowed) {
  const Sections cfg;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  SensorSample in = at_rest(0.0);
  in.gyro_radps = {0.0, 0.5, 0.0};  // turning: not still
  for (int k = 0; k < 200; ++k) estimator_update(c, s, in, true);
  EXPECT_EQ(s.bias_count, 0);
  in.gyro_radps = {0.0, 0.01, 0.0};
  for (int k = 0; k < 200; ++k) estimator_update(c, s, in, false);  // armed: not allowed
  EXPECT_EQ(s.bias_count, 0);
}

TEST(Estimator, PhiIsEncoderAnglePlusTheta) {
  // eq. 25 with 979.62 counts per wheel revolution: 979.62/4 counts ~ pi/2 rad.
  const Sections cfg;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  SensorSample in = at_rest(0.05);
  in.enc_left = 1000;
  in.enc_right = 1000;
  estimator_update(c, s, in, false);
  EXPECT_NEAR(s.est.phi_rad, 2 * std::numbers::pi * 1000 / 979.62 + 0.05, 1e-12);
}

TEST(Estimator, EncoderPolarityComesFromConfiguration) {
  Sections cfg;
  cfg.motors.left.encoder_polarity = -1;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  SensorSample in = at_rest(0.0);
  in.enc_left = -500;  // wired backwards: forward rotation counts down
  in.enc_right = 500;
  estimator_update(c, s, in, false);
  EXPECT_NEAR(s.est.phi_rad, 2 * std::numbers::pi * 500 / 979.62, 1e-12);
  EXPECT_NEAR(s.est.psi_rad, 0.0, 1e-12);
}

TEST(Estimator, EncoderHeadingIsCounterClockwisePositive) {
  // Right wheel ahead of the left by 979.62 counts (one revolution, 2 pi r = 0.2529 m):
  // psi = r (2 pi) / b = 0.04025 * 2 pi / 0.206 = 1.2277 rad, counter-clockwise.
  Sections cfg;
  cfg.estimation.heading_source = HeadingSource::encoders;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  SensorSample in = at_rest(0.0);
  estimator_update(c, s, in, false);
  in.enc_right = 979;
  in.enc_left = 0;
  estimator_update(c, s, in, false);
  EXPECT_NEAR(s.est.psi_rad, 0.04025 * 2 * std::numbers::pi * 979 / 979.62 / 0.206, 1e-9);
}

TEST(Estimator, PhiDotIsTheLowPassedDifference) {
  // Constant wheel speed of 10 counts per tick: phi_dot -> 2 pi 10 / 979.62 / 0.01 = 6.414 rad/s.
  const Sections cfg;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  SensorSample in = at_rest(0.0);
  for (int k = 0; k < 200; ++k) {
    in.enc_left = in.enc_right = 10 * k;
    estimator_update(c, s, in, false);
  }
  EXPECT_NEAR(s.est.phi_dot_radps, 2 * std::numbers::pi * 10 / 979.62 / 0.01, 1e-6);
}

TEST(Estimator, ImuDropoutPropagatesInsteadOfJumping) {
  const Sections cfg;
  const EstimatorConstants c = make_estimator_constants(cfg);
  EstimatorState s = make_estimator_state(c);
  for (int k = 0; k < 50; ++k) estimator_update(c, s, at_rest(0.1), false);
  SensorSample bad = at_rest(0.1);
  bad.imu_valid = false;
  bad.accel_mps2 = {0, 0, 0};
  estimator_update(c, s, bad, false);
  EXPECT_NEAR(s.est.theta_rad, 0.1, 1e-6);
  bad.imu_valid = true;
  bad.gyro_radps[1] = std::nan("");
  estimator_update(c, s, bad, false);
  EXPECT_TRUE(std::isfinite(s.est.theta_rad));
}

}  // namespace
}  // namespace bb
