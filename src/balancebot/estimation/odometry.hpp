#pragma once
/// @file odometry.hpp
/// Wheel odometry of a differential-drive robot: the three models of report
/// §II.C, each a pure update of a planar pose over one control period from the
/// encoder counts (and the gyro), with the corrections of the reading notes
/// (the seed report's eq. 33, 34a, 37, 41, corrected).
///
/// Frames (REP-103): x forward at the start, y left, heading psi positive
/// counter-clockwise. Per wheel, the travel over one period is
/// @f[ \Delta s_{L,R} = r_{L,R}\,(2\pi\,\Delta E_{L,R} / N + \Delta\theta) @f]
/// with N encoder counts per wheel revolution and Delta theta the change of body
/// pitch (encoders measure wheel minus body, report eq. 25; pass 0 to ignore it).
/// Then (eq. 33-34 corrected)
/// @f[ \Delta\psi = (\Delta s_R - \Delta s_L)/b, \qquad \Delta s = (\Delta s_L + \Delta s_R)/2. @f]
///
/// Heading is kept continuous (not wrapped), so a controller can follow it
/// through several turns; wrap differences with wrap_angle().
///
/// Everything here is allocation-free and exception-free (control-step safe).

#include "balancebot/estimation/odometry_params.hpp"

#include <cstdint>

namespace bb {

struct RobotParams;

/// A planar pose in the world frame.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double psi_rad = 0.0;  ///< heading, + counter-clockwise, continuous
};

/// Wheel geometry used by odometry.
struct WheelGeometry {
  double left_radius_m = 0.04025;
  double right_radius_m = 0.04025;
  double baseline_m = 0.206;
  double counts_per_rev = 979.62;  ///< encoder counts per wheel revolution
};

/// The geometry odometry uses for `config`: odometry.* when set (non-zero),
/// robot.wheel_radius_m / robot.baseline_m otherwise.
WheelGeometry odometry_geometry(const OdometryParams& odometry, const RobotParams& robot);

/// |dpsi| below which the arc models use the straight-line branch (rad).
inline constexpr double kStraightLineThresholdRad = 1e-6;

/// Wraps an angle to (-pi, pi].
double wrap_angle(double a_rad);

/// Wheel travel over one period, forward positive.
struct WheelTravel {
  double left_m = 0.0;
  double right_m = 0.0;
};

/// Corrected eq. 37: ds = r (2 pi dE / N + dtheta) per side. `d_counts_*` are
/// forward-positive counts (encoder polarity already applied).
WheelTravel wheel_travel(const WheelGeometry& g, double d_counts_left, double d_counts_right, double d_pitch_rad = 0.0);

/// Moves `p` along a circular arc of length `ds_m` whose heading changes by
/// `dpsi_rad` (exact for constant curvature):
/// @f[ \Delta x = c \cos(\psi + \Delta\psi/2),\ \Delta y = c \sin(\psi + \Delta\psi/2),
///     c = \Delta s\,\frac{\sin(\Delta\psi/2)}{\Delta\psi/2} @f]
/// (c is the chord). When |dpsi| < kStraightLineThresholdRad the chord is taken
/// as ds (report eq. 34b, 35: the straight-line branch).
Pose2 integrate_arc(const Pose2& p, double ds_m, double dpsi_rad);

/// (a) Motion (arc) model, report eq. 33-37 with the exact arc.
Pose2 arc_model_update(const Pose2& p, const WheelGeometry& g, double d_counts_left, double d_counts_right,
                       double d_pitch_rad = 0.0);

/// (b) Velocity / instantaneous-centre model, report eq. 38-43:
/// v_{L,R} = ds_{L,R}/dt, omega = (v_R - v_L)/b, R = b (v_R + v_L) / (2 (v_R - v_L)),
/// C_R = [x - R sin(psi), y + R cos(psi)] (eq. 41 with psi), and the pose rotated
/// about C_R by omega dt (eq. 42). When |omega dt| < kStraightLineThresholdRad
/// (R infinite) it falls back to the motion model, as the report did.
/// A non-positive `dt_s` leaves the pose unchanged.
Pose2 icr_model_update(const Pose2& p, const WheelGeometry& g, double d_counts_left, double d_counts_right, double dt_s,
                       double d_pitch_rad = 0.0);

/// (c) Gyro-fused model: the heading change is the gyro's yaw rate, bias removed,
/// times dt; the travel ds comes from the wheels; the pose moves along the arc of
/// radius R = ds / dpsi (same branches as the motion model). `yaw_rate_radps` is
/// the world-frame yaw rate (see yaw_rate_from_gyro()).
Pose2 gyro_model_update(const Pose2& p, const WheelGeometry& g, double d_counts_left, double d_counts_right,
                        double yaw_rate_radps, double gyro_bias_radps, double dt_s, double d_pitch_rad = 0.0);

/// World yaw rate from body rates for a body pitched by theta (no roll):
/// psi_dot = cos(theta) omega_z - sin(theta) omega_x. Exact for ZYX angles with
/// zero roll; the bias is removed from omega_z.
double yaw_rate_from_gyro(double gyro_x_radps, double gyro_z_radps, double gyro_z_bias_radps, double theta_rad);

/// One control period's inputs to the odometry tracker.
struct OdometryInput {
  std::int64_t enc_left = 0;   ///< forward-positive counts (polarity applied)
  std::int64_t enc_right = 0;  ///< forward-positive counts
  double gyro_x_radps = 0.0;
  double gyro_z_radps = 0.0;
  double theta_rad = 0.0;      ///< pitch estimate (pitch correction of the travel, gyro projection)
  double dt_s = 0.01;
  bool gyro_valid = true;      ///< false on an IMU dropout: the gyro model uses the arc model's turn
  bool still = false;          ///< robot known to be still (motors off): the bias estimator may learn
};

/// The three models run side by side, plus the travelled distance d (eq. 44)
/// and heading (eq. 45) of the model in use. Plain value type; `update` does not
/// allocate or throw.
class OdometryTracker {
 public:
  OdometryTracker() = default;
  OdometryTracker(const WheelGeometry& g, const OdometryParams& p) : geometry_(g), params_(p) {}

  /// Starts from `pose` with the given encoder counts and pitch as the reference.
  void reset(const Pose2& pose, std::int64_t enc_left, std::int64_t enc_right, double theta_rad);

  /// One period. The first call after construction only latches the encoders.
  void update(const OdometryInput& in);

  [[nodiscard]] const Pose2& arc() const { return arc_; }
  [[nodiscard]] const Pose2& icr() const { return icr_; }
  [[nodiscard]] const Pose2& gyro() const { return gyro_; }
  [[nodiscard]] const Pose2& pose(OdometryModel m) const;
  /// The pose of the configured model.
  [[nodiscard]] const Pose2& pose() const { return pose(params_.model); }
  /// Travelled distance along the path, d' = d + ds (eq. 44), forward positive (m).
  [[nodiscard]] double distance_m() const { return distance_m_; }
  /// Current yaw-gyro bias in use (configured + start-up estimate), rad/s.
  [[nodiscard]] double gyro_bias_radps() const;
  [[nodiscard]] const WheelGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const OdometryParams& params() const { return params_; }

 private:
  WheelGeometry geometry_{};
  OdometryParams params_{};
  Pose2 arc_{}, icr_{}, gyro_{};
  double distance_m_ = 0.0;
  std::int64_t prev_left_ = 0, prev_right_ = 0;
  double prev_theta_ = 0.0;
  bool latched_ = false;
  double bias_sum_ = 0.0;
  double bias_time_s_ = 0.0;
  bool bias_frozen_ = false;
};

}  // namespace bb
