#pragma once
/// @file safety_params.hpp
/// The optional `safety` section: arming by pick-up (as librobotcontrol's
/// rc_balance), soft start, fault detection thresholds, RC-loss and battery
/// limits of the safety state machine (control/safety.hpp). The tip-over angle
/// and duty limit stay in `control.limits`.

#include "balancebot/core/param_visitor.hpp"

namespace bb {

struct SafetyParams {
  double pickup_lying_angle_rad = 0.6;   ///< |theta| above which the robot lies down
  double pickup_lying_time_s = 0.5;
  double pickup_upright_angle_rad = 0.1; ///< |theta| below which the robot is held upright
  double pickup_upright_time_s = 0.5;
  double soft_start_s = 0.3;
  double saturation_time_s = 1.0;        ///< inner loop saturated longer than this: disarm
  double sensor_timeout_s = 0.02;        ///< no fresh IMU sample for longer than this: disarm
  double imu_bridge_s = 0.03;            ///< a gap in the IMU readings up to this long is bridged by the model
  double stuck_time_s = 0.01;            ///< IMU values bit-identical for longer than this: disarm
  double disagree_angle_rad = 0.35;      ///< |theta - accelerometer angle (low-passed)| above this ...
  double disagree_time_s = 0.5;          ///< ... for longer than this: disarm
  double rc_timeout_s = 1.0;             ///< RC link lost: hold position; after this the reason says rc_timeout
  double battery_low_v = 10.5;           ///< below: warning, arming refused; armed: hold (controlled stop)
  double battery_stop_v = 9.6;           ///< filtered reading below this while armed: disarm
  double battery_filter_s = 0.1;         ///< low-pass time constant of the battery reading for low/stop
  double battery_min_v = 5.0;            ///< plausible battery reading range; outside is a fault
  double battery_max_v = 17.0;
  double encoder_jump_counts = 10.0;     ///< one-tick encoder/gyro yaw disagreement, in counts of one wheel
  double encoder_speed_margin = 1.5;     ///< count change faster than this x no-load speed: a jump
  double encoder_stuck_yaw_rad = 0.02;   ///< yaw disagreement summed while one count is still: stuck
  double encoder_stuck_leak_s = 2.0;     ///< leak time constant of that sum
  double motor_observer_gain = 20.0;     ///< momentum observer bandwidth [1/s]
  double motor_window_s = 1.0;           ///< forgetting time of the motor-strength fit
  double motor_min_information = 20.0;   ///< excitation needed before the fit is trusted [N^2]
  double motor_weak_strength = 0.6;      ///< estimated strength below: weak motor (hold)
  double motor_dead_strength = 0.25;     ///< below: dead motor (hold on one wheel; disarm if balance fails)
  double motor_persist_s = 0.08;         ///< the estimate must stay below for this long
  double stop_decel_mps2 = 0.5;          ///< controlled stop (hold): the forward speed reference falls at this rate
  double stop_yaw_decel_radps2 = 2.0;    ///< ... and the turn rate at this rate

  template <class V>
  void visit(V& v) {
    v.num("pickup_lying_angle_rad", pickup_lying_angle_rad, "rad", Range::open_closed(0.0, 1.6),
          "Pick-up to arm, step 1: |theta| above this counts as lying down.");
    v.num("pickup_lying_time_s", pickup_lying_time_s, "s", Range::closed(0.0, kMaxConfiguredTimeS), "Pick-up to arm: time lying down.");
    v.num("pickup_upright_angle_rad", pickup_upright_angle_rad, "rad", Range::open_closed(0.0, 1.0),
          "Pick-up to arm, step 2 (and arm command): |theta| below this counts as upright.");
    v.num("pickup_upright_time_s", pickup_upright_time_s, "s", Range::closed(0.0, kMaxConfiguredTimeS), "Pick-up to arm: time held upright.");
    v.num("soft_start_s", soft_start_s, "s", Range::closed(0.0, kMaxConfiguredTimeS), "After arming, the duty limit ramps from 0 to control.limits.duty_max over this time.");
    v.num("saturation_time_s", saturation_time_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Disarm when the inner balance loop stays saturated longer than this.");
    v.num("sensor_timeout_s", sensor_timeout_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Disarm when no fresh IMU sample (valid, newer time stamp) arrives for longer than this.");
    v.num("imu_bridge_s", imu_bridge_s, "s", Range::closed(0.0, 0.2),
          "Armed, a gap in the IMU readings (missing or non-finite) up to this long is bridged: the body angle and rate are predicted from the planar model with the last duty and the encoders, and the tick has warning bit 8; only a longer gap disarms (imu_stale, or sensor_nonfinite for non-finite readings; a missing reading also waits for sensor_timeout_s). 0: no bridge, a non-finite reading disarms at once.");
    v.num("stuck_time_s", stuck_time_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Disarm when every IMU value repeats bit for bit for longer than this (a real IMU always has noise; 0.01 s: three identical samples at 100 Hz).");
    v.num("disagree_angle_rad", disagree_angle_rad, "rad", Range::positive(),
          "Disarm when the body-angle estimate and the low-passed accelerometer angle differ by more than this ...");
    v.num("disagree_time_s", disagree_time_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "... for longer than this.");
    v.num("rc_timeout_s", rc_timeout_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "RC link lost while driving by RC: controlled stop and hold, balancing; after this time the reason becomes rc_timeout (still holding, never disarmed).");
    v.num("battery_low_v", battery_low_v, "V", Range::positive(), "Battery below this: warning flag; arming is refused; armed, the low-passed reading below it: controlled stop and hold.");
    v.num("battery_stop_v", battery_stop_v, "V", Range::positive(), "Armed, the low-passed battery reading below this: disarm (the battery is spent).");
    v.num("battery_filter_s", battery_filter_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Time constant of the low-pass on the battery reading for battery_low_v and battery_stop_v (a 2 V step crosses a 0.5 V margin after 1.4 of it).");
    v.num("battery_min_v", battery_min_v, "V", Range::positive(), "Battery readings below this are implausible: a sensor fault (disarm).");
    v.num("battery_max_v", battery_max_v, "V", Range::positive(), "Battery readings above this are implausible: a sensor fault (disarm).");
    v.num("encoder_jump_counts", encoder_jump_counts, "counts", Range::positive(),
          "Encoder jump: the wheels' yaw turn in one tick differs from the gyro's by more than this many counts of one wheel (hold on the other encoder).");
    v.num("encoder_speed_margin", encoder_speed_margin, "", Range::greater_than(1.0),
          "Encoder jump: a count change faster than this times the motor's no-load speed (at the battery's voltage) plus the pitch rate.");
    v.num("encoder_stuck_yaw_rad", encoder_stuck_yaw_rad, "rad", Range::positive(),
          "Encoder stuck: while one wheel's count stays still, the yaw disagreement between the encoders and the gyro summed beyond this.");
    v.num("encoder_stuck_leak_s", encoder_stuck_leak_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Leak time constant of the encoder-stuck sum (forgets old gyro drift).");
    v.num("motor_observer_gain", motor_observer_gain, "1/s", Range::positive(),
          "Bandwidth of the generalised-momentum observer whose residual is the torque the motors did not give.");
    v.num("motor_window_s", motor_window_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Forgetting time of the least-squares fit of each motor's strength.");
    v.num("motor_min_information", motor_min_information, "N^2", Range::positive(),
          "Excitation (sum of squared filtered motor-torque regressors, as axle force) before a motor's strength estimate is trusted.");
    v.num("motor_weak_strength", motor_weak_strength, "", Range::open_closed(0.0, 1.0), "Estimated motor strength (1 healthy) below this: weak motor (hold).");
    v.num("motor_dead_strength", motor_dead_strength, "", Range::open_closed(0.0, 1.0),
          "Estimated motor strength below this: dead motor (hold balancing on the other wheel; a fall disarms).");
    v.num("motor_persist_s", motor_persist_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "A motor's strength estimate must stay below the threshold this long.");
    v.num("stop_decel_mps2", stop_decel_mps2, "m/s^2", Range::positive(), "Controlled stop of a hold: the forward speed reference falls to 0 at this rate, then the position is held.");
    v.num("stop_yaw_decel_radps2", stop_yaw_decel_radps2, "rad/s^2", Range::positive(), "Controlled stop of a hold: the turn rate reference falls to 0 at this rate, then the heading is held.");
  }
};

/// The optional `drive` section: RC sticks and driving limits.
struct DriveParams {
  double rc_deadzone = 0.05;         ///< |stick| below this reads as 0
  double max_speed_mps = 0.5;        ///< full throttle stick
  double max_turn_rate_radps = 2.0;  ///< full turn stick, + counter-clockwise
  double max_lean_rad = 0.25;        ///< |theta_ref| limit of the PID outer loop
  double max_accel_mps2 = 1.0;       ///< velocity references change at most this fast

  template <class V>
  void visit(V& v) {
    v.num("rc_deadzone", rc_deadzone, "", Range{0.0, 1.0, true, false}, "RC stick dead zone: |channel| below it reads 0; the rest is rescaled to [-1, 1].");
    v.num("max_speed_mps", max_speed_mps, "m/s", Range::positive(), "Forward speed at full throttle stick.");
    v.num("max_turn_rate_radps", max_turn_rate_radps, "rad/s", Range::positive(), "Turn rate at full turn stick (+ counter-clockwise).");
    v.num("max_accel_mps2", max_accel_mps2, "m/s^2", Range::positive(), "Velocity references (RC throttle, velocity steps) ramp at this acceleration.");
    v.num("max_lean_rad", max_lean_rad, "rad", Range::open_closed(0.0, 0.8), "Limit of the body-angle reference the PID position loop D2 may ask for.");
  }
};

}  // namespace bb
