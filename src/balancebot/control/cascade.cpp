#include "balancebot/control/cascade.hpp"

#include "balancebot/model/planar_model.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bb {

double position_precompensator(const Eigen::MatrixXd& Ad, const Eigen::MatrixXd& Bd, const Eigen::MatrixXd& K) {
  const Eigen::Index n = Ad.rows();
  if (n != 4 || Ad.cols() != 4 || Bd.rows() != 4 || Bd.cols() != 1 || K.rows() != 1 || K.cols() != 4)
    throw std::invalid_argument("position_precompensator: expects Ad 4x4, Bd 4x1, K 1x4");
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(n, n) - (Ad - Bd * K);
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(M);
  if (!lu.isInvertible()) throw std::runtime_error("position_precompensator: the closed loop has a pole at z = 1");
  const double dc = lu.solve(Bd)(kPhi, 0);
  if (!std::isfinite(dc) || std::abs(dc) < 1e-12) throw std::runtime_error("position_precompensator: the closed loop has no DC gain to phi");
  return 1.0 / dc;
}

DiscreteSs realise(const DiscreteTf& h) {
  if (h.den.empty() || h.den[0] == 0.0) throw std::invalid_argument("realise: leading denominator coefficient is zero");
  if (h.num.size() > h.den.size()) throw std::invalid_argument("realise: improper transfer function");
  const std::size_t n = h.den.size() - 1;
  const double a0 = h.den[0];
  Polynomial num(h.den.size(), 0.0);
  std::copy(h.num.begin(), h.num.end(), num.begin() + static_cast<std::ptrdiff_t>(h.den.size() - h.num.size()));
  DiscreteSs s;
  s.d = num[0] / a0;
  const auto ni = static_cast<Eigen::Index>(n);
  s.F = Eigen::MatrixXd::Zero(ni, ni);
  s.g = Eigen::VectorXd::Zero(ni);
  s.c = Eigen::RowVectorXd::Zero(ni);
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    s.F(0, ii) = -h.den[i + 1] / a0;
    s.c(ii) = num[i + 1] / a0 - s.d * h.den[i + 1] / a0;
    if (i + 1 < n) s.F(ii + 1, ii) = 1.0;
  }
  if (n > 0) s.g(0) = 1.0;
  return s;
}

CascadeClosedLoop cascade_closed_loop(const DiscreteSystem& plant, const DiscreteTf& d1, const DiscreteTf& d2) {
  const DiscreteSs s1 = realise(d1), s2 = realise(d2);
  const Eigen::Index n = plant.Ad.rows(), n1 = s1.F.rows(), n2 = s2.F.rows(), N = n + n1 + n2;
  if (n != 4 || plant.Bd.rows() != 4 || plant.Bd.cols() != 1) throw std::invalid_argument("cascade_closed_loop: expects the 4-state, 1-input model");
  Eigen::RowVectorXd c_theta = Eigen::RowVectorXd::Zero(n), c_phi = Eigen::RowVectorXd::Zero(n);
  c_theta(kTheta) = 1.0;
  c_phi(kPhi) = 1.0;
  // theta_ref = c2 x2 + d2 (phi_ref - phi) + offset
  // e1 = theta - theta_ref = (c_theta + d2 c_phi) x - c2 x2 - d2 phi_ref - offset
  Eigen::RowVectorXd e1_x = Eigen::RowVectorXd::Zero(N);  // e1 as a row on X
  e1_x.head(n) = c_theta + s2.d * c_phi;
  e1_x.tail(n2) = -s2.c;
  const double e1_phi = -s2.d, e1_off = -1.0;
  // u = c1 x1 + d1 e1
  CascadeClosedLoop cl;
  cl.c_u = s1.d * e1_x;
  cl.c_u.segment(n, n1) += s1.c;
  cl.du_phi = s1.d * e1_phi;
  cl.du_theta = s1.d * e1_off;
  cl.A = Eigen::MatrixXd::Zero(N, N);
  cl.b_phi = Eigen::VectorXd::Zero(N);
  cl.b_theta = Eigen::VectorXd::Zero(N);
  // plant: x+ = Ad x + Bd u
  cl.A.topLeftCorner(n, n) = plant.Ad;
  cl.A.topRows(n) += plant.Bd.col(0) * cl.c_u;
  cl.b_phi.head(n) = plant.Bd.col(0) * cl.du_phi;
  cl.b_theta.head(n) = plant.Bd.col(0) * cl.du_theta;
  // D1: x1+ = F1 x1 + g1 e1
  cl.A.block(n, n, n1, n1) += s1.F;
  cl.A.middleRows(n, n1) += s1.g * e1_x;
  cl.b_phi.segment(n, n1) = s1.g * e1_phi;
  cl.b_theta.segment(n, n1) = s1.g * e1_off;
  // D2: x2+ = F2 x2 + g2 (phi_ref - phi)
  cl.A.block(n + n1, n + n1, n2, n2) = s2.F;
  cl.A.block(n + n1, 0, n2, n) = -s2.g * c_phi;
  cl.b_phi.tail(n2) = s2.g;
  return cl;
}

std::complex<double> theta_per_duty_response(const DiscreteSystem& plant, double omega_radps) {
  const Eigen::Index n = plant.Ad.rows();
  const std::complex<double> z = std::polar(1.0, omega_radps * plant.dt);
  const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(n, n) - plant.Ad.cast<std::complex<double>>();
  const Eigen::VectorXcd x = M.partialPivLu().solve(plant.Bd.col(0).cast<std::complex<double>>());
  return x(kTheta);
}

LoopMargins inner_loop_margins(const DiscreteSystem& plant, const DiscreteTf& d1) {
  return loop_margins([&](double w) { return -frequency_response(d1, w) * theta_per_duty_response(plant, w); }, plant.dt);
}

std::vector<std::complex<double>> eigenvalues_by_modulus(const Eigen::MatrixXd& M) {
  const Eigen::VectorXcd e = Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues();
  std::vector<std::complex<double>> v(e.data(), e.data() + e.size());
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    if (std::abs(a) != std::abs(b)) return std::abs(a) > std::abs(b);
    return a.imag() > b.imag();
  });
  return v;
}

}  // namespace bb
