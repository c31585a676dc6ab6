#include "balancebot/core/linear_system.hpp"

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bb {

DiscreteSystem c2d_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt) {
  if (A.rows() != A.cols()) throw std::invalid_argument("c2d_zoh: A must be square");
  if (B.rows() != A.rows()) throw std::invalid_argument("c2d_zoh: B must have as many rows as A");
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("c2d_zoh: dt must be finite and > 0");
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * dt;
  M.topRightCorner(n, m) = B * dt;
  const Eigen::MatrixXd E = M.exp();
  return {E.topLeftCorner(n, n), E.topRightCorner(n, m), dt};
}

Polynomial poly_multiply(const Polynomial& p, const Polynomial& q) {
  if (p.empty() || q.empty()) return {};
  Polynomial r(p.size() + q.size() - 1, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = 0; j < q.size(); ++j) r[i + j] += p[i] * q[j];
  return r;
}

Polynomial poly_add(const Polynomial& p, const Polynomial& q) {
  const std::size_t n = std::max(p.size(), q.size());
  Polynomial r(n, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) r[n - p.size() + i] += p[i];
  for (std::size_t i = 0; i < q.size(); ++i) r[n - q.size() + i] += q[i];
  return r;
}

Polynomial poly_scale(const Polynomial& p, double k) {
  Polynomial r = p;
  for (double& c : r) c *= k;
  return r;
}

std::complex<double> poly_eval(const Polynomial& p, std::complex<double> s) {
  std::complex<double> acc = 0.0;
  for (double c : p) acc = acc * s + c;
  return acc;
}

Polynomial poly_from_roots(const Eigen::VectorXcd& roots) {
  std::vector<std::complex<double>> c{1.0};
  for (Eigen::Index k = 0; k < roots.size(); ++k) {
    std::vector<std::complex<double>> next(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= c[i] * roots[k];
    }
    c = std::move(next);
  }
  Polynomial r(c.size());
  std::transform(c.begin(), c.end(), r.begin(), [](std::complex<double> z) { return z.real(); });
  return r;
}

Polynomial characteristic_polynomial(const Eigen::MatrixXd& A) {
  if (A.rows() == 0) return {1.0};
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return poly_from_roots(es.eigenvalues());
}

Polynomial poly_trim(const Polynomial& p, double rel_tol) {
  double mx = 0.0;
  for (double c : p) mx = std::max(mx, std::abs(c));
  std::size_t first = 0;
  while (first + 1 < p.size() && std::abs(p[first]) <= rel_tol * mx) ++first;
  return Polynomial(p.begin() + static_cast<std::ptrdiff_t>(first), p.end());
}

Eigen::VectorXcd poly_roots(const Polynomial& p_in) {
  const Polynomial p = poly_trim(p_in);
  const Eigen::Index n = static_cast<Eigen::Index>(p.size()) - 1;
  if (n <= 0) return Eigen::VectorXcd(0);
  Eigen::MatrixXd comp = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) comp(0, j) = -p[static_cast<std::size_t>(j + 1)] / p[0];
  for (Eigen::Index i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
  Eigen::EigenSolver<Eigen::MatrixXd> es(comp, false);
  return es.eigenvalues();
}

TransferFunction cancel_origin_and_normalise(TransferFunction tf, double rel_tol) {
  auto scale = [](const Polynomial& p) {
    double mx = 0.0;
    for (double c : p) mx = std::max(mx, std::abs(c));
    return mx;
  };
  tf.num = poly_trim(tf.num);
  tf.den = poly_trim(tf.den);
  while (tf.num.size() > 1 && tf.den.size() > 1 && std::abs(tf.num.back()) <= rel_tol * scale(tf.num) &&
         std::abs(tf.den.back()) <= rel_tol * scale(tf.den)) {
    tf.num.pop_back();
    tf.den.pop_back();
  }
  const double lead = tf.den.front();
  tf.num = poly_scale(tf.num, 1.0 / lead);
  tf.den = poly_scale(tf.den, 1.0 / lead);
  return tf;
}

TransferFunction ss_to_tf(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C) {
  const Polynomial den = characteristic_polynomial(A);
  const Polynomial closed = characteristic_polynomial(A - B * C);
  TransferFunction tf{poly_add(closed, poly_scale(den, -1.0)), den};
  // The subtraction cancels the leading s^n exactly; anything below round-off is zero.
  double mx = 0.0;
  for (double c : den) mx = std::max(mx, std::abs(c));
  for (double& c : tf.num)
    if (std::abs(c) < 1e-11 * mx) c = 0.0;
  return cancel_origin_and_normalise(tf);
}

std::complex<double> tf_eval(const TransferFunction& tf, std::complex<double> s) {
  return poly_eval(tf.num, s) / poly_eval(tf.den, s);
}

}  // namespace bb
