#pragma once
/// @file planning_params.hpp
/// The optional `planning` section: limits and tolerances of rotate-translate-
/// rotate waypoint following (planning/rtr.hpp). The limits keep the balance
/// loop inside its envelope: a forward acceleration a needs a lean of about
/// atan(a/g), and a short, smooth move keeps the wheel-position loop near its
/// linear range.

#include "balancebot/core/pid_gains.hpp"
#include "balancebot/core/param_visitor.hpp"

namespace bb {

struct PlanningParams {
  double max_speed_mps = 0.2;          ///< cruise speed of a translation
  double max_accel_mps2 = 0.2;         ///< peak forward acceleration (sinusoidal ramps)
  double max_yaw_rate_radps = 1.0;     ///< cruise yaw rate of a rotation
  double max_yaw_accel_radps2 = 2.0;   ///< peak yaw acceleration
  double position_tolerance_m = 0.005; ///< |distance error| that ends a translation
  double heading_tolerance_rad = 0.005;  ///< |heading error| that ends a rotation
  double settle_time_s = 0.5;          ///< time within tolerance before the next segment
  double segment_timeout_s = 5.0;      ///< extra time after a profile ends before moving on regardless
  double cross_track_gain_radpm = 2.0; ///< heading correction per metre of lateral offset while translating
  double max_cross_track_correction_rad = 0.2;  ///< bound on that correction
  /// Heading loop used while following a path (on the odometry heading), in place of
  /// control.pid.heading: Table I's D3 (K_P = 0.01) turns the seed robot at ~0.2 rad/s
  /// of bandwidth, too slow for a square. The yaw plant is about
  /// psi/u3 = (2 r omega_NL / b) / (s (tau s + 1)) = 16.7 / (s (0.095 s + 1)); K_P = 0.3
  /// puts the crossover near 5 rad/s with ~65 deg of phase margin.
  PidGains heading{0.3, 0.3, 0.01, 0.02};
  /// Wheel-travel loop (PID cascade only) used while following a path, in place of
  /// control.pid.phi: with Table I's D2 the seed robot's position swings +-0.2 m around a
  /// moving reference (period ~4 s); K_P = 0.02, K_D = 0.01 (a sweep in the simulator with
  /// the 5 % plant mismatch) damps it. Same units as D2: wheel-angle error (rad) to lean (rad).
  PidGains distance{0.02, 0.0003, 0.01, 0.02};
  bool yaw_rate_feedforward = true;    ///< add the duty that holds the planned yaw rate

  template <class V>
  void visit(V& v) {
    v.num("max_speed_mps", max_speed_mps, "m/s", Range::open_closed(0.0, 5.0), "Cruise speed of a translation.");
    v.num("max_accel_mps2", max_accel_mps2, "m/s^2", Range::open_closed(0.0, 10.0),
          "Peak forward acceleration of a translation (sinusoidal ramps: continuous acceleration).");
    v.num("max_yaw_rate_radps", max_yaw_rate_radps, "rad/s", Range::open_closed(0.0, 20.0), "Cruise yaw rate of a rotation.");
    v.num("max_yaw_accel_radps2", max_yaw_accel_radps2, "rad/s^2", Range::open_closed(0.0, 100.0),
          "Peak yaw acceleration of a rotation.");
    v.num("position_tolerance_m", position_tolerance_m, "m", Range::positive(),
          "Travelled-distance error under which a translation counts as arrived.");
    v.num("heading_tolerance_rad", heading_tolerance_rad, "rad", Range::positive(),
          "Heading error under which a rotation counts as arrived.");
    v.num("settle_time_s", settle_time_s, "s", Range::closed(0.0, kMaxConfiguredTimeS),
          "Time a segment's error must stay within tolerance before the next segment starts.");
    v.num("segment_timeout_s", segment_timeout_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS),
          "Time after a profile ends after which the next segment starts even if not within tolerance.");
    v.num("cross_track_gain_radpm", cross_track_gain_radpm, "rad/m", Range::non_negative(),
          "While translating, the heading reference turns back toward the line by this much per metre of lateral offset "
          "(odometry); 0 = pure rotate-translate-rotate.");
    v.num("max_cross_track_correction_rad", max_cross_track_correction_rad, "rad", Range::closed(0.0, 1.0),
          "Bound on the cross-track heading correction.");
    v.section("heading", heading,
              "Heading PID (odometry heading error, rad, to differential duty u3) used while following a path, in place of "
              "control.pid.heading.",
              Presence::optional);
    v.section("distance", distance,
              "PID cascade only: wheel-travel error (travelled-distance error / r, rad) to body-angle reference (rad) "
              "used while following a path, in place of control.pid.phi.",
              Presence::optional);
    v.flag("yaw_rate_feedforward", yaw_rate_feedforward,
           "While following a path, add to u3 the duty that holds the planned yaw rate against the motors' back-EMF.");
  }
};

}  // namespace bb
