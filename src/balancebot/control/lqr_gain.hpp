#pragma once
/// @file lqr_gain.hpp
/// The LQR the control step runs, computed at start-up from the configuration
/// (never a hard-coded matrix) by one chain of design steps:
///
///   upright_lqr = design_lqr(c2d_zoh(linearize_upright(robot, motors), dt), Q, R)
///
/// the linear model about upright (model/planar_model.hpp), its zero-order hold
/// at control.dt_s (core/linear_system.hpp) and the discrete LQR for
/// J = sum x'Qx + u'Ru (report eq. 26-28, reading note on eq. 27). `balancebot
/// design` (control/design.hpp) reports the same chain.

#include "balancebot/control/control_params.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/robot_params.hpp"

#include <Eigen/Core>

#include <complex>
#include <vector>

namespace bb {

/// The LQR the robot runs: u = -K x + Nbar phi_ref (report eq. 26-29, §II.B.2).
struct LqrDesign {
  Eigen::RowVector4d K = Eigen::RowVector4d::Zero();  ///< dlqr(Ad, Bd, Q, R), state order [theta, theta_dot, phi, phi_dot]
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();        ///< Riccati solution
  double nbar = 0.0;                                  ///< position precompensator (equals K[phi]: phi is a pure integrator)
  std::vector<std::complex<double>> closed_loop_poles;  ///< eig(Ad - Bd K), discrete, descending modulus
  int iterations = 0;
  double relative_residual = 0.0;
};

/// The LQR with weights `lqr` (control.lqr.q, control.lqr.r) on the discrete model `discrete`.
/// @throws DareError with the reason when the Riccati equation has no stabilising solution.
LqrDesign design_lqr(const DiscreteSystem& discrete, const LqrParams& lqr);

/// design_lqr on the zero-order hold at control.dt_s of the model linearised about upright.
/// @throws DareError (a std::runtime_error) with the reason.
LqrDesign upright_lqr(const RobotParams& robot, const MotorPair& motors, const ControlParams& control);

}  // namespace bb
