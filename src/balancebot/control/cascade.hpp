#pragma once
/// @file cascade.hpp
/// Closed-loop analysis on the discrete model: the LQR precompensator N-bar (report
/// §II.B.2) and the PID cascade of report Fig. 1 / Table I (eq. 17-21).
///
/// Sign conventions (docs/architecture.md: positive duty drives forward; theta + leaning forward):
///  - inner loop D1: u = D1(z) (theta - theta_ref). Leaning forward (theta > 0) needs
///    forward duty, and G1 = theta/u has negative gain (forward duty pitches the body back),
///    so this is negative feedback.
///  - outer loop D2: theta_ref = D2(z) (phi_ref - phi) + theta_offset. A positive body-angle
///    reference accelerates the robot forward (G2 = phi/theta has positive DC gain).
///  - inner-loop margins are those of L(z) = -D1(z) G1d(z), the loop broken at the duty in
///    the standard negative-feedback form 1 + L(z) = 0 (G1d = theta/u of the ZOH model).

#include "balancebot/core/discrete_tf.hpp"
#include "balancebot/core/linear_system.hpp"

#include <Eigen/Core>

#include <complex>
#include <optional>
#include <vector>

namespace bb {

/// N-bar for u = -K x + Nbar r so that phi -> r in steady state:
/// Nbar = 1 / (e_phi' (I - (Ad - Bd K))^-1 Bd). Ad 4x4, Bd 4x1, K 1x4.
/// @throws std::runtime_error if the closed loop is singular at z = 1 or its DC gain to phi is zero.
double position_precompensator(const Eigen::MatrixXd& Ad, const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& K);

/// State-space realisation x+ = F x + g e, y = c x + d e of a proper DiscreteTf
/// (controllable canonical form). @throws std::invalid_argument if improper or den[0] == 0.
struct DiscreteSs {
  Eigen::MatrixXd F;
  Eigen::VectorXd g;
  Eigen::RowVectorXd c;
  double d = 0.0;
};
DiscreteSs realise(const DiscreteTf& h);

/// The closed loop of the plant (Ad, Bd) with D1 and D2 (signs above):
/// X+ = A X + b_phi phi_ref + b_theta theta_offset, X = [plant x (4); D1 states; D2 states];
/// u = c_u X + du_phi phi_ref + du_theta theta_offset.
struct CascadeClosedLoop {
  Eigen::MatrixXd A;
  Eigen::VectorXd b_phi, b_theta;
  Eigen::RowVectorXd c_u;
  double du_phi = 0.0, du_theta = 0.0;
};
CascadeClosedLoop cascade_closed_loop(const DiscreteSystem& plant, const DiscreteTf& d1, const DiscreteTf& d2);

/// Gain and phase margins of a discrete loop from a frequency sweep of L(e^{j w dt}) over
/// w in [1e-3, pi/dt] rad/s (4000 log-spaced points), crossings refined by bisection to 1e-10 relative.
/// Following MATLAB `margin`, the reported margins are those closest to instability:
/// the gain margin with the smallest |20 log10 GM| and the phase margin with the smallest |PM|.
struct LoopMargins {
  std::optional<double> gain_margin_abs;        ///< 1/|L| where L crosses the negative real axis
  std::optional<double> gain_margin_db;         ///< 20 log10 of it (negative: the loop tolerates only a gain decrease)
  std::optional<double> phase_crossover_radps;  ///< where that happens
  std::optional<double> phase_margin_deg;       ///< 180 + arg L at |L| = 1, in (-180, 180]
  std::optional<double> gain_crossover_radps;   ///< where |L| = 1
};
/// `loop(w)` returns L(e^{j w dt}).
template <class F>
LoopMargins loop_margins(F&& loop, double dt_s);

/// G1d(e^{j w dt}) = e_theta' (zI - Ad)^-1 Bd for the ZOH model.
std::complex<double> theta_per_duty_response(const DiscreteSystem& plant, double omega_radps);

/// G1d(z) = theta/u of the ZOH model as polynomials in z, from the subsystem without phi (phi is
/// unobservable from theta, so its pole at z = 1 is not part of G1d; like G1 in continuous time).
DiscreteTf theta_per_duty_tf(const DiscreteSystem& plant);

/// Margins of the inner loop L(z) = -D1(z) G1d(z) (G1d from theta_per_duty_tf).
LoopMargins inner_loop_margins(const DiscreteSystem& plant, const DiscreteTf& d1);

/// Eigenvalues of a square matrix, sorted by modulus, descending.
std::vector<std::complex<double>> eigenvalues_by_modulus(const Eigen::MatrixXd& M);

}  // namespace bb

#include "balancebot/control/cascade_impl.hpp"
