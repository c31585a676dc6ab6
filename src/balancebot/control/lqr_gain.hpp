#pragma once
/// @file lqr_gain.hpp
/// The LQR gain the control step runs, computed at start-up from the
/// configuration (never a hard-coded matrix): the linear model about upright
/// (model/planar_model.hpp), its zero-order hold at control.dt_s, and the
/// discrete LQR for J = sum x'Qx + u'Ru (report eq. 26-28, reading note on eq. 27).

#include <Eigen/Core>

namespace bb {

struct Config;

struct LqrGain {
  Eigen::RowVector4d k = Eigen::RowVector4d::Zero();  ///< u = -K x, state [theta, theta_dot, phi, phi_dot]
  double nbar = 0.0;  ///< precompensator for a wheel-angle reference r (rad): u = -K x + nbar r (= K_phi)
};

/// @throws DareError (a std::runtime_error) if the Riccati equation has no stabilising solution, with the reason.
LqrGain lqr_gain(const Config& config);

}  // namespace bb
