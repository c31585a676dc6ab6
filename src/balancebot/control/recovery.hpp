#pragma once
/// @file recovery.hpp
/// Large-angle recovery (docs/control.md, "Large-angle recovery").
///
/// Far from upright the linear controllers are the wrong tool: both saturate,
/// and the LQR's wheel terms take duty away from righting the body as the
/// wheels speed up. Beyond engage_angle_rad the balance duty is
///
///   u1 = duty_max clamp(k (theta_dot - theta_dot*(theta)), -1, 1),
///   theta_dot*(theta) = -sign(theta) sqrt(2 a |theta|),
///
/// full righting duty (u1 > 0 rights a forward lean) until the body swings
/// towards upright faster than the approach curve theta_dot*, then braking
/// onto it, so that the body arrives near upright nearly at rest. Below
/// release_angle_rad the PID cascade or the LQR takes over, its references
/// anchored where the robot is and moving on at the wheels' speed, which
/// then falls at the controlled-stop deceleration.
///
/// The fall prediction runs the planar model (model/planar_model.hpp) of the
/// configured robot ahead from the estimate under full righting duty: a body
/// that reaches fall_angle_rad before it turns back cannot be caught by any
/// duty (the righting acceleration falls with every unit of torque not given
/// now), and the robot disarms at once. A body still between upright and
/// fall_angle_rad at the horizon's end counts as recoverable.
///
/// Everything here is noexcept and allocation-free: it runs inside the control step.

#include "balancebot/control/recovery_params.hpp"
#include "balancebot/model/planar_model.hpp"

namespace bb {

struct RecoveryConstants {
  bool enabled = false;
  double engage_rad = 0.4;
  double release_rad = 0.1;
  double decel = 20.0;
  double gain = 1.0;
  double duty_max = 1.0;
  bool predict = false;
  double fall_rad = 1.35;
  int horizon_steps = 40;
  double step_s = 0.02;
  PlanarCoefficients model;
};

/// @throws std::invalid_argument if release_angle_rad is not below engage_angle_rad.
RecoveryConstants make_recovery_constants(const RecoveryParams& p, const PlanarCoefficients& model, double duty_max);

/// The recovery law's balance duty for body angle theta (rad) and rate theta_dot (rad/s).
double recovery_duty(const RecoveryConstants& c, double theta_rad, double theta_dot_radps) noexcept;

/// True if the planar model, run ahead from (theta, theta_dot, phi_dot) under
/// full righting duty at `battery_v`, reaches fall_rad before theta changes
/// sign or its rate turns towards upright and the body then passes upright
/// (see above). Non-finite inputs predict nothing (false): other checks own them.
bool recovery_fall_predicted(const RecoveryConstants& c, double theta_rad, double theta_dot_radps, double phi_dot_radps,
                             double battery_v) noexcept;

}  // namespace bb
