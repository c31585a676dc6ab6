#pragma once
/// @file odometry_replay.hpp
/// Replays the three odometry models (estimation/odometry.hpp) over a recorded
/// telemetry log and compares each with the log's ground truth (true_x, true_y,
/// true_psi; simulator or motion capture), as the report's Figures 12-13 do.
///
/// Per row: forward counts = encoder_polarity * enc_*, the pitch estimate
/// `theta` (pitch correction of the travel and gyro projection; 0 when absent),
/// gyro_x / gyro_z, dt from successive `t`. The yaw-gyro bias is averaged over
/// the rows with armed = 0 within odometry.gyro_bias_window_s of the start (the
/// robot still), as on the robot. With ground truth, the odometry starts at the
/// first row's true pose.

#include "balancebot/analysis/path_metrics.hpp"
#include "balancebot/estimation/odometry.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <array>
#include <string>

namespace bb {

struct ModelReplay {
  Pose2 final_pose;
  bool has_truth = false;
  PoseError drift;                  ///< final odometry minus final truth
  double rms_position_error_m = 0.0;  ///< over all rows, |odometry - truth|
  double max_position_error_m = 0.0;
  double rms_heading_error_rad = 0.0;  ///< wrapped
  double max_logged_difference_m = -1.0;  ///< vs the log's own odo_<model>_x/y columns; -1 = not logged
};

struct OdometryReplay {
  std::size_t rows = 0;
  bool has_truth = false;
  Pose2 final_truth;
  double gyro_bias_radps = 0.0;  ///< bias removed by the gyro model
  std::array<ModelReplay, 3> models;  ///< arc, icr, gyro
};

/// Largest |enc_left|, |enc_right| replay_odometry accepts: 2^53 counts.
inline constexpr double kMaxReplayEncoderCounts = 9007199254740992.0;

/// @throws std::invalid_argument if the log has no rows, lacks t / enc_left / enc_right,
///         or holds an encoder count beyond kMaxReplayEncoderCounts (named by row and line).
OdometryReplay replay_odometry(const TelemetryLog& log, const WheelGeometry& geometry, const OdometryParams& params,
                               int encoder_polarity_left, int encoder_polarity_right);


}  // namespace bb
