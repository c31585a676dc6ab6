#pragma once
/// @file estimator.hpp
/// State estimation of the control step: body angle, rates, wheel angle and
/// heading from the IMU and the wheel encoders (report §II.B.2, eq. 24-25).
///
/// Sensor axes (REP-103 body frame: x forward, y left, z up): gyro_radps[1] is the
/// pitch rate (theta_dot, + leaning forward), gyro_radps[2] the yaw rate (+ CCW).
/// At rest the accelerometer reads the specific force g [-sin(theta), 0, cos(theta)],
/// so theta_accel = atan2(-a_x, a_z).
///
/// Body angle: complementary filter with crossover f_c (tau = 1/(2 pi f_c),
/// a = exp(-dt/tau)), i.e. low-pass(theta_accel) + high-pass(integrated gyro):
///   theta[k] = a (theta[k-1] + (w_y - bias_y) dt) + (1 - a) theta_accel[k]
/// theta_dot = low-pass(w_y - bias_y). Wheel angle (reading notes on eq. 9/25: counts
/// per wheel revolution, total not increment): wheel_side = 2 pi pol E / counts_per_rev,
/// phi = (wheel_L + wheel_R)/2 + theta (eq. 25), phi_dot = low-pass(difference / dt).
/// Heading: psi_enc = r (wheel_R - wheel_L) / b (reading notes on eq. 33), psi_gyro =
/// integral of (w_z - bias_z); fused: psi[k] = a_h (psi[k-1] + (w_z - bias_z) dt) + (1 - a_h) psi_enc.
/// Gyro bias: mean of the gyro while still (every axis under still_gyro_radps and
/// | |a| - g | under still_accel_mps2), over bias_time_s, then an exponential average
/// with that time constant; only while calibration is allowed (disarmed).
///
/// update() is noexcept, allocation-free and reads no clock.

#include "balancebot/core/filters.hpp"
#include "balancebot/estimation/estimation_params.hpp"
#include "balancebot/hal/hal.hpp"

#include <array>
#include <cstdint>

namespace bb {

struct RobotParams;
struct MotorPair;

/// Numbers derived once from the configuration.
struct EstimatorConstants {
  double dt_s = 0.01;
  double attitude_a = 0.0;        ///< complementary pole exp(-dt/tau)
  double heading_a = 0.0;
  HeadingSource heading_source = HeadingSource::fused;
  double rad_per_count_left = 0.0;   ///< 2 pi * encoder_polarity / counts_per_rev
  double rad_per_count_right = 0.0;
  double wheel_radius_m = 0.0;
  double baseline_m = 0.0;
  double gravity_mps2 = 9.81;
  int bias_samples = 100;         ///< bias_time_s / dt
  double still_gyro_radps = 0.2;
  double still_accel_mps2 = 0.5;
  DiscreteFilter theta_dot_lp;    ///< prototypes, copied into EstimatorState
  DiscreteFilter phi_dot_lp;
};

/// @throws std::invalid_argument if the estimation section cannot give working filters.
EstimatorConstants make_estimator_constants(const EstimationParams& params, const RobotParams& robot, const MotorPair& motors,
                                            double dt_s);

/// The estimate for one tick.
struct Estimate {
  double theta_rad = 0.0;
  double theta_dot_radps = 0.0;
  double phi_rad = 0.0;
  double phi_dot_radps = 0.0;
  double psi_rad = 0.0;
  double psi_dot_radps = 0.0;
  double theta_accel_rad = 0.0;   ///< accelerometer-only body angle
  double wheel_left_rad = 0.0;    ///< encoder angle, wheel relative to body, + forward
  double wheel_right_rad = 0.0;
  bool still = false;
};

struct EstimatorState {
  Estimate est;
  std::array<double, 3> bias_radps{};  ///< gyro bias x, y, z
  int bias_count = 0;                  ///< still samples averaged so far (saturates at bias_samples)
  bool initialised = false;
  double phi_prev_rad = 0.0;
  double psi_gyro_rad = 0.0;
  DiscreteFilter theta_dot_lp;
  DiscreteFilter phi_dot_lp;
  /// Encoders in use (bit 0 left, bit 1 right; set by estimator_use_encoders):
  /// with one, phi follows that wheel alone (continuous at the switch) and the
  /// heading is the integrated gyro; with none, phi holds.
  unsigned encoders = 3;
  double wheel_offset_rad = 0.0;
  double wheel_mean_rad = 0.0;   ///< the mean wheel angle phi - theta of the last tick
  [[nodiscard]] bool bias_ready(const EstimatorConstants& c) const { return bias_count >= c.bias_samples; }
};

EstimatorState make_estimator_state(const EstimatorConstants& c);

/// Accelerometer body angle atan2(-a_x, a_z) (see the file comment).
double accel_pitch_rad(const std::array<double, 3>& accel_mps2) noexcept;

/// One tick. `calibrate` allows the gyro-bias average to learn (pass true only
/// while disarmed). With imu_valid false the IMU parts are propagated from the
/// last rates; the encoders are still used. Non-finite IMU values are ignored
/// the same way (the safety layer reports them).
void estimator_update(const EstimatorConstants& c, EstimatorState& s, const SensorSample& in, bool calibrate) noexcept;

/// The pitch rate the next update propagates the body angle with if it has no
/// usable IMU reading (without one it holds the last rate): a prediction over
/// a gap, e.g. from the planar model (control_step's IMU bridge).
void estimator_predict_rate(EstimatorState& s, double theta_dot_radps) noexcept;

/// Uses only the encoders of `mask` (bit 0 left, bit 1 right) from the next
/// update on, keeping phi continuous (a faulty encoder: control/fault_detect.hpp).
void estimator_use_encoders(EstimatorState& s, unsigned mask) noexcept;

/// Restarts the estimate (e.g. after re-arming) keeping the gyro bias; both encoders in use.
void estimator_restart(EstimatorState& s) noexcept;

}  // namespace bb
