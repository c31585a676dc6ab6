#pragma once
/// @file planar_model.hpp
/// The planar (pitch + wheel) model of the balancing robot, from the reading notes
/// on the seed report (the standard planar model, written out below), which replace the
/// report's garbled eq. 15 and 19.
///
/// State x = [theta, theta_dot, phi, phi_dot] (docs/architecture.md): theta body pitch from
/// vertical (rad, + leaning forward), phi wheel angle in the world frame (rad,
/// + rolling forward, x = r phi). Input u = duty on both motors, in [-1, 1].
///
///   a phi_dd + c cos(theta) theta_dd - c sin(theta) theta_d^2 =  tau
///   c cos(theta) phi_dd + d theta_dd - m_b g L sin(theta)      = -tau
///   tau = sum over motors ( tau_s u V / V_nom - (tau_s / omega_NL) (phi_d - theta_d) )
///
/// with a = I_w + (m_w + m_b) r^2, c = m_b r L, d = I_b + m_b L^2 and I_w the sum
/// of both motors' wheel-shaft inertia.

#include "balancebot/model/robot_params.hpp"

#include <Eigen/Core>

namespace bb {

using State4 = Eigen::Vector4d;

/// Indices into State4.
enum StateIndex : int { kTheta = 0, kThetaDot = 1, kPhi = 2, kPhiDot = 3 };

/// Lumped coefficients of the planar model, derived from the robot and its motors.
struct PlanarCoefficients {
  double a = 0.0;           ///< I_w + (m_w + m_b) r^2            [kg m^2]
  double c = 0.0;           ///< m_b r L                           [kg m^2]
  double d = 0.0;           ///< I_b + m_b L^2                     [kg m^2]
  double mgl = 0.0;         ///< m_b g L                           [N m]
  double torque_gain = 0.0; ///< sum tau_s / V_nom: torque per (duty x volt)   [N m/V]
  double damping = 0.0;     ///< sum tau_s / omega_NL: back-EMF + friction     [N m s/rad]
};

/// Coefficients of the planar model (left and right motors summed).
PlanarCoefficients planar_coefficients(const RobotParams& robot, const MotorPair& motors);

/// Wheel torque (both motors, N m) for duty u at battery voltage `battery_v`
/// and relative wheel speed phi_dot - theta_dot.
double planar_motor_torque(const PlanarCoefficients& k, double u, double battery_v, double relative_speed_radps);

/// Nonlinear dynamics x_dot = f(x, u) at battery voltage `battery_v`.
State4 planar_dynamics(const PlanarCoefficients& k, const State4& x, double u, double battery_v);

/// Continuous-time linear model about upright (x = 0, u = 0).
struct LinearModel {
  Eigen::Matrix4d A;  ///< 4 x 4, state order [theta, theta_dot, phi, phi_dot]
  Eigen::Vector4d B;  ///< 4 x 1, input duty u
};

/// Analytic linearisation of planar_dynamics about upright at `battery_v`
/// (default: the motors' nominal voltage, so tau = sum tau_s u - damping (phi_d - theta_d)).
LinearModel linearize_upright(const RobotParams& robot, const MotorPair& motors);
LinearModel linearize_upright(const PlanarCoefficients& k, double battery_v);

/// Nominal voltage of the motors (mean of left and right).
double nominal_voltage(const MotorPair& motors);

}  // namespace bb
