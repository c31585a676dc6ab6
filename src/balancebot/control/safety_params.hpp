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
  double sensor_timeout_s = 0.05;        ///< no fresh IMU sample for longer than this: disarm
  double stuck_time_s = 0.25;            ///< IMU values bit-identical for longer than this: disarm
  double disagree_angle_rad = 0.35;      ///< |theta - accelerometer angle (low-passed)| above this ...
  double disagree_time_s = 0.5;          ///< ... for longer than this: disarm
  double rc_timeout_s = 1.0;             ///< RC link lost: hold position, disarm after this
  double battery_low_v = 10.5;           ///< below: warning, arming refused
  double battery_min_v = 5.0;            ///< plausible battery reading range; outside is a fault
  double battery_max_v = 17.0;

  template <class V>
  void visit(V& v) {
    v.num("pickup_lying_angle_rad", pickup_lying_angle_rad, "rad", Range::open_closed(0.0, 1.6),
          "Pick-up to arm, step 1: |theta| above this counts as lying down.");
    v.num("pickup_lying_time_s", pickup_lying_time_s, "s", Range::non_negative(), "Pick-up to arm: time lying down.");
    v.num("pickup_upright_angle_rad", pickup_upright_angle_rad, "rad", Range::open_closed(0.0, 1.0),
          "Pick-up to arm, step 2 (and arm command): |theta| below this counts as upright.");
    v.num("pickup_upright_time_s", pickup_upright_time_s, "s", Range::non_negative(), "Pick-up to arm: time held upright.");
    v.num("soft_start_s", soft_start_s, "s", Range::non_negative(), "After arming, the duty limit ramps from 0 to control.limits.duty_max over this time.");
    v.num("saturation_time_s", saturation_time_s, "s", Range::positive(), "Disarm when the inner balance loop stays saturated longer than this.");
    v.num("sensor_timeout_s", sensor_timeout_s, "s", Range::positive(), "Disarm when no fresh IMU sample (valid, newer time stamp) arrives for longer than this.");
    v.num("stuck_time_s", stuck_time_s, "s", Range::positive(), "Disarm when every IMU value repeats bit for bit for longer than this (a real IMU always has noise).");
    v.num("disagree_angle_rad", disagree_angle_rad, "rad", Range::positive(),
          "Disarm when the body-angle estimate and the low-passed accelerometer angle differ by more than this ...");
    v.num("disagree_time_s", disagree_time_s, "s", Range::positive(), "... for longer than this.");
    v.num("rc_timeout_s", rc_timeout_s, "s", Range::positive(), "RC link lost while driving by RC: hold position, then disarm after this time.");
    v.num("battery_low_v", battery_low_v, "V", Range::positive(), "Battery below this: warning flag while armed; arming is refused.");
    v.num("battery_min_v", battery_min_v, "V", Range::positive(), "Battery readings below this are implausible: a sensor fault (disarm).");
    v.num("battery_max_v", battery_max_v, "V", Range::positive(), "Battery readings above this are implausible: a sensor fault (disarm).");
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
