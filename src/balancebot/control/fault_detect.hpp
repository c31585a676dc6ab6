#pragma once
/// @file fault_detect.hpp
/// Fault detectors of the control step that cross-check one sensor against
/// the others and against the robot's model (docs/safety.md has every
/// threshold and latency). They run every tick before the estimator, on the
/// raw sample and last tick's estimate, so a bad encoder count is caught before
/// it reaches the wheel-angle estimate.
///
/// Encoders (per tick, both wheels as the estimator reads them, + forward):
/// - yaw consistency: the wheels' differential turn r (dR - dL) / b over the
///   tick must match the gyro's yaw increment dt (w_z - bias_z) / cos(theta)
///   (no wheel slip). A one-tick disagreement above safety.encoder_jump_counts
///   counts of one wheel is a jump; the wheel whose count change departs more
///   from its last change is the one that jumped. A count change faster than
///   the physical bound (safety.encoder_speed_margin x the motor's no-load
///   speed at the battery's voltage, plus |theta_dot|) is a jump too.
/// - stuck: for each wheel, the disagreement summed since that wheel's count
///   last changed (leaking with safety.encoder_stuck_leak_s). When it exceeds
///   safety.encoder_stuck_yaw_rad the still wheel's encoder is stuck (the gyro
///   and the other wheel saw a turn the still wheel cannot explain).
/// - unreadable: an encoder the backend could not read this tick
///   (SensorSample::enc_valid false: the robot's read error; its count holds
///   the last good value) is latched as stuck in that tick, the same reaction
///   as a stuck count: hold on the other encoder, disarm when both are lost.
/// Motors (generalised-momentum observer, De Luca's residual): with the plant's
/// mass matrix (sim/plant.hpp) the momenta p1 = M11 v + M12 psi_dot + M13(theta)
/// theta_dot and p2 = M12 v + M22(theta) psi_dot + M23 theta_dot (M13 = m_b L
/// cos(theta) - kappa J_rot / r and M23 with the rotors turning with the motors) obey
///   dp1/dt = (tau_L + tau_R) / r + m_b L sin(theta) psi_dot^2,
///   dp2/dt = b (tau_R - tau_L) / (2 r) - m_b L sin(theta) v psi_dot,
/// whatever the body does. The residual rho (gain safety.motor_observer_gain)
/// follows the torque the motors did not give: with motor i at strength k_i
/// (1 healthy, 0 open circuit) tau_i = k_i e_i - b_i w_i, e_i = tau_s/V_nom d_i V
/// - (tau_s/omega_NL - b_i) w_i, so rho = filter(Phi) (k - 1). A least-squares
/// fit with forgetting (safety.motor_window_s) under "one motor at fault"
/// estimates k_i; below safety.motor_weak_strength (with enough excitation,
/// safety.motor_min_information) for safety.motor_persist_s the motor is weak,
/// below safety.motor_dead_strength it is dead.
/// Battery: first-order low-pass (safety.battery_filter_s) of the reading,
/// compared with safety.battery_low_v (hold) and safety.battery_stop_v (disarm).
///
/// Encoder and motor detections latch until fault_detect_reset() (on arming);
/// they run only while armed with the IMU healthy.

#include "balancebot/hal/hal.hpp"

#include <array>

namespace bb {

struct SafetyParams;
struct RobotParams;
struct MotorPair;

struct FaultDetectConstants {
  double dt_s = 0.01;
  double wheel_radius_m = 0.04;
  double baseline_m = 0.2;
  std::array<double, 2> rad_per_count{};  ///< estimator's, polarity included
  double count_rad = 0.0;                  ///< |one count| [rad]
  // encoders
  double enc_jump_yaw_rad = 0.0;           ///< per-tick |encoder yaw - gyro yaw| above: a jump
  double enc_speed_margin = 1.5;
  std::array<double, 2> no_load_radps{};   ///< at the nominal voltage
  std::array<double, 2> nominal_v{};
  double enc_stuck_yaw_rad = 0.02;
  double enc_stuck_keep = 1.0;             ///< per-tick leak factor of the stuck sums
  // motors (plant model)
  double m11 = 0.0, m12 = 0.0, mbl = 0.0, mbl2 = 0.0, m22_const = 0.0, jzz = 0.0, m13_rotor = 0.0, m23 = 0.0;
  std::array<double, 2> gain{};            ///< tau_s / V_nom [N m / V]
  std::array<double, 2> damp_e{};          ///< tau_s / omega_NL - b
  std::array<double, 2> visc{};            ///< b
  std::array<int, 2> motor_polarity{1, 1};
  double observer_gain = 10.0;             ///< [1/s]
  double forget = 0.99;                    ///< per tick
  double yaw_weight = 10.0;                ///< weight of the yaw channel (scaled to axle force) in the fit
  double min_information = 1.0;            ///< [N^2] sum of squared filtered regressors
  double weak_strength = 0.7;
  double dead_strength = 0.25;
  int motor_persist_ticks = 20;
  // battery
  double battery_keep = 0.9;               ///< low-pass pole exp(-dt / tau)
};

FaultDetectConstants make_fault_detect_constants(const SafetyParams& p, const RobotParams& robot, const MotorPair& motors,
                                                 double dt_s);

struct FaultDetectState {
  // latched detections
  std::array<bool, 2> enc_jump{}, enc_stuck{}, motor_weak{}, motor_dead{};
  std::array<double, 2> strength{1.0, 1.0};  ///< latest estimate of k_i (1 until measured)
  double battery_v = 0.0;                     ///< low-passed reading
  bool battery_init = false;
  // history
  bool have_prev = false;
  std::array<std::int64_t, 2> enc_prev{};
  std::array<double, 2> delta_prev{};         ///< last count change [rad]
  std::array<double, 2> stuck_sum{};          ///< yaw disagreement since the wheel last moved [rad]
  std::array<double, 3> gyro_prev{};
  // observer
  bool obs_init = false;
  std::array<double, 2> p0{}, integral{}, rho{};
  std::array<double, 2> force_prev{};         ///< model generalised forces of the last interval
  std::array<std::array<double, 2>, 2> phi_prev{};  ///< regressors of the last interval [channel][wheel]
  std::array<std::array<double, 2>, 2> phi_f{};     ///< filtered regressors
  double a_ll = 0.0, a_rr = 0.0, c_l = 0.0, c_r = 0.0;
  std::array<int, 2> weak_ticks{}, dead_ticks{};
};

struct FaultDetectInputs {
  const SensorSample* sample = nullptr;
  double theta_rad = 0.0;                 ///< last tick's estimate
  std::array<double, 3> gyro_bias{};      ///< estimator's
  std::array<double, 2> duty_forward{};   ///< last tick's command per wheel, + forward (0 when off)
  bool motors_were_enabled = false;
  bool active = false;                    ///< armed, IMU sample fresh and finite
};

/// One tick (noexcept, allocation-free).
void fault_detect_update(const FaultDetectConstants& c, FaultDetectState& s, const FaultDetectInputs& in) noexcept;

/// Clears the latched detections and the history (on arming); keeps the battery filter.
void fault_detect_reset(FaultDetectState& s) noexcept;

}  // namespace bb
