#include "balancebot/control/control_step.hpp"

#include "balancebot/control/lqr_gain.hpp"
#include "balancebot/model/planar_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace bb {

ControlConstants make_control_constants(const ControllerConfig& cfg) {
  ControlConstants c;
  c.dt_s = cfg.control.dt_s;
  c.controller = cfg.control.controller;
  c.estimator = make_estimator_constants(cfg.estimation, cfg.robot, cfg.motors, cfg.control.dt_s);
  c.safety = make_safety_constants(cfg.safety, cfg.control.limits, cfg.control.dt_s);
  c.detect = make_fault_detect_constants(cfg.safety, cfg.robot, cfg.motors, cfg.control.dt_s);
  c.stop_dv_radps = cfg.safety.stop_decel_mps2 / cfg.robot.wheel_radius_m * cfg.control.dt_s;
  c.stop_dw_radps = cfg.safety.stop_yaw_decel_radps2 * cfg.control.dt_s;
  c.duty_max = cfg.control.limits.duty_max;
  c.turn_duty_max = 0.5 * c.duty_max;
  c.max_lean_rad = cfg.drive.max_lean_rad;
  c.theta_trim_rad = cfg.control.pid.theta_trim_rad;

  c.d1 = Pid(cfg.control.pid.theta, c.dt_s);
  c.d1.limiter().set_limits(-c.duty_max, c.duty_max);
  c.d2 = Pid(cfg.control.pid.phi, c.dt_s);
  c.d2.limiter().set_limits(-c.max_lean_rad, c.max_lean_rad);
  c.d3 = Pid(cfg.control.pid.heading, c.dt_s);
  c.d3.limiter().set_limits(-c.turn_duty_max, c.turn_duty_max);

  const LqrDesign lqr = upright_lqr(cfg.robot, cfg.motors, cfg.control);
  for (int i = 0; i < 4; ++i) c.lqr_k[static_cast<std::size_t>(i)] = lqr.K[i];
  c.lqr_nbar = lqr.nbar;

  const PlanarCoefficients pc = planar_coefficients(cfg.robot, cfg.motors);
  c.model = pc;
  c.v_nominal = nominal_voltage(cfg.motors);
  c.velocity_ff = pc.damping / (pc.torque_gain * c.v_nominal);
  c.motor_polarity_left = cfg.motors.left.motor_polarity;
  c.motor_polarity_right = cfg.motors.right.motor_polarity;
  c.wheel_radius_m = cfg.robot.wheel_radius_m;
  c.rc_deadzone = cfg.drive.rc_deadzone;
  c.max_speed_mps = cfg.drive.max_speed_mps;
  c.max_accel_mps2 = cfg.drive.max_accel_mps2;
  c.max_turn_rate_radps = cfg.drive.max_turn_rate_radps;
  c.accel_angle_lp = first_order_lowpass(c.dt_s, 0.2);
  c.odo_geometry = odometry_geometry(cfg.odometry, cfg.robot);
  c.odo_params = cfg.odometry;
  c.odo_params.gyro_bias_window_s = 0.0;  // the estimator's gyro bias is removed before odometry
  c.encoder_polarity_left = cfg.motors.left.encoder_polarity;
  c.encoder_polarity_right = cfg.motors.right.encoder_polarity;
  c.d3_path = Pid(cfg.planning.heading, c.dt_s);
  c.d3_path.limiter().set_limits(-c.turn_duty_max, c.turn_duty_max);
  c.d2_path = Pid(cfg.planning.distance, c.dt_s);
  c.d2_path.limiter().set_limits(-c.max_lean_rad, c.max_lean_rad);
  // Each wheel must turn at +-psi_dot b / (2 r) rad/s; velocity_ff is the duty per rad/s.
  c.yaw_ff = cfg.planning.yaw_rate_feedforward ? c.velocity_ff * cfg.robot.baseline_m / (2.0 * c.wheel_radius_m) : 0.0;
  c.recovery = make_recovery_constants(cfg.control.recovery, pc, c.duty_max);
  return c;
}

ControlState make_control_state(const ControlConstants& c) {
  ControlState s;
  s.est = make_estimator_state(c.estimator);
  s.d1 = c.d1;
  s.d2 = c.d2;
  s.d3 = c.d3;
  s.balance_limit.set_limits(-c.duty_max, c.duty_max);
  s.balance_limit.set_soft_start(c.safety.soft_start_ticks * c.dt_s, c.dt_s);
  s.accel_angle_lp = c.accel_angle_lp;
  s.odo = OdometryTracker(c.odo_geometry, c.odo_params);
  s.d3_path = c.d3_path;
  s.d2_path = c.d2_path;
  return s;
}

namespace {

/// Every PID loop (balance, position, heading and the two path loops) back to rest.
void reset_pids(ControlState& s) noexcept {
  s.d1.reset();
  s.d2.reset();
  s.d3.reset();
  s.d3_path.reset();
  s.d2_path.reset();
}

void restart_controllers(const ControlConstants& c, ControlState& s) noexcept {
  reset_pids(s);
  s.balance_limit.restart();
  s.phi_ref_rad = s.est.est.phi_rad;
  s.phi_dot_ref_radps = 0.0;
  s.psi_ref_rad = s.est.est.psi_rad;
  s.last_linear = LinearRef::hold;
  s.last_turn = TurnRef::hold;
  s.ref_speed_radps = s.ref_turn_radps = 0.0;
  s.stopping = false;
  s.recovering = false;
  s.settle_v_radps = 0.0;
  s.one_wheel = false;
  fault_detect_reset(s.detect);
  (void)c;
}

/// Toward zero by at most `step`.
double toward_zero(double x, double step) noexcept { return x - std::clamp(x, -step, step); }

/// The gyro and accelerometer values all finite.
bool imu_finite(const SensorSample& in) noexcept {
  bool ok = true;
  for (double v : in.gyro_radps) ok = ok && std::isfinite(v);
  for (double v : in.accel_mps2) ok = ok && std::isfinite(v);
  return ok;
}

/// A reading the backend marked invalid (imu_valid false: a dropout, an I2C
/// error; the robot backend fills it with NaN) is absent, not non-finite: it
/// counts towards the stale timeout instead.
bool finite_sample(const SensorSample& in) noexcept {
  return std::isfinite(in.t_s) && std::isfinite(in.battery_v) && (!in.imu_valid || imu_finite(in));
}

}  // namespace

void force_armed(const ControlConstants& c, ControlState& s) noexcept {
  s.safety.mode = SafetyMode::armed;
  s.safety.reason = SafetyReason::arm_command;
  s.est.bias_count = c.estimator.bias_samples;
  s.balance_limit.restart();
  s.balance_limit.skip_soft_start();
  reset_pids(s);
  s.phi_ref_rad = 0.0;
  s.psi_ref_rad = 0.0;
  s.recovering = false;
  s.settle_v_radps = 0.0;
  s.one_wheel = false;
  fault_detect_reset(s.detect);
}

double rc_stick(double x, double dz) noexcept {
  if (!(x == x)) return 0.0;
  const double a = std::abs(x);
  if (a < dz) return 0.0;
  const double y = (a - dz) / (1.0 - dz);
  return std::copysign(std::min(y, 1.0), x);
}

namespace {

// ---- the stages of control_step, in the order it runs them.

/// Fault detectors (control/fault_detect.hpp), before the estimator: a bad
/// encoder count found this tick never reaches the wheel-angle estimate.
void detect_faults(const ControlConstants& c, ControlState& s, const SensorSample& in, bool was_armed, bool all_finite) noexcept {
  FaultDetectInputs fi;
  fi.sample = &in;
  fi.theta_rad = s.est.est.theta_rad;
  fi.gyro_bias = s.est.bias_radps;
  fi.duty_forward = s.duty_forward_prev;
  fi.motors_were_enabled = s.motors_enabled_prev;
  fi.active = was_armed && in.imu_valid && all_finite && s.est.initialised;
  fault_detect_update(c.detect, s.detect, fi);
  unsigned use = 3u;
  if (s.detect.enc_jump[0] || s.detect.enc_stuck[0]) use &= ~1u;
  if (s.detect.enc_jump[1] || s.detect.enc_stuck[1]) use &= ~2u;
  estimator_use_encoders(s.est, use);
}

/// IMU bridge (safety.imu_bridge_s): armed, on a tick without a usable IMU
/// reading (missing or non-finite) within the bridge, the pitch rate the
/// estimator propagates the body angle with is predicted from the planar
/// model with last tick's duty (the wheels' mean: their summed torque) and
/// the wheel speed from the encoders, instead of being held. True when it
/// bridged (the tick's warning bit kWarnImuBridged).
bool bridge_imu(const ControlConstants& c, ControlState& s, const SensorSample& in, bool was_armed) noexcept {
  if (!was_armed || (in.imu_valid && imu_finite(in)) || !s.est.initialised) return false;
  if (std::max(s.safety.stale, s.safety.nonfinite) >= c.safety.bridge_ticks) return false;  // past the bridge
  const Estimate& e = s.est.est;
  const double u = s.motors_enabled_prev ? 0.5 * (s.duty_forward_prev[0] + s.duty_forward_prev[1]) : 0.0;
  const double v = std::isfinite(in.battery_v) ? in.battery_v : c.v_nominal;
  const State4 x(e.theta_rad, e.theta_dot_radps, e.phi_rad, e.phi_dot_radps);
  const double rate = e.theta_dot_radps + c.dt_s * planar_dynamics(c.model, x, u, v)[kThetaDot];
  if (std::isfinite(rate)) estimator_predict_rate(s.est, rate);
  return true;
}

/// Odometry: the three models of report §II.C, every tick (the estimator's gyro bias removed).
void update_odometry(const ControlConstants& c, ControlState& s, const SensorSample& in) noexcept {
  OdometryInput oi;
  oi.enc_left = c.encoder_polarity_left * in.enc_left;
  oi.enc_right = c.encoder_polarity_right * in.enc_right;
  oi.gyro_x_radps = in.gyro_radps[0] - s.est.bias_radps[0];
  oi.gyro_z_radps = in.gyro_radps[2] - s.est.bias_radps[2];
  oi.theta_rad = s.est.est.theta_rad;
  oi.dt_s = c.dt_s;
  oi.gyro_valid = in.imu_valid && imu_finite(in);
  s.odo.update(oi);
}

struct SensorHealth {
  bool imu_fresh = false;  ///< a valid reading newer than the last
  bool repeated = false;   ///< bit for bit the last reading (a stuck IMU)
};

/// Sensor health, for safety.
SensorHealth sensor_health(ControlState& s, const SensorSample& in, bool all_finite) noexcept {
  SensorHealth h;
  h.imu_fresh = in.imu_valid && in.t_s > s.last_imu_t_s;
  if (in.imu_valid) {
    // Non-finite values are their own fault (sensor_nonfinite), not a repeat.
    h.repeated = all_finite && s.have_last_imu && std::memcmp(in.gyro_radps.data(), s.last_gyro.data(), sizeof(s.last_gyro)) == 0 &&
                 std::memcmp(in.accel_mps2.data(), s.last_accel.data(), sizeof(s.last_accel)) == 0;
    s.last_gyro = in.gyro_radps;
    s.last_accel = in.accel_mps2;
    s.have_last_imu = true;
  }
  if (h.imu_fresh) s.last_imu_t_s = in.t_s;
  return h;
}

/// The RC sticks as the reference (ref.use_rc): speed and turn rate, and the arm switch.
void rc_reference(const ControlConstants& c, const SensorSample& in, ControlReference& ref, bool& arm_request) noexcept {
  if (!ref.use_rc) return;
  ref.linear = LinearRef::velocity;
  ref.turn = TurnRef::rate;
  if (in.rc_valid) {
    ref.velocity_mps = rc_stick(in.rc[kRcThrottle], c.rc_deadzone) * c.max_speed_mps;
    ref.turn_rate_radps = rc_stick(in.rc[kRcTurn], c.rc_deadzone) * c.max_turn_rate_radps;
    arm_request = arm_request || in.rc[kRcArm] > 0.5;
  } else {
    ref.velocity_mps = 0.0;
    ref.turn_rate_radps = 0.0;
  }
}

/// Safety (uses last tick's saturation of the balance loop); on arming, the
/// estimator and the controllers start afresh from this sample.
SafetyDecision run_safety(const ControlConstants& c, ControlState& s, const SensorSample& in, const ControlReference& ref,
                          const SensorHealth& health, double accel_lp, bool arm_request, bool was_armed, bool bridged) noexcept {
  const Estimate& e = s.est.est;
  SafetyInputs si;
  si.imu_fresh = health.imu_fresh;
  si.all_finite = std::isfinite(in.t_s) && std::isfinite(in.battery_v);
  si.imu_nonfinite = in.imu_valid && !imu_finite(in);
  si.imu_bridged = bridged;
  si.imu_repeated = health.repeated;
  si.theta_rad = e.theta_rad;
  si.theta_accel_rad = accel_lp;
  si.inner_saturated = std::abs(s.u1) >= c.duty_max * (1.0 - 1e-9);
  si.battery_v = in.battery_v;
  si.rc_in_use = ref.use_rc || ref.remote_lost;
  si.rc_valid = in.rc_valid && !ref.remote_lost;
  si.arm_request = arm_request;
  si.disarm_request = ref.disarm;
  si.bias_ready = s.est.bias_ready(c.estimator);
  si.deadline_fault = ref.deadline_fault;
  // Large-angle recovery (control/recovery.hpp): engaged beyond engage_rad
  // (released below release_rad, further down); there, a certain fall disarms.
  const bool far = c.recovery.enabled && std::abs(e.theta_rad) > c.recovery.engage_rad;
  si.fall_predicted = far && was_armed &&
                      recovery_fall_predicted(c.recovery, e.theta_rad, e.theta_dot_radps, e.phi_dot_radps, in.battery_v);
  for (std::size_t i = 0; i < 2; ++i) {
    si.enc_jump[i] = s.detect.enc_jump[i];
    si.enc_stuck[i] = s.detect.enc_stuck[i];
    si.motor_weak[i] = s.detect.motor_weak[i];
    si.motor_dead[i] = s.detect.motor_dead[i];
  }
  si.battery_filtered_v = s.detect.battery_v;
  const SafetyDecision sd = safety_update(c.safety, s.safety, si);
  if (sd.just_armed) {
    estimator_restart(s.est);
    estimator_update(c.estimator, s.est, in, false);
    restart_controllers(c, s);
  }
  return sd;
}

/// Controlled stop (rc_hold, fault_hold): the references keep moving at their
/// last rates, which fall to zero at safety.stop_decel_mps2 and
/// stop_yaw_decel_radps2; then they stay: the robot holds where it stopped.
void controlled_stop(const ControlConstants& c, ControlState& s, const Estimate& e, ControlReference& ref) noexcept {
  if (!s.stopping) {
    s.stopping = true;
    s.stop_v_radps = s.ref_speed_radps;
    s.stop_w_radps = s.ref_turn_radps;
    if (s.last_linear == LinearRef::none) s.phi_ref_rad = e.phi_rad;
    if (s.last_turn == TurnRef::path) s.psi_ref_rad = e.psi_rad;  // from the odometry frame to the estimator's
  }
  s.stop_v_radps = toward_zero(s.stop_v_radps, c.stop_dv_radps);
  s.stop_w_radps = toward_zero(s.stop_w_radps, c.stop_dw_radps);
  s.phi_ref_rad += s.stop_v_radps * c.dt_s;
  s.phi_dot_ref_radps = s.stop_v_radps;
  s.psi_ref_rad += s.stop_w_radps * c.dt_s;
  s.ref_speed_radps = s.stop_v_radps;
  s.ref_turn_radps = s.stop_w_radps;
  ref.linear = LinearRef::velocity;  // the controllers' view: position loop on phi_ref, speed phi_dot_ref
  ref.turn = TurnRef::hold;
  s.last_linear = LinearRef::hold;
  s.last_turn = TurnRef::hold;
}

/// A motor just declared dead (the LQR): its references start where the robot
/// is, rolling on at the wheels' speed, which the controlled stop brings to 0
/// at stop_decel_mps2 (as after a recovery). The LQR's full-state error from a
/// reference left behind (the robot pushed on before the detection) asks the
/// one wheel for a return at full duty, faster than it can brake. On one wheel
/// the robot turns as it rolls: linearised about upright, the wheels'
/// difference D = (phi_R - phi_L) / 2 obeys J_D D_dd = tau_R - tau_L with
/// J_D = 4 r^2 J_zz / b^2 + m_w r^2 + I_w, and the forward equations see the
/// same tau, so J_D D_d = +-(a phi_d + (c - e) theta_d) from rest: the driven
/// wheel turns (1 + a / J_D) phi_d, 2.6 phi_d for the seed robot, and at its
/// no-load speed (42.8 rad/s) the robot rolls at only about 16 rad/s with no
/// torque left to brake or balance. The PID's outer loop is bounded by
/// drive.max_lean_rad; the LQR's position error is not.
void one_wheel_references(const ControlConstants& c, ControlState& s, const Estimate& e, const SafetyDecision& sd) noexcept {
  if (c.controller != ControllerKind::lqr || sd.dead_motor < 0 || s.one_wheel) return;
  s.one_wheel = true;
  s.phi_ref_rad = e.phi_rad;
  s.ref_speed_radps = e.phi_dot_radps;
  s.stop_v_radps = e.phi_dot_radps;
}

/// Reference shaping: the mission's references -> phi_ref, phi_dot_ref, psi_ref.
void shape_references(const ControlConstants& c, ControlState& s, const Estimate& e, const ControlReference& ref) noexcept {
  const double r = c.wheel_radius_m;
  s.stopping = false;
  if (ref.linear == LinearRef::hold && s.last_linear != LinearRef::hold) s.phi_ref_rad = e.phi_rad;
  switch (ref.linear) {
    case LinearRef::hold:
      // After a recovery the reference rolls on at the wheels' speed, which
      // falls to 0 at the controlled-stop deceleration (0 otherwise).
      s.settle_v_radps = toward_zero(s.settle_v_radps, c.stop_dv_radps);
      s.phi_ref_rad += s.settle_v_radps * c.dt_s;
      s.phi_dot_ref_radps = s.settle_v_radps;
      s.ref_speed_radps = s.settle_v_radps;
      break;
    case LinearRef::position: {
      // Approach the target at no more than max_speed_mps (a step becomes a ramp):
      // a raw 0.3 m step is a 7.5 rad wheel error, far past the duty limit.
      const double target = ref.position_m / r;
      const double max_step = c.max_speed_mps / r * c.dt_s;
      const double d = std::clamp(target - s.phi_ref_rad, -max_step, max_step);
      s.phi_ref_rad += d;
      s.phi_dot_ref_radps = 0.0;
      s.ref_speed_radps = d / c.dt_s;
      break;
    }
    case LinearRef::velocity: {
      if (s.last_linear != LinearRef::velocity && s.last_linear != LinearRef::hold) s.phi_ref_rad = e.phi_rad;
      // Speed changes at no more than max_accel_mps2: a balancing robot must lean
      // before it can accelerate, and a raw step asks for more than the motors have.
      const double max_dv = c.max_accel_mps2 / r * c.dt_s;
      s.phi_dot_ref_radps += std::clamp(ref.velocity_mps / r - s.phi_dot_ref_radps, -max_dv, max_dv);
      s.phi_ref_rad += s.phi_dot_ref_radps * c.dt_s;
      s.ref_speed_radps = s.phi_dot_ref_radps;
      break;
    }
    case LinearRef::none:
      s.phi_ref_rad = e.phi_rad;
      s.phi_dot_ref_radps = 0.0;
      s.ref_speed_radps = 0.0;
      break;
    case LinearRef::path:
      // Outer loop on the travelled distance (§II.C.4): phi_ref - phi = (d_ref - d) / r.
      s.phi_ref_rad = e.phi_rad + (ref.position_m - s.odo.distance_m()) / r;
      s.phi_dot_ref_radps = ref.velocity_mps / r;
      s.ref_speed_radps = s.phi_dot_ref_radps;
      break;
  }
  s.last_linear = ref.linear;
  if (ref.turn == TurnRef::hold && s.last_turn != TurnRef::hold) s.psi_ref_rad = e.psi_rad;
  if (ref.turn == TurnRef::heading) s.psi_ref_rad = ref.heading_rad;
  if (ref.turn == TurnRef::rate) s.psi_ref_rad += ref.turn_rate_radps * c.dt_s;
  if (ref.turn == TurnRef::path) s.psi_ref_rad = ref.heading_rad;  // odometry frame
  s.ref_turn_radps = ref.turn == TurnRef::rate || ref.turn == TurnRef::path ? ref.turn_rate_radps : 0.0;
  s.last_turn = ref.turn;
}

/// Large-angle recovery: engage, or hand back to the linear controller.
void update_recovery(const ControlConstants& c, ControlState& s, const Estimate& e, const ControlReference& ref) noexcept {
  if (!c.recovery.enabled) return;
  const double a = std::abs(e.theta_rad);
  if (!s.recovering && a > c.recovery.engage_rad) {
    s.recovering = true;
  } else if (s.recovering && a < c.recovery.release_rad) {
    s.recovering = false;
    s.d1.reset();
    // The PID cascade keeps its references: its outer loop, run all along,
    // asks for the lean back (up to drive.max_lean_rad) that brakes the
    // wheels. The LQR's full-state error from a reference left far behind
    // would saturate the duty the wrong way: its references start where the
    // robot is, rolling on at the wheels' speed, which falls at the
    // controlled-stop deceleration (hold) or the drive acceleration (velocity).
    if (c.controller == ControllerKind::lqr && ref.linear != LinearRef::path && ref.linear != LinearRef::none) {
      s.phi_ref_rad = e.phi_rad;
      if (ref.linear == LinearRef::hold) s.settle_v_radps = e.phi_dot_radps;
      if (ref.linear == LinearRef::velocity) s.phi_dot_ref_radps = e.phi_dot_radps;
    }
  }
}

/// The balance law: the balance controller's duty u1 (recovery, PID cascade or
/// LQR), through the duty limit and the soft start.
double balance_law(const ControlConstants& c, ControlState& s, const Estimate& e, const ControlReference& ref) noexcept {
  double u1 = 0.0;
  // The PID outer loop runs every tick, also during a recovery (its filters
  // stay continuous for the hand back); the recovery law ignores its output.
  const double lean = c.controller != ControllerKind::pid || ref.linear == LinearRef::none ? 0.0
                      : ref.linear == LinearRef::path ? s.d2_path.march(s.phi_ref_rad - e.phi_rad)
                                                      : s.d2.march(s.phi_ref_rad - e.phi_rad);
  if (s.recovering) {
    s.theta_ref_rad = 0.0;
    u1 = recovery_duty(c.recovery, e.theta_rad, e.theta_dot_radps);
  } else if (c.controller == ControllerKind::pid) {
    s.theta_ref_rad = lean + c.theta_trim_rad + ref.theta_offset_rad;
    u1 = s.d1.march(e.theta_rad - s.theta_ref_rad);
    // Following a path: the duty that holds the planned wheel speed against the
    // back-EMF (as the LQR's u_ff), so the cascade need not wind up its integrators
    // to cruise.
    if (ref.linear == LinearRef::path) u1 += c.velocity_ff * s.phi_dot_ref_radps;
  } else {
    s.theta_ref_rad = ref.theta_offset_rad;
    // On one wheel (a dead motor) the LQR holds the speed, not the position:
    // every correction of position there turns the robot (one_wheel_references),
    // and a push's position error, pulled back at the two-wheel gain, swings it
    // in a growing limit cycle of full-duty reversals (yaw +-2.5 rad, then the
    // fall). The speed error still brings it to the controlled stop.
    const bool pos = ref.linear != LinearRef::none && !s.one_wheel;
    const bool vel = ref.linear != LinearRef::none;
    const double x_err[4] = {e.theta_rad - s.theta_ref_rad, e.theta_dot_radps, pos ? e.phi_rad - s.phi_ref_rad : 0.0,
                             vel ? e.phi_dot_radps - s.phi_dot_ref_radps : 0.0};
    for (std::size_t i = 0; i < 4; ++i) u1 -= c.lqr_k[i] * x_err[i];
    u1 += c.velocity_ff * s.phi_dot_ref_radps;
  }
  return s.balance_limit.apply(u1);
}

/// The heading loop's u3 and the mixing of eq. 32 with battery compensation:
/// the forward duties of the two wheels (one wheel alone with a dead motor).
std::array<double, 2> mix(const ControlConstants& c, ControlState& s, const Estimate& e, const ControlReference& ref,
                          const SensorSample& in, const SafetyDecision& sd, double u1) noexcept {
  double u3 = 0.0;
  if (ref.turn == TurnRef::path) {
    // Heading loop on the odometry heading (§II.C.4) with the yaw-rate feedforward.
    const double ff = c.yaw_ff * ref.turn_rate_radps;
    u3 = std::clamp(s.d3_path.march(ref.heading_rad - s.odo.pose().psi_rad) + ff, -c.turn_duty_max, c.turn_duty_max);
  } else {
    u3 = s.d3.march(s.psi_ref_rad - e.psi_rad);
  }
  const double comp = c.v_nominal / in.battery_v;  // plausible here: safety checked the range
  s.u1 = u1;
  s.u3 = u3;
  double u_left = 0.0, u_right = 0.0;
  if (sd.dead_motor >= 0) {
    // One motor gives no torque: the other wheel alone carries the balance
    // torque of both (the heading cannot be held).
    s.u3 = 0.0;
    const double u = std::clamp(2.0 * u1 * comp, -c.duty_max, c.duty_max);
    u_left = sd.dead_motor == 0 ? 0.0 : u;
    u_right = sd.dead_motor == 1 ? 0.0 : u;
  } else {
    u_left = std::clamp((u1 - u3) * comp, -c.duty_max, c.duty_max);
    u_right = std::clamp((u1 + u3) * comp, -c.duty_max, c.duty_max);
  }
  if (!(u_left == u_left) || !(u_right == u_right)) u_left = u_right = 0.0;
  return {u_left, u_right};
}

/// Motors off: nothing runs; the references follow the robot.
void rest_disarmed(ControlState& s, const Estimate& e) noexcept {
  s.u1 = s.u3 = 0.0;
  s.recovering = false;
  s.one_wheel = false;
  s.settle_v_radps = 0.0;
  s.phi_ref_rad = e.phi_rad;
  s.psi_ref_rad = e.psi_rad;
  s.theta_ref_rad = 0.0;
  s.stopping = false;
}

/// What the tick hands on: the command, the estimates, the odometry, the references.
ControlOutputs outputs(const ControlConstants& c, const ControlState& s, const ActuatorCommand& cmd, const ControlReference& ref) noexcept {
  ControlOutputs out;
  out.command = cmd;
  out.estimate = s.est.est;
  out.pose = s.odo.pose();
  out.distance_m = s.odo.distance_m();
  out.arc = s.odo.arc();
  out.icr = s.odo.icr();
  out.gyro = s.odo.gyro();
  out.u_balance = s.u1;
  out.u_turn = s.u3;
  out.mode = s.safety.mode;
  out.reason = s.safety.reason;
  out.warnings = s.safety.warnings;
  out.detected = s.safety.detected;
  out.ref_theta_rad = s.theta_ref_rad;
  out.ref_phi_rad = s.phi_ref_rad;
  out.ref_psi_rad = s.psi_ref_rad;
  out.ref_v_mps = s.phi_dot_ref_radps * c.wheel_radius_m;
  if (ref.linear == LinearRef::path) out.ref_d_m = ref.position_m;
  out.recovering = s.recovering;
  return out;
}

}  // namespace

ControlOutputs control_step(const ControlConstants& c, ControlState& s, const SensorSample& in,
                            const ControlReference& ref_in) noexcept {
  ++s.ticks;
  const bool was_armed = is_armed(s.safety.mode);
  const bool all_finite = finite_sample(in);
  detect_faults(c, s, in, was_armed, all_finite);
  const bool bridged = bridge_imu(c, s, in, was_armed);
  estimator_update(c.estimator, s.est, in, !was_armed);
  const double accel_lp = s.accel_angle_lp.march(s.est.est.theta_accel_rad);
  update_odometry(c, s, in);
  const SensorHealth health = sensor_health(s, in, all_finite);
  ControlReference ref = ref_in;
  bool arm_request = ref.arm;
  rc_reference(c, in, ref, arm_request);
  const SafetyDecision sd = run_safety(c, s, in, ref, health, accel_lp, arm_request, was_armed, bridged);
  const Estimate& e = s.est.est;
  ActuatorCommand cmd;
  std::array<double, 2> duty{0.0, 0.0};
  if (sd.motors_enabled) {
    one_wheel_references(c, s, e, sd);
    if (sd.hold_position) {
      controlled_stop(c, s, e, ref);
    } else {
      shape_references(c, s, e, ref);
    }
    update_recovery(c, s, e, ref);
    const double u1 = balance_law(c, s, e, ref);
    duty = mix(c, s, e, ref, in, sd, u1);
    cmd.duty_left = c.motor_polarity_left * duty[0];
    cmd.duty_right = c.motor_polarity_right * duty[1];
    cmd.motors_enabled = true;
  } else {
    rest_disarmed(s, e);
  }
  s.duty_forward_prev = duty;
  s.motors_enabled_prev = cmd.motors_enabled;
  return outputs(c, s, cmd, ref);
}

}  // namespace bb
