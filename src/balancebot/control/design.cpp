#include "balancebot/control/design.hpp"

#include "balancebot/model/transfer_functions.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>

namespace bb {

namespace {
std::vector<std::complex<double>> sorted_eigenvalues(const Eigen::MatrixXd& M) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(M, false);
  std::vector<std::complex<double>> v(es.eigenvalues().begin(), es.eigenvalues().end());
  std::sort(v.begin(), v.end(), [](auto a, auto b) { return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag(); });
  return v;
}
}  // namespace

DesignResult design(const Config& config) {
  DesignResult r;
  r.dt_s = config.control.dt_s;
  r.continuous = linearize_upright(config);
  r.discrete = c2d_zoh(r.continuous.A, r.continuous.B, r.dt_s);
  r.open_loop_poles = sorted_eigenvalues(r.continuous.A);
  r.g1 = g1_theta_per_duty(r.continuous);
  r.g2 = g2_phi_per_theta(planar_coefficients(config));
  return r;
}

}  // namespace bb
