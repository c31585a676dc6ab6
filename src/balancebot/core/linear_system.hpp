#pragma once
/// @file linear_system.hpp
/// Linear time-invariant helpers: zero-order-hold discretisation and SISO
/// transfer functions as polynomials (descending powers, MATLAB order).

#include <Eigen/Core>

#include <complex>
#include <vector>

namespace bb {

/// x[k+1] = Ad x[k] + Bd u[k], sampled with period dt.
struct DiscreteSystem {
  Eigen::MatrixXd Ad;
  Eigen::MatrixXd Bd;
  double dt = 0.0;
};

/// Zero-order-hold discretisation of x_dot = A x + B u with period dt:
/// exp([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]] (Van Loan). A is n x n, B n x m.
/// @throws std::invalid_argument if the sizes disagree or dt <= 0 or non-finite.
DiscreteSystem c2d_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt);

/// Polynomial coefficients, highest power first: {1, 2, 3} is s^2 + 2 s + 3.
using Polynomial = std::vector<double>;

/// num(s) / den(s).
struct TransferFunction {
  Polynomial num;
  Polynomial den;
};

Polynomial poly_multiply(const Polynomial& p, const Polynomial& q);
Polynomial poly_add(const Polynomial& p, const Polynomial& q);
Polynomial poly_scale(const Polynomial& p, double k);
std::complex<double> poly_eval(const Polynomial& p, std::complex<double> s);
/// Monic polynomial with the given roots (complex roots must come in conjugate pairs).
Polynomial poly_from_roots(const Eigen::VectorXcd& roots);
/// Characteristic polynomial det(sI - A).
Polynomial characteristic_polynomial(const Eigen::MatrixXd& A);
/// Removes leading coefficients that are zero relative to the largest one.
Polynomial poly_trim(const Polynomial& p, double rel_tol = 1e-12);
/// Roots of p (companion-matrix eigenvalues).
Eigen::VectorXcd poly_roots(const Polynomial& p);

/// Transfer function y/u = C (sI - A)^-1 B for a single input column B and
/// single output row C, D = 0: num = det(sI - A + B C) - det(sI - A).
/// Common factors s^k (poles and zeros at the origin) are cancelled.
TransferFunction ss_to_tf(const Eigen::MatrixXd& A, const Eigen::VectorXd& B, const Eigen::RowVectorXd& C);

/// Cancels common factors of s (exact zeros at the origin of both polynomials)
/// and normalises the denominator to be monic.
TransferFunction cancel_origin_and_normalise(TransferFunction tf, double rel_tol = 1e-9);

/// Evaluates tf at complex frequency s.
std::complex<double> tf_eval(const TransferFunction& tf, std::complex<double> s);

}  // namespace bb
