#pragma once
/// @file orient.hpp
/// `balancebot hw-check --orient`: the IMU's mounting measured on the robot, as
/// an accelerometer calibration walks a user through poses. Three poses, each
/// confirmed with Enter: upright and still, tilted forward (top toward the
/// front, 20-30 degrees), tilted onto the right wheel. Gravity in the chip
/// frame at each pose gives body z (upright), body x (forward tilt) and body y
/// (right tilt); the gyro, integrated over each tilt, must have turned the same
/// way. The axes are snapped to +-chip axes and give imu.rotation (body =
/// R chip), a proper rotation. Conventions: docs/robot.md, "IMU orientation".

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/data_ready.hpp"
#include "balancebot/robot/fake_mpu.hpp"
#include "balancebot/robot/mpu.hpp"

#include <Eigen/Core>

#include <functional>
#include <iosfwd>
#include <string>

namespace bb {

/// One pose, in the chip frame.
struct OrientPose {
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();  ///< mean specific force while held still
  Eigen::Vector3d gyro_turn_rad = Eigen::Vector3d::Zero();  ///< gyro integrated over the move into the pose
};

struct OrientLimits {
  double min_tilt_deg = 10.0;      ///< a smaller tilt is refused (noise would pick the axis)
  double max_tilt_deg = 60.0;      ///< a larger one too (the robot was not held as asked)
  double max_skew_deg = 20.0;      ///< measured forward and right axes this far from 90 degrees apart: refused
  double max_off_axis_deg = 25.0;  ///< a measured axis this far from the nearest chip axis: refused
  double gravity_tolerance = 0.15; ///< upright |accel| within this fraction of g
  double min_gyro_fraction = 0.5;  ///< the gyro must have turned at least this share of the tilt, the same way
};

struct OrientDerivation {
  bool ok = false;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< body = R chip
  std::string message;  ///< what was found, or what was wrong and what to repeat
  double forward_tilt_deg = 0.0, right_tilt_deg = 0.0;
  double axes_deg = 0.0;      ///< angle between the measured forward and left axes
  double off_axis_deg = 0.0;  ///< largest angle between a measured axis and its chip axis
};

/// The rotation from three poses; refuses small tilts, skewed or inconsistent
/// poses with the reason and what to repeat.
OrientDerivation derive_imu_rotation(const OrientPose& upright, const OrientPose& forward, const OrientPose& right,
                                     const OrientLimits& limits = {});

/// `[[a, b, c], [d, e, f], [g, h, i]]`, as a board file writes imu.rotation.
std::string rotation_yaml(const Eigen::Matrix3d& r);

/// Called before every read while a pose is captured: `pose` 0 (upright), 1
/// (forward), 2 (right), `t_s` seconds since its prompt. A scripted user sets
/// the fake IMU's sample there (same thread as the reads).
using OrientScript = std::function<void(int pose, double t_s)>;

struct OrientOptions {
  double hold_s = 0.5;             ///< still time averaged at each pose after Enter
  double settle_timeout_s = 10.0;  ///< longest wait for stillness after Enter
  double still_gyro_radps = 0.15;  ///< |gyro| under this counts as still
  OrientLimits limits;
};

/// Runs the three poses: prompts on `prompts`, waits for each Enter on file
/// descriptor `input_fd` while it reads the IMU (so the tilt is seen by the
/// gyro), then averages `hold_s` of still samples. `chip_imu` reads the chip
/// frame (an Mpu9250 made with the identity rotation).
/// @throws std::runtime_error when the input ends before a pose is confirmed,
///   the IMU fails, or the robot never comes to rest.
OrientDerivation run_orient(Imu& chip_imu, DataReady& ready, int input_fd, std::ostream& prompts,
                            const OrientScript& script = {}, const OrientOptions& options = {});

/// A scripted user for a FakeMpu: upright, then a forward tilt of
/// `forward_deg` (negative: backward), back upright and a tilt of `right_deg`
/// onto the right wheel (negative: left), each move taking `move_s`, on a
/// robot whose IMU is mounted with `true_rotation` (body = R chip).
OrientScript scripted_orient_user(FakeMpu& mpu, const Eigen::Matrix3d& true_rotation, double forward_deg = 25.0,
                                  double right_deg = 25.0, double move_s = 0.2);

/// `board_yaml` with imu.rotation replaced by `r` (the line is marked as
/// measured); checked by loading it. @throws BoardError or std::runtime_error.
std::string board_yaml_with_rotation(const std::string& board_yaml, const Eigen::Matrix3d& r, const std::string& source);

/// Writes `text` to `path` through a temporary file in the same directory and
/// a rename: never half-written. Refuses an existing `path` unless `overwrite`.
/// @throws std::runtime_error naming the file and the reason.
void write_file_replacing(const std::string& path, const std::string& text, bool overwrite);

}  // namespace bb
