// The estimator's defaults asserted by their effect (issue 16): the default
// heading is the fused one (not the encoders' nor the gyro's alone), and the
// gyro bias is the running mean of the still samples (then an exponential
// average with the same weight), tested with a reading that varies.
#include "balancebot/estimation/estimator.hpp"

#include "balancebot/model/robot_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {

constexpr double kDt = 0.01;

SensorSample level() {
  SensorSample s;
  s.accel_mps2 = {0.0, 0.0, 9.81};
  s.battery_v = 12.0;
  return s;
}

EstimatorConstants defaults() { return make_estimator_constants(EstimationParams{}, RobotParams{}, MotorPair{}, kDt); }

TEST(EstimatorDefaults, HeadingIsFusedAWheelSlipShowsOnlyThroughTheCrossover) {
  // The right wheel slips forward by 100 counts in one tick while the gyro sees no
  // turn. The encoder heading jumps by D = r 2 pi 100 / (N b); the fused heading
  // psi[k] = a (psi[k-1] + w dt) + (1 - a) psi_enc moves by (1 - a) D at once and
  // approaches D as 1 - a^k (a = exp(-2 pi f_c dt), f_c = heading_crossover_hz).
  const EstimationParams p;
  const RobotParams robot;
  const EstimatorConstants c = defaults();
  EstimatorState s = make_estimator_state(c);
  SensorSample in = level();
  estimator_update(c, s, in, false);
  in.enc_right = 100;
  const double D = robot.wheel_radius_m * 2 * std::numbers::pi * 100 / robot.encoder_counts_per_rev / robot.baseline_m;
  const double a = std::exp(-2 * std::numbers::pi * p.heading_crossover_hz * kDt);
  estimator_update(c, s, in, false);
  EXPECT_NEAR(s.est.psi_rad, (1 - a) * D, 1e-12) << "encoder heading would be " << D << ", gyro heading 0";
  for (int k = 2; k <= 100; ++k) estimator_update(c, s, in, false);
  EXPECT_NEAR(s.est.psi_rad, D * (1 - std::pow(a, 100)), 1e-12);
  EXPECT_GT(s.est.psi_rad, 0.3 * D);  // neither the gyro's 0 ...
  EXPECT_LT(s.est.psi_rad, 0.6 * D);  // ... nor the encoders' D
}

TEST(EstimatorDefaults, HeadingIsFusedAGyroTurnTheEncodersMissDecaysAway) {
  // The gyro reads 1 rad/s for 0.1 s while the wheels stand still (the robot is
  // lifted and turned): psi follows the integrated gyro at first, psi = sum a^(n-k) dt,
  // then returns to the encoders' 0.
  const EstimationParams p;
  const EstimatorConstants c = defaults();
  EstimatorState s = make_estimator_state(c);
  SensorSample in = level();
  estimator_update(c, s, in, false);
  in.gyro_radps[2] = 1.0;
  const double a = std::exp(-2 * std::numbers::pi * p.heading_crossover_hz * kDt);
  double expect = 0.0;
  for (int k = 0; k < 10; ++k) {
    estimator_update(c, s, in, false);
    expect = a * (expect + 1.0 * kDt);
  }
  EXPECT_NEAR(s.est.psi_rad, expect, 1e-12);
  EXPECT_GT(s.est.psi_rad, 0.09);  // close to the gyro's 0.1 rad, far from the encoders' 0
  in.gyro_radps[2] = 0.0;
  for (int k = 0; k < 10; ++k) {
    estimator_update(c, s, in, false);
    expect = a * expect;
  }
  EXPECT_NEAR(s.est.psi_rad, expect, 1e-12);
  EXPECT_LT(s.est.psi_rad, 0.1 * std::pow(a, 10) + 1e-12);  // decaying: not the gyro's held 0.1 rad
}

TEST(EstimatorDefaults, GyroBiasIsTheRunningMeanOfAVaryingStillReading) {
  // A still robot whose gyro reads a different (small) value each tick: after n
  // samples (n <= bias_samples) the bias is their arithmetic mean; beyond, each new
  // sample g moves it by (g - bias) / bias_samples.
  const EstimatorConstants c = defaults();
  ASSERT_GE(c.bias_samples, 10);
  EstimatorState s = make_estimator_state(c);
  std::array<double, 3> sum{};
  auto reading = [](int k) -> std::array<double, 3> {
    return {0.02 * std::sin(0.7 * k), -0.01 + 0.03 * std::cos(1.3 * k), 0.015 * ((k % 7) - 3) / 3.0};
  };
  for (int k = 1; k <= c.bias_samples; ++k) {
    SensorSample in = level();
    in.gyro_radps = reading(k);
    estimator_update(c, s, in, true);
    for (std::size_t i = 0; i < 3; ++i) sum[i] += in.gyro_radps[i];
    if (k == 1 || k == c.bias_samples / 2 || k == c.bias_samples) {
      for (std::size_t i = 0; i < 3; ++i)
        ASSERT_NEAR(s.bias_radps[i], sum[i] / k, 1e-15) << "axis " << i << " after " << k << " samples";
    }
  }
  // The last sample alone would give a different bias: the test can tell them apart.
  const auto last = reading(c.bias_samples);
  EXPECT_GT(std::abs(last[1] - sum[1] / c.bias_samples), 1e-3);
  // Exponential average from then on.
  std::array<double, 3> b{};
  for (std::size_t i = 0; i < 3; ++i) b[i] = sum[i] / c.bias_samples;
  for (int k = c.bias_samples + 1; k <= c.bias_samples + 50; ++k) {
    SensorSample in = level();
    in.gyro_radps = reading(k);
    estimator_update(c, s, in, true);
    for (std::size_t i = 0; i < 3; ++i) b[i] += (in.gyro_radps[i] - b[i]) / c.bias_samples;
  }
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(s.bias_radps[i], b[i], 1e-15) << "axis " << i;
  EXPECT_EQ(s.bias_count, c.bias_samples);
}

TEST(EstimatorDefaults, BiasSamplesAreTheConfiguredStillTime) {
  // bias_time_s / dt samples: the seed's 1 s at 100 Hz is 100.
  EstimationParams p;
  EXPECT_EQ(make_estimator_constants(p, RobotParams{}, MotorPair{}, kDt).bias_samples,
            static_cast<int>(std::lround(p.bias_time_s / kDt)));
  p.bias_time_s = 0.37;
  EXPECT_EQ(make_estimator_constants(p, RobotParams{}, MotorPair{}, kDt).bias_samples, 37);
}

}  // namespace
}  // namespace bb
