#include "balancebot/estimation/odometry.hpp"

#include "balancebot/model/robot_params.hpp"

#include <cmath>
#include <numbers>

namespace bb {

WheelGeometry odometry_geometry(const OdometryParams& o, const RobotParams& robot) {
  WheelGeometry g;
  g.left_radius_m = o.left_wheel_radius_m > 0.0 ? o.left_wheel_radius_m : robot.wheel_radius_m;
  g.right_radius_m = o.right_wheel_radius_m > 0.0 ? o.right_wheel_radius_m : robot.wheel_radius_m;
  g.baseline_m = o.baseline_m > 0.0 ? o.baseline_m : robot.baseline_m;
  g.counts_per_rev = robot.encoder_counts_per_rev;
  return g;
}

double wrap_angle(double a_rad) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double w = std::remainder(a_rad, two_pi);  // in [-pi, pi]
  if (w <= -std::numbers::pi) w += two_pi;
  return w;
}

WheelTravel wheel_travel(const WheelGeometry& g, double d_counts_left, double d_counts_right, double d_pitch_rad) {
  const double k = 2.0 * std::numbers::pi / g.counts_per_rev;
  return {g.left_radius_m * (k * d_counts_left + d_pitch_rad), g.right_radius_m * (k * d_counts_right + d_pitch_rad)};
}

Pose2 integrate_arc(const Pose2& p, double ds_m, double dpsi_rad) {
  double chord = ds_m;  // straight-line branch (eq. 34b)
  if (std::abs(dpsi_rad) >= kStraightLineThresholdRad) {
    const double half = 0.5 * dpsi_rad;
    chord = ds_m * std::sin(half) / half;
  }
  const double mid = p.psi_rad + 0.5 * dpsi_rad;
  return {p.x_m + chord * std::cos(mid), p.y_m + chord * std::sin(mid), p.psi_rad + dpsi_rad};
}

Pose2 arc_model_update(const Pose2& p, const WheelGeometry& g, double d_counts_left, double d_counts_right,
                       double d_pitch_rad) {
  const WheelTravel w = wheel_travel(g, d_counts_left, d_counts_right, d_pitch_rad);
  const double dpsi = (w.right_m - w.left_m) / g.baseline_m;  // eq. 33 corrected
  const double ds = 0.5 * (w.left_m + w.right_m);              // eq. 34a corrected
  return integrate_arc(p, ds, dpsi);
}

Pose2 icr_model_update(const Pose2& p, const WheelGeometry& g, double d_counts_left, double d_counts_right, double dt_s,
                       double d_pitch_rad) {
  if (!(dt_s > 0.0)) return p;
  const WheelTravel w = wheel_travel(g, d_counts_left, d_counts_right, d_pitch_rad);
  const double v_l = w.left_m / dt_s;  // eq. 43
  const double v_r = w.right_m / dt_s;
  const double omega = (v_r - v_l) / g.baseline_m;  // eq. 40
  const double dpsi = omega * dt_s;
  if (std::abs(dpsi) < kStraightLineThresholdRad) {
    // R infinite: the report's fallback to the motion model.
    return integrate_arc(p, 0.5 * (w.left_m + w.right_m), dpsi);
  }
  const double r = g.baseline_m * (v_r + v_l) / (2.0 * (v_r - v_l));  // eq. 39
  const double cx = p.x_m - r * std::sin(p.psi_rad);                   // eq. 41 (psi, not theta)
  const double cy = p.y_m + r * std::cos(p.psi_rad);
  const double c = std::cos(dpsi), s = std::sin(dpsi);
  const double ex = p.x_m - cx, ey = p.y_m - cy;
  return {c * ex - s * ey + cx, s * ex + c * ey + cy, p.psi_rad + dpsi};  // eq. 42
}

Pose2 gyro_model_update(const Pose2& p, const WheelGeometry& g, double d_counts_left, double d_counts_right,
                        double yaw_rate_radps, double gyro_bias_radps, double dt_s, double d_pitch_rad) {
  if (!(dt_s > 0.0)) return p;
  const WheelTravel w = wheel_travel(g, d_counts_left, d_counts_right, d_pitch_rad);
  const double dpsi = (yaw_rate_radps - gyro_bias_radps) * dt_s;
  return integrate_arc(p, 0.5 * (w.left_m + w.right_m), dpsi);
}

double yaw_rate_from_gyro(double gyro_x_radps, double gyro_z_radps, double gyro_z_bias_radps, double theta_rad) {
  return std::cos(theta_rad) * (gyro_z_radps - gyro_z_bias_radps) - std::sin(theta_rad) * gyro_x_radps;
}

void OdometryTracker::reset(const Pose2& pose, std::int64_t enc_left, std::int64_t enc_right, double theta_rad) {
  arc_ = icr_ = gyro_ = pose;
  distance_m_ = 0.0;
  prev_left_ = enc_left;
  prev_right_ = enc_right;
  prev_theta_ = theta_rad;
  latched_ = true;
}

double OdometryTracker::gyro_bias_radps() const {
  const double learned = bias_time_s_ > 0.0 ? bias_sum_ / bias_time_s_ : 0.0;
  return params_.gyro_bias_radps + learned;
}

const Pose2& OdometryTracker::pose(OdometryModel m) const {
  switch (m) {
    case OdometryModel::icr: return icr_;
    case OdometryModel::gyro: return gyro_;
    case OdometryModel::arc: break;
  }
  return arc_;
}

void OdometryTracker::update(const OdometryInput& in) {
  const double theta = std::isfinite(in.theta_rad) ? in.theta_rad : prev_theta_;
  if (!latched_) {
    reset(arc_, in.enc_left, in.enc_right, theta);
    return;
  }
  // Start-up bias estimate: average the yaw gyro while still, then freeze.
  if (!bias_frozen_) {
    if (in.still && in.gyro_valid && std::isfinite(in.gyro_z_radps) && bias_time_s_ < params_.gyro_bias_window_s) {
      bias_sum_ += (in.gyro_z_radps - params_.gyro_bias_radps) * in.dt_s;
      bias_time_s_ += in.dt_s;
    } else if (!in.still || bias_time_s_ >= params_.gyro_bias_window_s) {
      bias_frozen_ = true;
    }
  }
  const auto dl = static_cast<double>(in.enc_left - prev_left_);
  const auto dr = static_cast<double>(in.enc_right - prev_right_);
  const double dtheta = theta - prev_theta_;
  prev_left_ = in.enc_left;
  prev_right_ = in.enc_right;
  prev_theta_ = theta;

  const Pose2 arc_before = arc_;
  arc_ = arc_model_update(arc_, geometry_, dl, dr, dtheta);
  icr_ = icr_model_update(icr_, geometry_, dl, dr, in.dt_s, dtheta);
  const bool gyro_ok = in.gyro_valid && std::isfinite(in.gyro_z_radps) && std::isfinite(in.gyro_x_radps) && in.dt_s > 0.0;
  if (gyro_ok) {
    const double rate = yaw_rate_from_gyro(in.gyro_x_radps, in.gyro_z_radps, gyro_bias_radps(), theta);
    gyro_ = gyro_model_update(gyro_, geometry_, dl, dr, rate, 0.0, in.dt_s, dtheta);
  } else {
    // IMU dropout: borrow the encoders' turn for this period.
    const WheelTravel w = wheel_travel(geometry_, dl, dr, dtheta);
    gyro_ = integrate_arc(gyro_, 0.5 * (w.left_m + w.right_m), arc_.psi_rad - arc_before.psi_rad);
  }
  const WheelTravel w = wheel_travel(geometry_, dl, dr, dtheta);
  distance_m_ += 0.5 * (w.left_m + w.right_m);  // eq. 44
}

}  // namespace bb
