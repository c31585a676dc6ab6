#pragma once
/// @file safety.hpp
/// The safety state machine of the control step. Every transition records a
/// reason code (telemetry columns `mode`, `armed`, `reason`, `detected`;
/// docs/telemetry.md, docs/safety.md).
///
///   disarmed --(picked up: lying |theta| > lying angle for lying time, then upright
///               |theta| < upright angle for upright time; or an arm command edge)-->
///   soft_start --(soft_start_s elapsed)--> armed
///   armed --(RC link lost while driving by RC)--> rc_hold --(link back)--> armed
///   any armed mode --(a fault that leaves pitch control)--> fault_hold (latched)
///   any armed mode --(a fault that leaves no balance)--> disarmed, motors off
///
/// Disarming faults, checked in this order every tick: non-finite sensor value,
/// implausible battery reading, no fresh IMU sample for sensor_timeout_s, IMU
/// values bit-identical for stuck_time_s, |theta| > control.limits.tip_angle_rad,
/// both encoders faulty, low-passed battery below battery_stop_v, inner loop
/// saturated for saturation_time_s, estimate disagreeing with the accelerometer
/// for disagree_time_s, deadline overruns (the runtime's count of consecutive
/// ticks that overran their period reached its limit), disarm command.
/// Holding faults (mode fault_hold: keep balancing, controlled stop, then hold
/// position until disarmed), in this order: one encoder jumping or stuck, a
/// dead motor, a weak motor (control/fault_detect.hpp), the low-passed battery
/// below battery_low_v. RC lost while driving by RC: rc_hold (controlled stop,
/// balancing, never disarmed; after rc_timeout_s the reason says rc_timeout);
/// the link back: armed again. A dead motor's hold drives the other wheel alone
/// (SafetyDecision::dead_motor); if balance fails the tip-over or saturation
/// check disarms.
/// Arming is refused (reason recorded, still disarmed) while a fault is active,
/// the battery is low, the gyro bias is not calibrated or the robot is not upright.
/// After a disarm the pick-up sequence starts over: lie the robot down, then
/// pick it up.
///
/// safety_update() is noexcept, allocation-free and reads no clock: time is
/// counted in ticks of the control period.

#include <cstdint>

namespace bb {

struct SafetyParams;
struct LimitParams;

/// Telemetry `mode`.
enum class SafetyMode : std::uint8_t { disarmed = 0, soft_start = 1, armed = 2, rc_hold = 3, fault_hold = 4 };

/// Telemetry `reason`: why the last transition (or refusal to arm) happened.
enum class SafetyReason : std::uint8_t {
  startup = 0,             ///< initial state: disarmed
  picked_up = 1,           ///< armed by the pick-up sequence
  arm_command = 2,         ///< armed by an explicit arm command
  soft_start_done = 3,     ///< soft start finished: fully armed
  tip_over = 4,            ///< |theta| > control.limits.tip_angle_rad
  saturated = 5,           ///< inner loop saturated longer than safety.saturation_time_s
  imu_stale = 6,           ///< no fresh IMU sample for safety.sensor_timeout_s and safety.imu_bridge_s
  sensor_nonfinite = 7,    ///< a sensor value was NaN or infinite (the IMU's: longer than safety.imu_bridge_s)
  imu_stuck = 8,           ///< IMU values repeated bit for bit for safety.stuck_time_s
  estimate_disagrees = 9,  ///< |theta - accelerometer angle| > disagree_angle_rad for disagree_time_s
  rc_link_lost = 10,       ///< RC link lost while driving by RC: controlled stop, holding position
  rc_timeout = 11,         ///< RC link lost longer than safety.rc_timeout_s: still holding, balancing
  rc_link_restored = 12,   ///< RC link back: armed again
  battery_low = 13,        ///< arming refused: battery below safety.battery_low_v
  battery_implausible = 14,///< battery reading outside [battery_min_v, battery_max_v]: disarmed
  disarm_command = 15,     ///< explicit disarm command
  bias_not_ready = 16,     ///< arming refused: gyro bias still being calibrated
  not_upright = 17,        ///< arming refused: |theta| not below safety.pickup_upright_angle_rad
  fault_active = 18,       ///< arming refused: a sensor fault is still present
  deadline_overrun = 19,   ///< runtime.max_consecutive_overruns control ticks in a row overran their period
  encoder_left_jump = 20,  ///< left encoder count jumped: hold on the right encoder and the gyro
  encoder_right_jump = 21, ///< right encoder count jumped: hold on the left encoder and the gyro
  encoder_left_stuck = 22, ///< left encoder count stuck: hold on the right encoder and the gyro
  encoder_right_stuck = 23,///< right encoder count stuck: hold on the left encoder and the gyro
  encoders_lost = 24,      ///< both encoders faulty: disarmed
  motor_left_weak = 25,    ///< left motor gives less torque than its model: hold
  motor_right_weak = 26,   ///< right motor gives less torque than its model: hold
  motor_left_dead = 27,    ///< left motor gives no torque: hold balancing on the right wheel
  motor_right_dead = 28,   ///< right motor gives no torque: hold balancing on the left wheel
  battery_low_hold = 29,   ///< low-passed battery below safety.battery_low_v while armed: hold
  battery_empty = 30,      ///< low-passed battery below safety.battery_stop_v: disarmed
};
inline constexpr int kSafetyReasonCount = 31;

/// Bit of a reason in the telemetry `detected` mask (the detectors that see a
/// fault this tick, by the reason code they report).
constexpr std::uint32_t reason_bit(SafetyReason r) { return 1u << static_cast<int>(r); }

/// Bits of the telemetry `warn` column.
enum SafetyWarning : unsigned {
  kWarnBatteryLow = 1u,    ///< battery below safety.battery_low_v
  kWarnBiasNotReady = 2u,  ///< gyro bias not calibrated yet
  kWarnSoftStart = 4u,     ///< soft start ramp in progress
  kWarnImuBridged = 8u,    ///< armed without a usable IMU reading: the model bridged it (safety.imu_bridge_s)
};

const char* to_string(SafetyMode m) noexcept;
const char* to_string(SafetyReason r) noexcept;

/// Thresholds in ticks of the control period, from `control.limits` and `safety`.
struct SafetyConstants {
  double battery_stop_v = 9.6;
  double tip_angle_rad = 0.85;
  double lying_angle_rad = 0.6;
  double upright_angle_rad = 0.1;
  double disagree_angle_rad = 0.35;
  double battery_low_v = 10.5;
  double battery_min_v = 5.0;
  double battery_max_v = 17.0;
  int lying_ticks = 50;
  int upright_ticks = 50;
  int soft_start_ticks = 30;
  int saturation_ticks = 100;
  int stale_ticks = 2;
  int bridge_ticks = 3;          ///< safety.imu_bridge_s (0: no bridge)
  int stuck_ticks = 1;
  int disagree_ticks = 50;
  int rc_timeout_ticks = 100;
};

SafetyConstants make_safety_constants(const SafetyParams& safety, const LimitParams& limits, double dt_s);

/// What the control step observed this tick.
struct SafetyInputs {
  bool imu_fresh = true;         ///< imu_valid and a newer time stamp than the last fresh sample
  bool all_finite = true;        ///< every sensor value finite but the IMU's (imu_nonfinite)
  bool imu_nonfinite = false;    ///< imu_valid, yet a gyro or accelerometer value not finite
  bool imu_bridged = false;      ///< armed last tick, and no usable IMU reading this tick (the model bridged it)
  bool imu_repeated = false;     ///< every IMU value bit-identical to the previous sample
  double theta_rad = 0.0;        ///< body-angle estimate
  double theta_accel_rad = 0.0;  ///< accelerometer angle, low-passed
  bool inner_saturated = false;  ///< balance command at its limit this tick
  double battery_v = 12.0;
  bool rc_in_use = false;        ///< references come from the RC sticks
  bool rc_valid = false;
  bool arm_request = false;      ///< level; arming acts on its rising edge
  bool disarm_request = false;   ///< level
  bool bias_ready = false;
  bool deadline_fault = false;   ///< the runtime's consecutive-overrun limit was reached
  bool fall_predicted = false;   ///< control/recovery.hpp: no duty can stop this fall (tip_over)
  // control/fault_detect.hpp (latched there), index 0 left, 1 right
  bool enc_jump[2] = {false, false};
  bool enc_stuck[2] = {false, false};
  bool motor_weak[2] = {false, false};
  bool motor_dead[2] = {false, false};
  double battery_filtered_v = 12.0;  ///< low-passed battery reading
};

struct SafetyState {
  SafetyMode mode = SafetyMode::disarmed;
  SafetyReason reason = SafetyReason::startup;
  unsigned warnings = 0;
  std::uint32_t transitions = 0;  ///< count of mode changes
  std::uint32_t detected = 0;     ///< reason_bit of every fault detected this tick (telemetry `detected`)
  std::uint32_t hold_seen = 0;    ///< holding faults already reported since arming
  int stale = 0, stuck = 0, sat = 0, disagree = 0, rc_lost = 0;
  int nonfinite = 0;  ///< consecutive ticks with a non-finite IMU reading
  int lying = 0, upright = 0, soft = 0;
  bool lying_seen = false;
  bool arm_prev = false;
};

/// What the step must do this tick.
struct SafetyDecision {
  bool motors_enabled = false;  ///< false: command zero duty, motors off
  bool just_armed = false;      ///< reset the controllers and capture hold references
  bool hold_position = false;   ///< ignore driving references: controlled stop, then hold (rc_hold, fault_hold)
  int dead_motor = -1;          ///< 0 left, 1 right: that motor gives no torque, drive the other wheel alone
};

[[nodiscard]] inline bool is_armed(SafetyMode m) noexcept { return m != SafetyMode::disarmed; }

SafetyDecision safety_update(const SafetyConstants& c, SafetyState& s, const SafetyInputs& in) noexcept;

}  // namespace bb
