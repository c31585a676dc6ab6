#include "balancebot/control/design.hpp"

#include "balancebot/model/transfer_functions.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace bb {

namespace {
std::vector<std::complex<double>> sorted_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  std::vector<std::complex<double>> v(es.eigenvalues().begin(), es.eigenvalues().end());
  std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return v;
}

/// The response's sample at tick k: the state x then, the input u and the reference r.
template <class State>
LinearStepSample step_sample(std::size_t k, double dt, const State& x, double u, double r) {
  LinearStepSample s;
  s.t_s = static_cast<double>(k) * dt;
  s.theta_rad = x(kTheta);
  s.theta_dot_radps = x(kThetaDot);
  s.phi_rad = x(kPhi);
  s.phi_dot_radps = x(kPhiDot);
  s.u = u;
  s.reference = r;
  return s;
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
  r.pid.closed_loop_size = cl.A.size() > 0 ? cl.A.cwiseAbs().maxCoeff() : 0.0;
  r.pid.resolvable = std::isfinite(r.pid.closed_loop_size) && r.pid.closed_loop_size <= kResolvableClosedLoop &&
                     std::all_of(r.pid.closed_loop_poles.begin(), r.pid.closed_loop_poles.end(),
                                 [](auto z) { return std::isfinite(z.real()) && std::isfinite(z.imag()); });
  r.pid.stable = r.pid.resolvable &&
                 std::all_of(r.pid.closed_loop_poles.begin(), r.pid.closed_loop_poles.end(), [](auto z) { return std::abs(z) < 1.0; });
  r.pid.inner = inner_loop_margins(r.discrete, r.pid.d1);
  return r;
}

std::vector<DampRow> damp(const std::vector<std::complex<double>>& poles, double dt_s) {
  if (!std::isfinite(dt_s) || !(dt_s > 0.0)) throw std::invalid_argument("damp: the sample period must be finite and > 0");
  std::vector<DampRow> rows;
  for (const std::complex<double>& z : poles) {
    DampRow r;
    r.pole = z;
    r.magnitude = std::abs(z);
    if (r.magnitude == 0.0) {
      r.natural_frequency_radps = std::numeric_limits<double>::infinity();
      r.damping = 1.0;
      r.time_constant_s = 0.0;
    } else {
      const std::complex<double> sp = std::log(z) / dt_s;
      r.natural_frequency_radps = std::abs(sp);
      r.damping = r.natural_frequency_radps > 0.0 ? -sp.real() / r.natural_frequency_radps : -1.0;
      r.time_constant_s = sp.real() != 0.0 ? -1.0 / sp.real() : std::numeric_limits<double>::infinity();
    }
    rows.push_back(r);
  }
  std::stable_sort(rows.begin(), rows.end(), [](const DampRow& a, const DampRow& b) {
    if (a.natural_frequency_radps != b.natural_frequency_radps) return a.natural_frequency_radps < b.natural_frequency_radps;
    return a.pole.imag() < b.pole.imag();
  });
  return rows;
}

std::vector<LinearStepSample> linear_step_response(const ControllerConfig& config, ControllerKind controller, StepTarget target, double amplitude,
                                                   double duration_s) {
  if (!std::isfinite(duration_s) || !(duration_s > 0.0)) throw std::invalid_argument("linear_step_response: duration must be finite and > 0");
  if (!std::isfinite(amplitude)) throw std::invalid_argument("linear_step_response: amplitude must be finite");
  const double dt = config.control.dt_s;
  const auto steps = static_cast<long>(std::floor(duration_s / dt + 1e-9));
  return linear_response(config, controller, target, std::vector<double>(static_cast<std::size_t>(steps + 1), amplitude));
}

std::vector<LinearStepSample> linear_response(const ControllerConfig& config, ControllerKind controller, StepTarget target,
                                              const std::vector<double>& reference, const LinearResponseOptions& options) {
  const bool position_loop = options.position_loop;
  if (reference.empty()) throw std::invalid_argument("linear_response: no reference samples");
  for (double r : reference)
    if (!std::isfinite(r)) throw std::invalid_argument("linear_response: the reference must be finite");
  if (!position_loop && target == StepTarget::phi)
    throw std::invalid_argument("linear_response: a wheel-position reference needs the position loop");
  const DesignResult d = design(config);
  const double dt = d.dt_s;
  std::vector<LinearStepSample> out;
  out.reserve(reference.size());
  // Closed loop X+ = A X + b r, u = c X + du r; the first 4 states are the plant's.
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::RowVectorXd c;
  double du = 0.0;
  if (controller == ControllerKind::pid) {
    // Without the position loop D2 is 0 (no states, no lean), as control_step's LinearRef::none.
    const DiscreteTf no_d2{{0.0}, {1.0}, dt};
    const CascadeClosedLoop cl = cascade_closed_loop(d.discrete, d.pid.d1, position_loop ? d.pid.d2 : no_d2);
    A = cl.A;
    c = cl.c_u;
    b = target == StepTarget::phi ? cl.b_phi : cl.b_theta;
    du = target == StepTarget::phi ? cl.du_phi : cl.du_theta;
  } else {
    Eigen::RowVectorXd K = d.lqr.K;
    if (!position_loop) K(kPhi) = K(kPhiDot) = 0.0;
    c = -K;
    A = d.discrete.Ad + d.discrete.Bd * c;
    du = target == StepTarget::phi ? d.lqr.nbar : d.lqr.K(kTheta);
    b = d.discrete.Bd.col(0) * du;
  }
  if (controller == ControllerKind::lqr && options.rate_filters) {
    // The control step's LQR on the estimator's rates: u = -K [theta - r_theta, lp(theta_dot),
    // phi - r_phi, lp((phi - phi_prev) / dt)], each lp y_k = a y_{k-1} + (1 - a) x_k with
    // a = exp(-dt 2 pi f_c) (core/filters.hpp first_order_lowpass_cutoff).
    const double a1 = std::exp(-dt * 2.0 * std::numbers::pi * config.estimation.theta_dot_cutoff_hz);
    const double a2 = std::exp(-dt * 2.0 * std::numbers::pi * config.estimation.phi_dot_cutoff_hz);
    Eigen::RowVectorXd K = d.lqr.K;
    if (!position_loop) K(kPhi) = K(kPhiDot) = 0.0;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    double td = 0.0, pd = 0.0, phi_prev = 0.0;
    for (std::size_t k = 0; k < reference.size(); ++k) {
      const double r = reference[k];
      td = a1 * td + (1.0 - a1) * x(kThetaDot);
      pd = a2 * pd + (1.0 - a2) * (x(kPhi) - phi_prev) / dt;
      phi_prev = x(kPhi);
      const double r_theta = target == StepTarget::theta ? r : 0.0, r_phi = target == StepTarget::phi ? r : 0.0;
      const double u = -(K(kTheta) * (x(kTheta) - r_theta) + K(kThetaDot) * td + K(kPhi) * (x(kPhi) - r_phi) + K(kPhiDot) * pd);
      out.push_back(step_sample(k, dt, x, u, r));
      x = d.discrete.Ad * x + d.discrete.Bd * u;
    }
    return out;
  }
  Eigen::VectorXd X = Eigen::VectorXd::Zero(A.rows());
  for (std::size_t k = 0; k < reference.size(); ++k) {
    const double r = reference[k];
    out.push_back(step_sample(k, dt, X, c.dot(X) + du * r, r));
    X = A * X + b * r;
  }
  return out;
}

}  // namespace bb
