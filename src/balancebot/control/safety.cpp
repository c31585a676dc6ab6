#include "balancebot/control/safety.hpp"

#include "balancebot/control/control_params.hpp"
#include "balancebot/control/safety_params.hpp"
#include "balancebot/hal/backend.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

const char* to_string(SafetyMode m) noexcept {
  switch (m) {
    case SafetyMode::disarmed: return "disarmed";
    case SafetyMode::soft_start: return "soft_start";
    case SafetyMode::armed: return "armed";
    case SafetyMode::rc_hold: return "rc_hold";
    case SafetyMode::fault_hold: return "fault_hold";
  }
  return "?";
}

const char* to_string(SafetyReason r) noexcept {
  switch (r) {
    case SafetyReason::startup: return "startup";
    case SafetyReason::picked_up: return "picked_up";
    case SafetyReason::arm_command: return "arm_command";
    case SafetyReason::soft_start_done: return "soft_start_done";
    case SafetyReason::tip_over: return "tip_over";
    case SafetyReason::saturated: return "saturated";
    case SafetyReason::imu_stale: return "imu_stale";
    case SafetyReason::sensor_nonfinite: return "sensor_nonfinite";
    case SafetyReason::imu_stuck: return "imu_stuck";
    case SafetyReason::estimate_disagrees: return "estimate_disagrees";
    case SafetyReason::rc_link_lost: return "rc_link_lost";
    case SafetyReason::rc_timeout: return "rc_timeout";
    case SafetyReason::rc_link_restored: return "rc_link_restored";
    case SafetyReason::battery_low: return "battery_low";
    case SafetyReason::battery_implausible: return "battery_implausible";
    case SafetyReason::disarm_command: return "disarm_command";
    case SafetyReason::bias_not_ready: return "bias_not_ready";
    case SafetyReason::not_upright: return "not_upright";
    case SafetyReason::fault_active: return "fault_active";
    case SafetyReason::deadline_overrun: return "deadline_overrun";
    case SafetyReason::encoder_left_jump: return "encoder_left_jump";
    case SafetyReason::encoder_right_jump: return "encoder_right_jump";
    case SafetyReason::encoder_left_stuck: return "encoder_left_stuck";
    case SafetyReason::encoder_right_stuck: return "encoder_right_stuck";
    case SafetyReason::encoders_lost: return "encoders_lost";
    case SafetyReason::motor_left_weak: return "motor_left_weak";
    case SafetyReason::motor_right_weak: return "motor_right_weak";
    case SafetyReason::motor_left_dead: return "motor_left_dead";
    case SafetyReason::motor_right_dead: return "motor_right_dead";
    case SafetyReason::battery_low_hold: return "battery_low_hold";
    case SafetyReason::battery_empty: return "battery_empty";
  }
  return "?";
}


SafetyConstants make_safety_constants(const SafetyParams& p, const LimitParams& limits, double dt) {
  SafetyConstants c;
  c.tip_angle_rad = limits.tip_angle_rad;
  c.lying_angle_rad = p.pickup_lying_angle_rad;
  c.upright_angle_rad = p.pickup_upright_angle_rad;
  c.disagree_angle_rad = p.disagree_angle_rad;
  c.battery_low_v = p.battery_low_v;
  c.battery_stop_v = p.battery_stop_v;
  c.battery_min_v = p.battery_min_v;
  c.battery_max_v = p.battery_max_v;
  c.lying_ticks = seconds_to_ticks(p.pickup_lying_time_s, dt, "safety.pickup_lying_time_s");
  c.upright_ticks = seconds_to_ticks(p.pickup_upright_time_s, dt, "safety.pickup_upright_time_s");
  c.soft_start_ticks = p.soft_start_s > 0.0 ? seconds_to_ticks(p.soft_start_s, dt, "safety.soft_start_s") : 0;
  c.saturation_ticks = seconds_to_ticks(p.saturation_time_s, dt, "safety.saturation_time_s");
  c.stale_ticks = seconds_to_ticks(p.sensor_timeout_s, dt, "safety.sensor_timeout_s");
  c.bridge_ticks = p.imu_bridge_s > 0.0 ? seconds_to_ticks(p.imu_bridge_s, dt, "safety.imu_bridge_s", 0) : 0;
  c.stuck_ticks = seconds_to_ticks(p.stuck_time_s, dt, "safety.stuck_time_s");
  c.disagree_ticks = seconds_to_ticks(p.disagree_time_s, dt, "safety.disagree_time_s");
  c.rc_timeout_ticks = seconds_to_ticks(p.rc_timeout_s, dt, "safety.rc_timeout_s");
  return c;
}

namespace {

void enter(SafetyState& s, SafetyMode m, SafetyReason r) noexcept {
  if (s.mode != m) ++s.transitions;
  s.mode = m;
  s.reason = r;
}

int count(int n, bool cond) noexcept { return cond ? std::min(n + 1, 1 << 30) : 0; }

}  // namespace

namespace {

// ---- the stages of safety_update, in the order it runs them.

/// The timers of the sensor and loop checks, and this tick's warnings.
void count_and_warn(const SafetyConstants& c, SafetyState& s, const SafetyInputs& in, bool armed, bool battery_plausible) noexcept {
  s.stale = count(s.stale, !in.imu_fresh);
  s.nonfinite = count(s.nonfinite, in.imu_nonfinite);
  s.stuck = count(s.stuck, in.imu_repeated);
  s.disagree = count(s.disagree, std::abs(in.theta_rad - in.theta_accel_rad) > c.disagree_angle_rad);
  s.sat = count(s.sat, armed && in.inner_saturated);
  s.rc_lost = count(s.rc_lost, armed && in.rc_in_use && !in.rc_valid);
  s.warnings = 0;
  if (battery_plausible && in.battery_v < c.battery_low_v) s.warnings |= kWarnBatteryLow;
  if (!in.bias_ready) s.warnings |= kWarnBiasNotReady;
  if (in.imu_bridged) s.warnings |= kWarnImuBridged;
}

/// Every fault present this tick (telemetry `detected`).
std::uint32_t detect(const SafetyConstants& c, const SafetyState& s, const SafetyInputs& in, bool armed, bool battery_plausible) noexcept {
  const double th = std::abs(in.theta_rad);
  const bool enc_bad[2] = {in.enc_jump[0] || in.enc_stuck[0], in.enc_jump[1] || in.enc_stuck[1]};
  std::uint32_t det = 0;
  auto flag = [&det](bool cond, SafetyReason r) {
    if (cond) det |= reason_bit(r);
  };
  // A gap in the IMU readings up to the bridge is ridden through (the model
  // predicts the body over it); a missing one also waits for sensor_timeout_s.
  flag(!in.all_finite || s.nonfinite > c.bridge_ticks, SafetyReason::sensor_nonfinite);
  flag(!battery_plausible, SafetyReason::battery_implausible);
  flag(s.stale > std::max(c.stale_ticks, c.bridge_ticks), SafetyReason::imu_stale);
  flag(s.stuck > c.stuck_ticks, SafetyReason::imu_stuck);
  flag(th > c.tip_angle_rad || (armed && in.fall_predicted), SafetyReason::tip_over);
  flag(enc_bad[0] && enc_bad[1], SafetyReason::encoders_lost);
  flag(battery_plausible && in.battery_filtered_v < c.battery_stop_v, SafetyReason::battery_empty);
  flag(s.sat > c.saturation_ticks, SafetyReason::saturated);
  flag(s.disagree > c.disagree_ticks, SafetyReason::estimate_disagrees);
  flag(in.deadline_fault, SafetyReason::deadline_overrun);
  flag(in.enc_jump[0], SafetyReason::encoder_left_jump);
  flag(in.enc_jump[1], SafetyReason::encoder_right_jump);
  flag(in.enc_stuck[0], SafetyReason::encoder_left_stuck);
  flag(in.enc_stuck[1], SafetyReason::encoder_right_stuck);
  flag(in.motor_dead[0], SafetyReason::motor_left_dead);
  flag(in.motor_dead[1], SafetyReason::motor_right_dead);
  flag(in.motor_weak[0] && !in.motor_dead[0], SafetyReason::motor_left_weak);
  flag(in.motor_weak[1] && !in.motor_dead[1], SafetyReason::motor_right_weak);
  flag(armed && battery_plausible && in.battery_filtered_v < c.battery_low_v, SafetyReason::battery_low_hold);
  flag(s.rc_lost > 0, SafetyReason::rc_link_lost);
  return det;
}

/// The first of each class in the documented order: a disarming fault, and a
/// holding fault not latched before.
struct Faults {
  bool faulted = false;
  SafetyReason fault = SafetyReason::startup;
  bool hold_new = false;
  SafetyReason hold = SafetyReason::startup;
};

Faults first_faults(std::uint32_t det, std::uint32_t hold_seen) noexcept {
  static constexpr SafetyReason kDisarmOrder[] = {
      SafetyReason::sensor_nonfinite, SafetyReason::battery_implausible, SafetyReason::imu_stale,
      SafetyReason::imu_stuck,        SafetyReason::tip_over,            SafetyReason::encoders_lost,
      SafetyReason::battery_empty,    SafetyReason::saturated,           SafetyReason::estimate_disagrees,
      SafetyReason::deadline_overrun};
  static constexpr SafetyReason kHoldOrder[] = {
      SafetyReason::encoder_left_jump, SafetyReason::encoder_right_jump, SafetyReason::encoder_left_stuck,
      SafetyReason::encoder_right_stuck, SafetyReason::motor_left_dead, SafetyReason::motor_right_dead,
      SafetyReason::motor_left_weak, SafetyReason::motor_right_weak, SafetyReason::battery_low_hold};
  Faults f;
  for (SafetyReason r : kDisarmOrder) {
    if (det & reason_bit(r)) {
      f.fault = r;
      f.faulted = true;
      break;
    }
  }
  for (SafetyReason r : kHoldOrder) {
    if ((det & reason_bit(r)) && !(hold_seen & reason_bit(r))) {
      f.hold = r;
      f.hold_new = true;
      break;
    }
  }
  return f;
}

/// Armed: a fault or a disarm command disarms; a new holding fault holds;
/// the RC link's loss holds and its return re-arms; the soft start ends.
void step_armed(const SafetyConstants& c, SafetyState& s, const SafetyInputs& in, const Faults& f) noexcept {
  if (f.faulted) {
    enter(s, SafetyMode::disarmed, f.fault);
  } else if (in.disarm_request) {
    enter(s, SafetyMode::disarmed, SafetyReason::disarm_command);
  } else if (f.hold_new) {
    // A holding fault (latched): controlled stop, then hold, balancing. A
    // later one only updates the reason.
    s.hold_seen |= reason_bit(f.hold);
    enter(s, SafetyMode::fault_hold, f.hold);
  } else if (s.mode == SafetyMode::fault_hold) {
    // stays until disarmed
  } else if (s.rc_lost > 0) {
    if (s.mode != SafetyMode::rc_hold) enter(s, SafetyMode::rc_hold, SafetyReason::rc_link_lost);
    else if (s.rc_lost == c.rc_timeout_ticks + 1) s.reason = SafetyReason::rc_timeout;  // still holding
  } else if (s.mode == SafetyMode::rc_hold) {
    enter(s, SafetyMode::armed, SafetyReason::rc_link_restored);
  } else if (s.mode == SafetyMode::soft_start) {
    if (++s.soft >= c.soft_start_ticks) enter(s, SafetyMode::armed, SafetyReason::soft_start_done);
  }
  if (!is_armed(s.mode)) {
    // Start the pick-up sequence over.
    s.lying_seen = false;
    s.lying = s.upright = 0;
  }
}

/// Disarmed: the pick-up sequence (rc_balance: lying down for a while, then
/// upright for a while) or an arm command arms, unless a check refuses it.
/// True when it armed.
bool step_disarmed(const SafetyConstants& c, SafetyState& s, const SafetyInputs& in, const Faults& f, bool arm_edge) noexcept {
  const double th = std::abs(in.theta_rad);
  s.lying = count(s.lying, th > c.lying_angle_rad);
  if (s.lying >= c.lying_ticks) s.lying_seen = true;
  s.upright = count(s.upright, s.lying_seen && th < c.upright_angle_rad);
  const bool picked_up = s.lying_seen && s.upright >= c.upright_ticks;
  if (!picked_up && !arm_edge) return false;
  SafetyReason refuse = SafetyReason::startup;
  bool refused = true;
  // Tip-over, both encoders and a spent battery are judged while armed
  // (the pick-up and the battery_low check cover them here).
  if (f.faulted && f.fault != SafetyReason::tip_over && f.fault != SafetyReason::encoders_lost && f.fault != SafetyReason::battery_empty)
    refuse = SafetyReason::fault_active;
  else if (th >= c.upright_angle_rad) refuse = SafetyReason::not_upright;
  else if (in.battery_v < c.battery_low_v) refuse = SafetyReason::battery_low;
  else if (!in.bias_ready) refuse = SafetyReason::bias_not_ready;
  else refused = false;
  if (refused) {
    s.reason = refuse;  // stays disarmed; a pick-up keeps trying while held upright
    return false;
  }
  enter(s, c.soft_start_ticks > 0 ? SafetyMode::soft_start : SafetyMode::armed, picked_up ? SafetyReason::picked_up : SafetyReason::arm_command);
  s.soft = 0;
  s.sat = s.rc_lost = 0;
  s.hold_seen = 0;
  s.lying_seen = false;
  s.lying = s.upright = 0;
  return true;
}

}  // namespace

SafetyDecision safety_update(const SafetyConstants& c, SafetyState& s, const SafetyInputs& in) noexcept {
  const bool battery_plausible = in.battery_v >= c.battery_min_v && in.battery_v <= c.battery_max_v;
  const bool armed = is_armed(s.mode);
  count_and_warn(c, s, in, armed, battery_plausible);
  s.detected = detect(c, s, in, armed, battery_plausible);
  const Faults f = first_faults(s.detected, s.hold_seen);
  const bool arm_edge = in.arm_request && !s.arm_prev;
  s.arm_prev = in.arm_request;
  SafetyDecision d;
  if (armed) {
    step_armed(c, s, in, f);
  } else {
    d.just_armed = step_disarmed(c, s, in, f, arm_edge);
  }
  if (s.mode == SafetyMode::soft_start) s.warnings |= kWarnSoftStart;
  if (!is_armed(s.mode)) s.warnings &= ~kWarnImuBridged;  // disarmed by it: nothing was bridged
  d.motors_enabled = is_armed(s.mode);
  d.hold_position = s.mode == SafetyMode::rc_hold || s.mode == SafetyMode::fault_hold;
  if (s.mode == SafetyMode::fault_hold) {
    if (in.motor_dead[0] && !in.motor_dead[1]) d.dead_motor = 0;
    if (in.motor_dead[1] && !in.motor_dead[0]) d.dead_motor = 1;
  }
  return d;
}

}  // namespace bb
