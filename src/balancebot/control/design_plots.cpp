#include "balancebot/control/design_plots.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace bb {

namespace {

std::vector<std::complex<double>> sorted(std::vector<std::complex<double>> v) {
  std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return v;
}

std::vector<std::complex<double>> roots_of(const Polynomial& p) {
  const Polynomial t = poly_trim(p);
  if (t.size() < 2) return {};
  const Eigen::VectorXcd r = poly_roots(t);
  return sorted(std::vector<std::complex<double>>(r.data(), r.data() + r.size()));
}

std::vector<std::complex<double>> eig(const Eigen::MatrixXd& M) {
  if (M.rows() == 0) return {};
  const Eigen::VectorXcd e = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  return sorted(std::vector<std::complex<double>>(e.data(), e.data() + e.size()));
}

/// c (zI - A)^-1 b at z = e^{j w dt}.
std::complex<double> ss_response(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::RowVectorXd& c, double w, double dt) {
  const std::complex<double> z = std::polar(1.0, w * dt);
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - A.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(b.cast<std::complex<double>>());
  return (c.cast<std::complex<double>>() * x)(0);
}

}  // namespace

std::vector<double> log_grid(double lo, double hi, int n) {
  if (!(lo > 0.0) || !(hi > lo) || !std::isfinite(hi) || n < 2) throw std::invalid_argument("log_grid: needs 0 < lo < hi and n >= 2");
  std::vector<double> w(static_cast<std::size_t>(n));
  const double r = std::log(hi / lo);
  for (int i = 0; i < n; ++i) w[static_cast<std::size_t>(i)] = lo * std::exp(r * i / (n - 1));
  w.back() = hi;
  return w;
}

std::vector<std::vector<std::complex<double>>> root_locus(const DiscreteTf& loop, const std::vector<double>& gains) {
  if (loop.den.empty() || loop.den[0] == 0.0) throw std::invalid_argument("root_locus: the denominator's leading coefficient is zero");
  if (loop.num.size() > loop.den.size()) throw std::invalid_argument("root_locus: improper loop (deg num > deg den)");
  std::vector<std::vector<std::complex<double>>> out;
  out.reserve(gains.size());
  for (double k : gains) {
    if (!std::isfinite(k) || k < 0.0) throw std::invalid_argument("root_locus: gains must be finite and >= 0");
    out.push_back(roots_of(poly_add(loop.den, poly_scale(loop.num, k))));
  }
  return out;
}

DesignPlots design_plots(const ControllerConfig& config, const DesignResult& d) {
  DesignPlots p;
  p.dt_s = d.dt_s;
  const double nyquist = std::numbers::pi / d.dt_s;
  p.omega_radps = log_grid(1e-2, nyquist, 400);

  // Inner loop L = -D1 G1d (cascade.hpp's sign convention).
  const DiscreteTf g1d = theta_per_duty_tf(d.discrete);
  DiscreteTf inner = series(d.pid.d1, g1d);
  inner.num = poly_scale(inner.num, -1.0);
  auto inner_w = [&](double w) { return frequency_response(inner, w); };
  p.loops.push_back({"pid_inner", "PID inner loop −D1·G1 (body angle)", bode(inner_w, p.omega_radps), d.pid.inner});

  // Outer loop L = D2 P with P = phi / theta_ref of the plant and the inner loop closed.
  const DiscreteTf none{{0.0}, {1.0}, d.dt_s};
  const CascadeClosedLoop in_cl = cascade_closed_loop(d.discrete, d.pid.d1, none);
  Eigen::RowVectorXd c_phi = Eigen::RowVectorXd::Zero(in_cl.A.rows());
  c_phi(kPhi) = 1.0;
  auto outer_w = [&](double w) { return frequency_response(d.pid.d2, w) * ss_response(in_cl.A, in_cl.b_theta, c_phi, w, d.dt_s); };
  p.loops.push_back({"pid_outer", "PID outer loop D2·P (wheel angle)", bode(outer_w, p.omega_radps),
                     loop_margins(outer_w, d.dt_s)});

  // LQR: L = K (zI - Ad)^-1 Bd.
  const Eigen::RowVectorXd K = d.lqr.K;
  const Eigen::VectorXd Bd = d.discrete.Bd.col(0);
  auto lqr_w = [&](double w) { return ss_response(d.discrete.Ad, Bd, K, w, d.dt_s); };
  p.loops.push_back({"lqr", "LQR loop K·(zI − Ad)⁻¹·Bd", bode(lqr_w, p.omega_radps), loop_margins(lqr_w, d.dt_s)});

  // Pole-zero map.
  p.plant_poles = eig(d.discrete.Ad);
  p.inner_open_poles = roots_of(inner.den);
  p.inner_open_zeros = roots_of(inner.num);
  {
    // [theta, theta_dot, phi_dot] and D1's states, closed with u = c1 x1 + d1 theta.
    const int keep[3] = {kTheta, kThetaDot, kPhiDot};
    Eigen::Matrix3d A3;
    Eigen::Vector3d B3;
    for (int i = 0; i < 3; ++i) {
      B3(i) = d.discrete.Bd(keep[i], 0);
      for (int j = 0; j < 3; ++j) A3(i, j) = d.discrete.Ad(keep[i], keep[j]);
    }
    const DiscreteSs s1 = realise(d.pid.d1);
    const Eigen::Index n1 = s1.F.rows();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 + n1, 3 + n1);
    Eigen::RowVector3d e_th(1.0, 0.0, 0.0);
    A.topLeftCorner(3, 3) = A3 + B3 * s1.d * e_th;
    A.topRightCorner(3, n1) = B3 * s1.c;
    A.bottomLeftCorner(n1, 3) = s1.g * e_th;
    A.bottomRightCorner(n1, n1) = s1.F;
    p.inner_closed_poles = eig(A);
  }
  p.pid_closed_poles = d.pid.closed_loop_poles;
  p.lqr_closed_poles = d.lqr.closed_loop_poles;

  // Root locus of the inner loop gain: k = 0, 1e-3 .. 5 (log), and exactly 1.
  p.locus_gains.push_back(0.0);
  for (double k : log_grid(1e-3, 5.0, 240)) p.locus_gains.push_back(k);
  p.locus_gains.push_back(1.0);
  std::sort(p.locus_gains.begin(), p.locus_gains.end());
  p.locus_design_index = static_cast<std::size_t>(std::find(p.locus_gains.begin(), p.locus_gains.end(), 1.0) - p.locus_gains.begin());
  p.locus_poles = root_locus(inner, p.locus_gains);

  p.pid_step = linear_step_response(config, ControllerKind::pid, StepTarget::phi, p.step_reference_rad, 5.0);
  p.lqr_step = linear_step_response(config, ControllerKind::lqr, StepTarget::phi, p.step_reference_rad, 5.0);
  return p;
}

}  // namespace bb
