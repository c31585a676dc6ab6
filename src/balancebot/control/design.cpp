#include "balancebot/control/design.hpp"

#include "balancebot/model/transfer_functions.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bb {

namespace {
std::vector<std::complex<double>> sorted_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  std::vector<std::complex<double>> v(es.eigenvalues().begin(), es.eigenvalues().end());
  std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return v;
}
}  // namespace

DesignResult design(const ControllerConfig& config) {
  DesignResult r;
  r.dt_s = config.control.dt_s;
  r.continuous = linearize_upright(config.robot, config.motors);
  r.discrete = c2d_zoh(r.continuous.A, r.continuous.B, r.dt_s);
  r.open_loop_poles = sorted_eigenvalues(r.continuous.A);
  r.g1 = g1_theta_per_duty(r.continuous);
  r.g2 = g2_phi_per_theta(planar_coefficients(config.robot, config.motors));

  r.lqr = design_lqr(r.discrete, config.control.lqr);

  const PidParams& g = config.control.pid;
  r.pid.gains = g;
  r.pid.d1 = pid_discrete_tf(g.theta, r.dt_s);
  r.pid.d2 = pid_discrete_tf(g.phi, r.dt_s);
  r.pid.d3 = pid_discrete_tf(g.heading, r.dt_s);
  const CascadeClosedLoop cl = cascade_closed_loop(r.discrete, r.pid.d1, r.pid.d2);
  r.pid.closed_loop_poles = eigenvalues_by_modulus(cl.A);
  r.pid.stable = std::all_of(r.pid.closed_loop_poles.begin(), r.pid.closed_loop_poles.end(), [](auto z) { return std::abs(z) < 1.0; });
  r.pid.inner = inner_loop_margins(r.discrete, r.pid.d1);
  return r;
}

std::vector<LinearStepSample> linear_step_response(const ControllerConfig& config, ControllerKind controller, StepTarget target, double amplitude,
                                                   double duration_s) {
  if (!std::isfinite(duration_s) || !(duration_s > 0.0)) throw std::invalid_argument("linear_step_response: duration must be finite and > 0");
  if (!std::isfinite(amplitude)) throw std::invalid_argument("linear_step_response: amplitude must be finite");
  const DesignResult d = design(config);
  const double dt = d.dt_s;
  const auto steps = static_cast<long>(std::floor(duration_s / dt + 1e-9));
  std::vector<LinearStepSample> out;
  out.reserve(static_cast<std::size_t>(steps + 1));
  // Closed loop X+ = A X + b r, u = c X + du r; the first 4 states are the plant's.
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
  double du = 0.0;
  if (controller == ControllerKind::pid) {
    const CascadeClosedLoop cl = cascade_closed_loop(d.discrete, d.pid.d1, d.pid.d2);
    A = cl.A;
    c = cl.c_u;
    b = target == StepTarget::phi ? cl.b_phi : cl.b_theta;
    du = target == StepTarget::phi ? cl.du_phi : cl.du_theta;
  } else {
    c = -d.lqr.K;
    A = d.discrete.Ad + d.discrete.Bd * c;
    du = target == StepTarget::phi ? d.lqr.nbar : d.lqr.K(kTheta);
    b = d.discrete.Bd.col(0) * du;
  }
  Eigen::VectorXd X = Eigen::VectorXd::Zero(A.rows());
  for (long k = 0; k <= steps; ++k) {
    LinearStepSample s;
    s.t_s = static_cast<double>(k) * dt;
    s.theta_rad = X(kTheta);
    s.theta_dot_radps = X(kThetaDot);
    s.phi_rad = X(kPhi);
    s.phi_dot_radps = X(kPhiDot);
    s.u = c.dot(X) + du * amplitude;
    s.reference = amplitude;
    out.push_back(s);
    X = A * X + b * amplitude;
  }
  return out;
}

}  // namespace bb
