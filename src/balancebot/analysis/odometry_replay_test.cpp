#include "balancebot/analysis/odometry_replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace bb {
namespace {


/// A log of a robot that stands still disarmed (1 s), turns in place (1 s), then drives
/// 0.5 m (1 s), at 100 Hz, with 1 mm per count (N = 1000, r = 1/(2 pi)), b = 0.2 m.
/// Turn: 2 counts per tick and wheel for 100 ticks = 0.2 m per wheel,
/// dpsi = (0.2 - (-0.2)) / 0.2 = 2 rad (gyro 2 rad/s). Drive: 5 counts per tick = 0.5 m
/// along psi = 2. Truth: (0.5 cos 2, 0.5 sin 2) = (-0.20807, 0.45465) facing 2 rad.
TelemetryLog synthetic_log(double gyro_bias) {
  TelemetryLog log;
  log.columns = {"t", "enc_left", "enc_right", "gyro_x", "gyro_z", "theta", "armed", "true_x", "true_y", "true_psi"};
  double el = 0, er = 0;
  for (int k = 0; k <= 300; ++k) {
    TelemetryRow r;
    r.t = 0.01 * k;
    double rate = 0.0;
    if (k >= 1 && k <= 100) {  // still, disarmed: bias calibration
    } else if (k > 100 && k <= 200) {
      el -= 2;
      er += 2;
      rate = 2.0;  // 0.02 rad per 0.01 s tick
    } else if (k > 200) {
      el += 5.0;
      er += 5.0;
    }
    r.enc_left = el;
    r.enc_right = er;
    r.gyro_x = 0.0;
    r.gyro_z = rate + gyro_bias;
    r.theta = 0.0;
    r.armed = k > 100 ? 1.0 : 0.0;
    const double psi = k <= 100 ? 0.0 : k <= 200 ? (k - 100) * 0.02 : 2.0;
    const double run = k <= 200 ? 0.0 : (k - 200) * 0.005;
    r.true_psi = psi;
    r.true_x = run * std::cos(2.0);
    r.true_y = run * std::sin(2.0);
    log.rows.push_back(r);
  }
  return log;
}

TEST(OdometryReplay, ReplaysAllThreeModelsAgainstTruth) {
  OdometryParams p;
  p.gyro_bias_window_s = 1.0;
  const WheelGeometry g{1.0 / (2 * std::numbers::pi), 1.0 / (2 * std::numbers::pi), 0.2, 1000.0};
  const OdometryReplay r = replay_odometry(synthetic_log(0.01), g, p, 1, 1);
  EXPECT_EQ(r.rows, 301u);
  EXPECT_TRUE(r.has_truth);
  EXPECT_NEAR(r.gyro_bias_radps, 0.01, 1e-12);  // learned while disarmed and still
  for (const ModelReplay& m : r.models) {
    EXPECT_NEAR(m.final_pose.psi_rad, 2.0, 1e-9);
    EXPECT_NEAR(m.final_pose.x_m, 0.5 * std::cos(2.0), 1e-9);
    EXPECT_NEAR(m.final_pose.y_m, 0.5 * std::sin(2.0), 1e-9);
    EXPECT_LT(m.drift.distance_m, 1e-9);
    EXPECT_LT(m.max_position_error_m, 1e-9);
  }
}

TEST(OdometryReplay, EncoderPolarityAndMissingColumns) {
  const WheelGeometry g{1.0 / (2 * std::numbers::pi), 1.0 / (2 * std::numbers::pi), 0.2, 1000.0};
  // Both encoders wired backwards and declared so: same result.
  TelemetryLog log = synthetic_log(0.0);
  for (auto& row : log.rows) {
    row.enc_left = -row.enc_left;
    row.enc_right = -row.enc_right;
  }
  const OdometryReplay r = replay_odometry(log, g, OdometryParams{}, -1, -1);
  EXPECT_NEAR(r.models[0].final_pose.y_m, 0.5 * std::sin(2.0), 1e-9);
  TelemetryLog empty;
  EXPECT_THROW(replay_odometry(empty, g, OdometryParams{}, 1, 1), std::invalid_argument);
  TelemetryLog no_enc = synthetic_log(0.0);
  no_enc.columns = {"t"};
  EXPECT_THROW(replay_odometry(no_enc, g, OdometryParams{}, 1, 1), std::invalid_argument);
}

// Regression (fuzz/telemetry_fuzz.cpp): a count of 1e300 in a telemetry file
// became INT64_MIN and the odometry's count difference overflowed (UBSan:
// 0 - -9223372036854775808). Such a count is refused, naming the row; 2^53
// itself, the largest exact integer of a double, still replays.
TEST(OdometryReplay, RefusesEncoderCountsNoEncoderCanHold) {
  const WheelGeometry g{1.0 / (2 * std::numbers::pi), 1.0 / (2 * std::numbers::pi), 0.2, 1000.0};
  TelemetryLog log = synthetic_log(0.0);
  log.rows[7].enc_right = -1e300;
  try {
    replay_odometry(log, g, OdometryParams{}, 1, 1);
    ADD_FAILURE() << "a count of -1e300 was replayed";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 8 (line 9): enc_right = -1e+300 is not an encoder count"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("is not an encoder count (|count| <= 2^53)"), std::string::npos) << e.what();
  }
  log = synthetic_log(0.0);
  log.rows[0].enc_left = -kMaxReplayEncoderCounts;
  for (std::size_t i = 1; i < log.rows.size(); ++i) log.rows[i].enc_left = kMaxReplayEncoderCounts;
  const OdometryReplay r = replay_odometry(log, g, OdometryParams{}, 1, 1);
  EXPECT_EQ(r.rows, 301u);
  EXPECT_TRUE(std::isfinite(r.models[0].final_pose.x_m));
}

}  // namespace
}  // namespace bb
