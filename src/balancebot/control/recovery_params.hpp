#pragma once
/// @file recovery_params.hpp
/// The `control.recovery` section: large-angle recovery (control/recovery.hpp).

#include "balancebot/core/param_visitor.hpp"

namespace bb {

struct RecoveryParams {
  bool enabled = true;                 ///< large-angle recovery on
  double engage_angle_rad = 0.4;       ///< |theta| above which the recovery law takes over
  double release_angle_rad = 0.1;      ///< |theta| below which the linear controller takes over again
  double approach_decel_radps2 = 20.0; ///< the approach to upright slows at this pitch deceleration
  double rate_gain_per_radps = 1.0;    ///< duty per rad/s of pitch-rate error from the approach curve
  bool predict_fall = true;            ///< beyond engage_angle_rad, disarm (tip_over) when a fall is certain
  double fall_angle_rad = 1.35;        ///< the prediction's ground: no fall is stopped past it
  double predict_horizon_s = 0.8;      ///< length of the prediction

  template <class V>
  void visit(V& v) {
    v.flag("enabled", enabled,
           "Large-angle recovery: beyond engage_angle_rad the balance duty comes from the recovery law (full righting duty, "
           "braked onto an approach curve to upright) in place of the PID cascade or the LQR, which take over again below "
           "release_angle_rad.");
    v.num("engage_angle_rad", engage_angle_rad, "rad", Range::open_closed(0.0, 1.5), "|theta| above which the recovery law takes over.");
    v.num("release_angle_rad", release_angle_rad, "rad", Range::open_closed(0.0, 1.5),
          "|theta| below which the linear controller takes over again (below engage_angle_rad).");
    v.num("approach_decel_radps2", approach_decel_radps2, "rad/s^2", Range::positive(),
          "Approach curve: the pitch rate towards upright is at most sqrt(2 a |theta|), so that the body arrives at rest.");
    v.num("rate_gain_per_radps", rate_gain_per_radps, "s/rad", Range::positive(),
          "Duty per rad/s by which the pitch rate misses the approach curve (then clamped to the duty limit).");
    v.flag("predict_fall", predict_fall,
           "Beyond engage_angle_rad, the planar model run ahead under full righting duty from the estimate: a body that "
           "reaches fall_angle_rad before it turns back towards upright cannot be caught, and the robot disarms (tip_over) "
           "at once instead of at control.limits.tip_angle_rad.");
    v.num("fall_angle_rad", fall_angle_rad, "rad", Range::open_closed(0.0, 1.5707963267948966),
          "The prediction's fall: the angle past which no fall can be stopped.");
    v.num("predict_horizon_s", predict_horizon_s, "s", Range::closed(0.1, 2.0),
          "Length of the fall prediction; a body still between upright and fall_angle_rad at its end counts as recoverable.");
  }
};

}  // namespace bb
