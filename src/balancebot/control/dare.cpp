#include "balancebot/control/dare.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

namespace bb {

const char* to_string(DareFailure f) {
  switch (f) {
    case DareFailure::size_mismatch: return "size_mismatch";
    case DareFailure::non_finite: return "non_finite";
    case DareFailure::r_not_positive_definite: return "r_not_positive_definite";
    case DareFailure::q_not_psd: return "q_not_psd";
    case DareFailure::not_stabilisable: return "not_stabilisable";
    case DareFailure::unit_circle_mode_unweighted: return "unit_circle_mode_unweighted";
    case DareFailure::no_convergence: return "no_convergence";
    case DareFailure::no_stabilising_solution: return "no_stabilising_solution";
  }
  return "unknown";
}

DareError::DareError(DareFailure failure, const std::string& message)
    : std::runtime_error("Riccati equation (" + std::string(to_string(failure)) + "): " + message), failure_(failure), detail_(message) {}

namespace {

[[noreturn]] void fail(DareFailure f, const std::string& msg) { throw DareError(f, msg); }

std::string dims(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

std::string complex_text(std::complex<double> z) {
  std::ostringstream os;
  os.precision(6);
  os << z.real() << (z.imag() < 0 ? "-" : "+") << std::abs(z.imag()) << "j";
  return os.str();
}

void check_sizes(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (n < 1 || A.cols() != n) fail(DareFailure::size_mismatch, "A must be square and non-empty, got " + dims(A));
  if (B.rows() != n || m < 1) fail(DareFailure::size_mismatch, "B must be " + std::to_string(n) + "xm with m >= 1, got " + dims(B));
  if (Q.rows() != n || Q.cols() != n) fail(DareFailure::size_mismatch, "Q must be " + std::to_string(n) + "x" + std::to_string(n) + ", got " + dims(Q));
  if (R.rows() != m || R.cols() != m) fail(DareFailure::size_mismatch, "R must be " + std::to_string(m) + "x" + std::to_string(m) + ", got " + dims(R));
  if (!A.allFinite()) fail(DareFailure::non_finite, "A has a non-finite entry");
  if (!B.allFinite()) fail(DareFailure::non_finite, "B has a non-finite entry");
  if (!Q.allFinite()) fail(DareFailure::non_finite, "Q has a non-finite entry");
  if (!R.allFinite()) fail(DareFailure::non_finite, "R has a non-finite entry");
}

/// R symmetric positive definite, Q symmetric positive semi-definite.
void check_weights(const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R) {
  const double r_scale = std::max(R.cwiseAbs().maxCoeff(), 1e-300);
  if ((R - R.transpose()).cwiseAbs().maxCoeff() > 1e-12 * r_scale) fail(DareFailure::r_not_positive_definite, "R is not symmetric");
  const double r_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (!(r_min > 0.0)) {
    std::ostringstream os;
    os << "R must be positive definite; its smallest eigenvalue is " << r_min;
    fail(DareFailure::r_not_positive_definite, os.str());
  }
  const double q_scale = Q.cwiseAbs().maxCoeff();
  if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * std::max(q_scale, 1e-300)) fail(DareFailure::q_not_psd, "Q is not symmetric");
  const double q_min = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q, Eigen::EigenvaluesOnly).eigenvalues().minCoeff();
  if (q_min < -1e-12 * std::max(q_scale, 1.0)) {
    std::ostringstream os;
    os << "Q must be positive semi-definite; its smallest eigenvalue is " << q_min;
    fail(DareFailure::q_not_psd, os.str());
  }
}

/// Popov-Belevitch-Hautus tests on the modes that matter for a stabilising solution:
/// every |lambda| >= 1 must be controllable (rank [A - lambda I, B] = n), and no
/// |lambda| = 1 may be unobservable through Q (rank [A - lambda I; Q] = n).
/// Returns whether (Q, A) is detectable (every |lambda| >= 1 observable through Q).
bool check_pbh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q) {
  constexpr double kCircleBand = 1e-8;  // |lambda| this close to 1 counts as on the unit circle
  constexpr double kRankTol = 1e-8;     // relative smallest singular value that counts as rank loss
  const Eigen::Index n = A.rows(), m = B.cols();
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, true);
  const Eigen::VectorXcd lambda = es.eigenvalues();
  const Eigen::MatrixXcd V = es.eigenvectors();
  const double ab_scale = std::max(1.0, std::sqrt(A.squaredNorm() + B.squaredNorm()));
  const double aq_scale = std::max(1.0, std::sqrt(A.squaredNorm() + Q.squaredNorm()));
  bool detectable = true;
  Eigen::MatrixXcd W;  // rows: left eigenvectors, W = V^-1 (computed when first needed)
  for (Eigen::Index k = 0; k < lambda.size(); ++k) {
    const std::complex<double> l = lambda[k];
    const double mod = std::abs(l);
    if (mod < 1.0 - kCircleBand) continue;
    bool simple = true;
    for (Eigen::Index j = 0; j < lambda.size(); ++j)
      if (j != k && std::abs(lambda[j] - l) <= 1e-6 * std::max(1.0, mod)) simple = false;
    double s_ctrl = 0.0, s_obs = 0.0;
    if (simple) {
      // A simple eigenvalue: the rank tests reduce to the eigenvectors, w' B != 0 and Q v != 0
      // (w, v the unit left and right eigenvectors of lambda).
      if (W.size() == 0) W = V.inverse();
      s_ctrl = (W.row(k) * B.cast<std::complex<double>>()).norm() / W.row(k).norm();
      s_obs = (Q.cast<std::complex<double>>() * V.col(k)).norm() / V.col(k).norm();
    } else {
      const Eigen::MatrixXcd shifted = A.cast<std::complex<double>>() - l * Eigen::MatrixXcd::Identity(n, n);
      Eigen::MatrixXcd ctrl(n, n + m);
      ctrl << shifted, B.cast<std::complex<double>>();
      s_ctrl = Eigen::JacobiSVD<Eigen::MatrixXcd>(ctrl).singularValues()(n - 1);
      Eigen::MatrixXcd obs(2 * n, n);
      obs << shifted, Q.cast<std::complex<double>>();
      s_obs = Eigen::JacobiSVD<Eigen::MatrixXcd>(obs).singularValues()(n - 1);
    }
    if (s_ctrl <= kRankTol * ab_scale)
      fail(DareFailure::not_stabilisable, "(A, B) is not stabilisable: the mode lambda = " + complex_text(l) +
                                              " (|lambda| >= 1) is not controllable from B (PBH test)");
    if (s_obs <= kRankTol * aq_scale) {
      if (std::abs(mod - 1.0) <= kCircleBand)
        fail(DareFailure::unit_circle_mode_unweighted,
             "no stabilising solution: the mode lambda = " + complex_text(l) +
                 " on the unit circle is not weighted by Q (unobservable through Q, PBH test)");
      detectable = false;
    }
  }
  return detectable;
}

/// Hewer's Newton iteration (G. A. Hewer, IEEE TAC 16(4):382-384, 1971) from a stabilising gain K:
/// S_j = Acl' S_j Acl + Q + K_j' R K_j (Stein equation, solved by Kronecker products),
/// K_{j+1} = (R + B'S_jB)^-1 B'S_jA. Used only when (Q, A) is not detectable, where
/// doubling from H_0 = Q converges to a non-stabilising solution.
Eigen::MatrixXd hewer(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                      Eigen::MatrixXd K, const DareOptions& options, int& iterations) {
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd In2 = Eigen::MatrixXd::Identity(n * n, n * n);
  Eigen::MatrixXd S_prev = Eigen::MatrixXd::Zero(n, n);
  for (int it = 1; it <= options.max_iterations; ++it) {
    const Eigen::MatrixXd Acl = A - B * K;
    const Eigen::MatrixXd rhs = Q + K.transpose() * R * K;
    Eigen::MatrixXd kron(n * n, n * n);  // vec(Acl' S Acl) = (Acl' (x) Acl') vec(S)
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) kron.block(i * n, j * n, n, n) = Acl(j, i) * Acl.transpose();
    const Eigen::VectorXd vs = (In2 - kron).partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), n * n));
    Eigen::MatrixXd S = Eigen::Map<const Eigen::MatrixXd>(vs.data(), n, n);
    S = (0.5 * (S + S.transpose())).eval();
    if (!S.allFinite()) fail(DareFailure::no_convergence, "Hewer's iteration overflowed after " + std::to_string(it) + " steps");
    const Eigen::MatrixXd BtS = B.transpose() * S;
    K = (R + BtS * B).llt().solve(BtS * A);
    iterations += 1;
    if ((S - S_prev).norm() <= options.tolerance * std::max(S.norm(), 1e-300)) return S;
    S_prev = S;
  }
  fail(DareFailure::no_convergence, "Hewer's iteration did not converge in " + std::to_string(options.max_iterations) + " steps");
}

/// The eigenvalues of the closed loop A - B K, by modulus (descending; equal moduli by imaginary
/// part, descending); fails unless every one is inside the unit circle.
Eigen::VectorXcd stable_closed_loop(const Eigen::MatrixXd& Acl) {
  const Eigen::VectorXcd cl = Eigen::EigenSolver<Eigen::MatrixXd>(Acl, false).eigenvalues();
  std::vector<std::complex<double>> v(cl.data(), cl.data() + cl.size());
  double radius = 0.0;
  for (const auto& z : v) radius = std::max(radius, std::abs(z));
  if (!(radius < 1.0)) {
    std::ostringstream os;
    os << "the computed solution does not stabilise A - B K (spectral radius " << radius << ")";
    fail(DareFailure::no_stabilising_solution, os.str());
  }
  std::sort(v.begin(), v.end(), [](auto a, auto b) {
    if (std::abs(a) != std::abs(b)) return std::abs(a) > std::abs(b);
    return a.imag() > b.imag();
  });
  return Eigen::Map<Eigen::VectorXcd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

/// The iteration for compile-time sizes N x M (Eigen::Dynamic for any size): the 4-state,
/// 1-input robot runs on fixed-size matrices (no heap allocation in the iteration). The
/// checks made once per solve (weights, PBH tests, the closed loop's eigenvalues, Hewer's
/// iteration when it is needed) run on dynamic matrices: instantiated once, not per size,
/// Eigen's eigenvalue and SVD solvers being most of this file's compile time.
template <int N, int M>
struct Solver {
  using MatN = Eigen::Matrix<double, N, N>;
  using MatNM = Eigen::Matrix<double, N, M>;
  using MatMN = Eigen::Matrix<double, M, N>;
  using MatM = Eigen::Matrix<double, M, M>;

  MatN A, Q;
  MatNM B;
  MatM R;
  Eigen::Index n, m;
  DareOptions options;

  /// K = (R + B'SB)^-1 B'SA.
  MatMN gain_from(const MatN& S) const {
    const MatMN BtS = B.transpose() * S;
    return (R + BtS * B).llt().solve(BtS * A);
  }

  /// Structure-preserving doubling from H_0 = Qh; returns H_k at convergence.
  MatN doubling(const MatN& Qh, int& iterations) const {
    const MatN I = MatN::Identity(n, n);
    MatN Ak = A;
    MatN Gk = B * R.llt().solve(B.transpose());
    Gk = (0.5 * (Gk + Gk.transpose())).eval();
    MatN Hk = Qh;
    Eigen::PartialPivLU<MatN> lu(n);
    for (int it = 1; it <= options.max_iterations; ++it) {
      lu.compute(I + Gk * Hk);
      const MatN WinvA = lu.solve(Ak);  // W^-1 A_k
      const MatN WinvG = lu.solve(Gk);  // W^-1 G_k
      MatN Hn = Hk + Ak.transpose() * Hk * WinvA;
      MatN Gn = Gk + Ak * WinvG * Ak.transpose();
      Ak = (Ak * WinvA).eval();
      Hn = (0.5 * (Hn + Hn.transpose())).eval();
      Gn = (0.5 * (Gn + Gn.transpose())).eval();
      if (!Hn.allFinite() || !Gn.allFinite() || !Ak.allFinite())
        fail(DareFailure::no_convergence, "the doubling iteration overflowed after " + std::to_string(it) + " steps");
      const double change = (Hn - Hk).norm();
      Hk = Hn;
      Gk = Gn;
      iterations = it;
      if (change <= options.tolerance * std::max(Hk.norm(), 1e-300)) return Hk;
    }
    fail(DareFailure::no_convergence, "the doubling iteration did not converge in " + std::to_string(options.max_iterations) + " steps");
  }

  DlqrResult solve() {
    check_weights(Q, R);
    Q = (0.5 * (Q + Q.transpose())).eval();
    R = (0.5 * (R + R.transpose())).eval();
    const bool detectable = check_pbh(A, B, Q);
    DlqrResult sol;
    MatN S;
    if (detectable) {
      S = doubling(Q, sol.iterations);
    } else {
      // A detectable problem (Q + c I) gives a stabilising starting gain for Hewer's iteration.
      const MatN Qreg = Q + MatN::Identity(n, n) * std::max(1.0, Q.norm());
      const MatN S0 = doubling(Qreg, sol.iterations);
      S = hewer(A, B, Q, R, gain_from(S0), options, sol.iterations);
    }
    const MatMN K = gain_from(S);
    const MatN residual = A.transpose() * S * A - A.transpose() * S * B * K + Q - S;
    sol.relative_residual = residual.norm() / std::max({S.norm(), Q.norm(), 1e-300});
    if (!(sol.relative_residual <= options.residual_tolerance)) {
      std::ostringstream os;
      os << "the computed solution has relative residual " << sol.relative_residual << " > " << options.residual_tolerance;
      fail(DareFailure::no_stabilising_solution, os.str());
    }
    sol.closed_loop_eigenvalues = stable_closed_loop(A - B * K);
    sol.K = K;
    sol.S = S;
    return sol;
  }
};

DlqrResult solve_checked(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                         const DareOptions& options) {
  check_sizes(A, B, Q, R);
  if (A.rows() == 4 && B.cols() == 1) return Solver<4, 1>{A, Q, B, R, 4, 1, options}.solve();
  return Solver<Eigen::Dynamic, Eigen::Dynamic>{A, Q, B, R, A.rows(), B.cols(), options}.solve();
}

}  // namespace

DareSolution solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                        const DareOptions& options) {
  DlqrResult r = solve_checked(A, B, Q, R, options);
  return {std::move(r.S), r.iterations, r.relative_residual};
}

DlqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                const DareOptions& options) {
  return solve_checked(A, B, Q, R, options);
}

}  // namespace bb
