#include "balancebot/estimation/estimator.hpp"

#include "balancebot/hal/backend.hpp"
#include "balancebot/model/robot_params.hpp"

#include <cmath>
#include <numbers>

namespace bb {

namespace {
double pole_from_hz(double dt, double hz) { return std::exp(-dt * 2.0 * std::numbers::pi * hz); }

bool finite3(const std::array<double, 3>& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
}  // namespace

EstimatorConstants make_estimator_constants(const EstimationParams& p, const RobotParams& robot, const MotorPair& motors,
                                            double dt_s) {
  EstimatorConstants c;
  c.dt_s = dt_s;
  c.attitude_a = pole_from_hz(c.dt_s, p.attitude_crossover_hz);
  c.heading_a = pole_from_hz(c.dt_s, p.heading_crossover_hz);
  c.heading_source = p.heading_source;
  const double cpr = robot.encoder_counts_per_rev;
  c.rad_per_count_left = 2.0 * std::numbers::pi * motors.left.encoder_polarity / cpr;
  c.rad_per_count_right = 2.0 * std::numbers::pi * motors.right.encoder_polarity / cpr;
  c.wheel_radius_m = robot.wheel_radius_m;
  c.baseline_m = robot.baseline_m;
  c.gravity_mps2 = robot.gravity_mps2;
  c.bias_samples = seconds_to_ticks(p.bias_time_s, c.dt_s, "estimation.bias_time_s");
  c.still_gyro_radps = p.still_gyro_radps;
  c.still_accel_mps2 = p.still_accel_mps2;
  c.theta_dot_lp = first_order_lowpass_cutoff(c.dt_s, p.theta_dot_cutoff_hz);
  c.phi_dot_lp = first_order_lowpass_cutoff(c.dt_s, p.phi_dot_cutoff_hz);
  return c;
}

EstimatorState make_estimator_state(const EstimatorConstants& c) {
  EstimatorState s;
  s.theta_dot_lp = c.theta_dot_lp;
  s.phi_dot_lp = c.phi_dot_lp;
  return s;
}

double accel_pitch_rad(const std::array<double, 3>& a) noexcept { return std::atan2(-a[0], a[2]); }

void estimator_use_encoders(EstimatorState& s, unsigned mask) noexcept {
  mask &= 3u;
  if (mask == s.encoders) return;
  if (mask == 1u) s.wheel_offset_rad = s.wheel_mean_rad - s.est.wheel_left_rad;
  if (mask == 2u) s.wheel_offset_rad = s.wheel_mean_rad - s.est.wheel_right_rad;
  s.encoders = mask;
}

void estimator_predict_rate(EstimatorState& s, double theta_dot_radps) noexcept { s.est.theta_dot_radps = theta_dot_radps; }

void estimator_restart(EstimatorState& s) noexcept {
  s.initialised = false;
  s.encoders = 3;
  s.wheel_offset_rad = 0.0;
  s.theta_dot_lp.reset();
  s.phi_dot_lp.reset();
}

void estimator_update(const EstimatorConstants& c, EstimatorState& s, const SensorSample& in, bool calibrate) noexcept {
  Estimate& e = s.est;
  const bool imu_ok = in.imu_valid && finite3(in.gyro_radps) && finite3(in.accel_mps2);

  // Stillness and gyro bias.
  if (imu_ok) {
    const double amag = std::sqrt(in.accel_mps2[0] * in.accel_mps2[0] + in.accel_mps2[1] * in.accel_mps2[1] +
                                  in.accel_mps2[2] * in.accel_mps2[2]);
    e.still = std::abs(in.gyro_radps[0]) < c.still_gyro_radps && std::abs(in.gyro_radps[1]) < c.still_gyro_radps &&
              std::abs(in.gyro_radps[2]) < c.still_gyro_radps && std::abs(amag - c.gravity_mps2) < c.still_accel_mps2;
    if (calibrate && e.still) {
      if (s.bias_count < c.bias_samples) ++s.bias_count;
      const double w = 1.0 / static_cast<double>(s.bias_count);  // running mean, then exponential average
      for (std::size_t i = 0; i < 3; ++i) s.bias_radps[i] += w * (in.gyro_radps[i] - s.bias_radps[i]);
    }
  } else {
    e.still = false;
  }

  const double wy = imu_ok ? in.gyro_radps[1] - s.bias_radps[1] : e.theta_dot_radps;
  const double wz = imu_ok ? in.gyro_radps[2] - s.bias_radps[2] : e.psi_dot_radps;

  // Body angle (complementary filter) and rate.
  if (imu_ok) e.theta_accel_rad = accel_pitch_rad(in.accel_mps2);
  if (!s.initialised) {
    e.theta_rad = imu_ok ? e.theta_accel_rad : 0.0;
    s.theta_dot_lp.prefill(wy, wy);
  } else if (imu_ok) {
    e.theta_rad = c.attitude_a * (e.theta_rad + wy * c.dt_s) + (1.0 - c.attitude_a) * e.theta_accel_rad;
  } else {
    e.theta_rad += wy * c.dt_s;
  }
  e.theta_dot_radps = imu_ok ? s.theta_dot_lp.march(wy) : e.theta_dot_radps;

  // Wheels (eq. 25).
  e.wheel_left_rad = c.rad_per_count_left * static_cast<double>(in.enc_left);
  e.wheel_right_rad = c.rad_per_count_right * static_cast<double>(in.enc_right);
  switch (s.encoders) {
    case 3u: s.wheel_mean_rad = 0.5 * (e.wheel_left_rad + e.wheel_right_rad); break;
    case 1u: s.wheel_mean_rad = e.wheel_left_rad + s.wheel_offset_rad; break;
    case 2u: s.wheel_mean_rad = e.wheel_right_rad + s.wheel_offset_rad; break;
    default: break;  // none: hold
  }
  e.phi_rad = s.wheel_mean_rad + e.theta_rad;
  if (!s.initialised) {
    s.phi_prev_rad = e.phi_rad;
    s.phi_dot_lp.prefill(0.0, 0.0);
  }
  e.phi_dot_radps = s.phi_dot_lp.march((e.phi_rad - s.phi_prev_rad) / c.dt_s);
  s.phi_prev_rad = e.phi_rad;

  // Heading.
  const double psi_enc = c.wheel_radius_m * (e.wheel_right_rad - e.wheel_left_rad) / c.baseline_m;
  e.psi_dot_radps = wz;
  if (!s.initialised) {
    s.psi_gyro_rad = psi_enc;
    e.psi_rad = psi_enc;
  } else {
    s.psi_gyro_rad += wz * c.dt_s;
    const HeadingSource source = s.encoders == 3u ? c.heading_source : HeadingSource::gyro;
    if (source != c.heading_source) s.psi_gyro_rad = e.psi_rad + wz * c.dt_s;  // from where it was
    switch (source) {
      case HeadingSource::encoders: e.psi_rad = psi_enc; break;
      case HeadingSource::gyro: e.psi_rad = s.psi_gyro_rad; break;
      case HeadingSource::fused: e.psi_rad = c.heading_a * (e.psi_rad + wz * c.dt_s) + (1.0 - c.heading_a) * psi_enc; break;
    }
  }
  s.initialised = true;
}

}  // namespace bb
