#pragma once
/// @file dare.hpp
/// Discrete algebraic Riccati equation and the discrete LQR (report eq. 26-29).
///
/// Solves for the stabilising solution S = S' >= 0 of
/// @f[ S = A' S A - A' S B (R + B' S B)^{-1} B' S A + Q @f]
/// with the structure-preserving doubling algorithm (SDA) of
/// E. K.-W. Chu, H.-Y. Fan, W.-W. Lin and C.-S. Wang, "Structure-preserving
/// algorithms for periodic discrete-time algebraic Riccati equations",
/// Int. J. Control 77(8):767-788, 2004; convergence analysis in
/// W.-W. Lin and S.-F. Xu, SIAM J. Matrix Anal. Appl. 28(1):26-39, 2006.
/// With G = B R^-1 B', start A_0 = A, G_0 = G, H_0 = Q and iterate
/// @f[ W_k = I + G_k H_k,\; A_{k+1} = A_k W_k^{-1} A_k,\;
///     G_{k+1} = G_k + A_k W_k^{-1} G_k A_k',\; H_{k+1} = H_k + A_k' H_k W_k^{-1} A_k @f]
/// H_k converges quadratically to S when (A, B) is stabilisable and (Q, A) detectable.
/// A stabilising solution exists iff (A, B) is stabilisable and no eigenvalue of A on
/// the unit circle is unobservable through Q; both are checked before iterating
/// (Popov-Belevitch-Hautus tests), so a failure is reported with its reason. When an
/// unstable mode (|lambda| > 1) is unweighted by Q, doubling from H_0 = Q would find a
/// non-stabilising solution; then a stabilising gain from the problem with Q + I is
/// refined by Hewer's Newton iteration (G. A. Hewer, IEEE TAC 16(4), 1971) instead.
/// Results are checked before they are returned: the relative Riccati residual and
/// the spectral radius of A - B K (must be < 1). A wrong S or K is never returned.
///
/// Sizes: A n x n, B n x m, Q n x n, R m x m, n >= 1, m >= 1.

#include <Eigen/Core>

#include <stdexcept>
#include <string>

namespace bb {

/// Why a Riccati solve or dlqr refused or failed.
enum class DareFailure {
  size_mismatch,            ///< A not square, or B, Q, R sizes disagree with A, B
  non_finite,               ///< an entry of A, B, Q or R is NaN or infinite
  r_not_positive_definite,  ///< R not symmetric or not positive definite
  q_not_psd,                ///< Q not symmetric or not positive semi-definite
  not_stabilisable,         ///< a mode of A with |lambda| >= 1 is not controllable from B
  unit_circle_mode_unweighted,  ///< a mode of A with |lambda| = 1 is unobservable through Q
  no_convergence,           ///< the doubling iteration did not converge (or overflowed)
  no_stabilising_solution,  ///< the result fails the residual or |eig(A - B K)| < 1 check
};

/// Short name of a failure ("not_stabilisable", ...).
const char* to_string(DareFailure f);

/// Thrown by solve_dare and dlqr; what() says the reason in words with the numbers involved.
class DareError : public std::runtime_error {
 public:
  DareError(DareFailure failure, const std::string& message);
  DareFailure failure() const noexcept { return failure_; }
  /// The reason without the "Riccati equation (kind): " prefix.
  const std::string& detail() const noexcept { return detail_; }

 private:
  DareFailure failure_;
  std::string detail_;
};

struct DareOptions {
  int max_iterations = 100;      ///< doubling steps (each squares the error; ~10 are typical)
  double tolerance = 1e-13;      ///< stop when ||H_{k+1} - H_k||_F <= tolerance ||H_{k+1}||_F
  double residual_tolerance = 1e-8;  ///< accept S only if ||residual||_F / max(||S||_F, ||Q||_F) <= this
};

struct DareSolution {
  Eigen::MatrixXd S;         ///< n x n, symmetric positive semi-definite stabilising solution
  int iterations = 0;        ///< doubling steps taken
  double relative_residual = 0.0;  ///< ||S - (A'SA - A'SB(R+B'SB)^-1 B'SA + Q)||_F / max(||S||_F, ||Q||_F)
};

/// Stabilising solution of the DARE for (A, B, Q, R).
/// @throws DareError with failure() telling why: size_mismatch, non_finite,
///   r_not_positive_definite, q_not_psd, not_stabilisable, unit_circle_mode_unweighted,
///   no_convergence, no_stabilising_solution.
DareSolution solve_dare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                        const DareOptions& options = {});

/// Discrete LQR: the feedback u[k] = -K x[k] minimising sum_k x'Qx + u'Ru for
/// x[k+1] = A x[k] + B u[k] (MATLAB `dlqr(A, B, Q, R)`, report eq. 27-29).
struct DlqrResult {
  Eigen::MatrixXd K;                           ///< m x n gain, K = (R + B'SB)^-1 B'SA
  Eigen::MatrixXd S;                           ///< n x n Riccati solution
  Eigen::VectorXcd closed_loop_eigenvalues;    ///< eigenvalues of A - B K (all |z| < 1), sorted by modulus, descending
  int iterations = 0;
  double relative_residual = 0.0;
};

/// @throws DareError as solve_dare.
DlqrResult dlqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                const DareOptions& options = {});

}  // namespace bb
