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
///   a phi_dd + (c cos(theta) - e) theta_dd - c sin(theta) theta_d^2 =  tau
///   (c cos(theta) - e) phi_dd + d theta_dd - m_b g L sin(theta)      = -tau
///   tau = sum over motors ( tau_s u V / V_nom - (tau_s / omega_NL) (phi_d - theta_d) )
///
/// with a = I_w + (m_w + m_b) r^2, c = m_b r L, e = kappa J_rot,
/// d = I_b + m_b L^2 + kappa^2 J_rot: I_w the sum of both motors' wheel-shaft
/// (bench) inertia, J_rot the part of it in the rotors (motors.*.inertia_kgm2
/// less the wheels' own robot.wheel_inertia_kgm2), which turns with the motor
/// relative to the body, kappa = 1 - 1/G (docs/model.md). The kinetic energy is
/// 1/2 a phi_d^2 + (c cos(theta) - e) phi_d theta_d + 1/2 d theta_d^2.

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
  double e = 0.0;           ///< kappa J_rot: the rotors' pitch-wheel coupling  [kg m^2]
  double d = 0.0;           ///< I_b + m_b L^2 + kappa^2 J_rot     [kg m^2]
  double mgl = 0.0;         ///< m_b g L                           [N m]
  double torque_gain = 0.0; ///< sum tau_s / V_nom: torque per (duty x volt)   [N m/V]
  double damping = 0.0;     ///< sum tau_s / omega_NL: back-EMF + friction     [N m s/rad]
};

/// Coefficients of the planar model (left and right motors summed).
PlanarCoefficients planar_coefficients(const RobotParams& robot, const MotorPair& motors);

/// The coefficients at upright with the rotors' coupling folded in: c - e for c
/// and e = 0 (the mass matrix at theta = 0 is [[a, c - e], [c - e, d]]).
PlanarCoefficients upright_coefficients(const PlanarCoefficients& k);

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
