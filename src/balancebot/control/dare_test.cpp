#include "balancebot/control/dare.hpp"

#include "balancebot/control/controller_config.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

using Eigen::MatrixXd;

MatrixXd m1(double v) { return MatrixXd::Constant(1, 1, v); }

/// Riccati residual S - (A'SA - A'SB (R + B'SB)^-1 B'SA + Q), recomputed independently of the solver.
double residual_norm(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& S) {
  const MatrixXd G = R + B.transpose() * S * B;
  const MatrixXd rhs = A.transpose() * S * A - A.transpose() * S * B * G.inverse() * B.transpose() * S * A + Q;
  return (S - rhs).norm();
}

DareFailure failure_of(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const DareOptions& o = {}) {
  try {
    (void)dlqr(A, B, Q, R, o);
  } catch (const DareError& e) {
    return e.failure();
  }
  ADD_FAILURE() << "dlqr did not throw";
  return DareFailure::no_convergence;
}

TEST(Dare, ScalarClosedForm) {
  // Scalar DARE s = a^2 s - a^2 b^2 s^2 / (r + b^2 s) + q  <=>  b^2 s^2 + (r (1 - a^2) - q b^2) s - q r = 0.
  // a = 2, b = q = r = 1: s^2 - 4 s - 1 = 0, s = 2 + sqrt(5); k = a b s / (r + b^2 s) = 2 s / (1 + s)
  // = (1 + sqrt(5)) / 2 (the golden ratio), closed loop a - b k = 2 - 1.618... = 0.381966.
  const DlqrResult r = dlqr(m1(2.0), m1(1.0), m1(1.0), m1(1.0));
  const double s = 2.0 + std::sqrt(5.0);
  EXPECT_NEAR(r.S(0, 0), s, 1e-12 * s);
  EXPECT_NEAR(r.K(0, 0), (1.0 + std::sqrt(5.0)) / 2.0, 1e-12);
  EXPECT_NEAR(r.closed_loop_eigenvalues[0].real(), 2.0 - (1.0 + std::sqrt(5.0)) / 2.0, 1e-12);
  EXPECT_LT(r.relative_residual, 1e-13);
}

TEST(Dare, UnweightedUnstableModeIsMirroredInsideTheCircle) {
  // q = 0, a = 2, b = r = 1: b^2 s^2 + r(1 - a^2) s = 0, stabilising root s = a^2 - 1 = 3 (s = 0 does not
  // stabilise); k = a s / (1 + s) = 1.5 and a - k = 0.5 = 1/a (minimum-energy stabilisation).
  const DlqrResult r = dlqr(m1(2.0), m1(1.0), m1(0.0), m1(1.0));
  EXPECT_NEAR(r.S(0, 0), 3.0, 1e-12);
  EXPECT_NEAR(r.K(0, 0), 1.5, 1e-12);
  EXPECT_NEAR(r.closed_loop_eigenvalues[0].real(), 0.5, 1e-12);
}

TEST(Dare, SeedRobotSatisfiesTheRiccatiEquationAndStabilises) {
  const ControllerConfig cfg;
  const LinearModel lin = linearize_upright(cfg.robot, cfg.motors);
  const DiscreteSystem d = c2d_zoh(lin.A, lin.B, cfg.control.dt_s);
  const MatrixXd Q = cfg.control.lqr.q;
  const MatrixXd R = m1(cfg.control.lqr.r);
  const DlqrResult r = dlqr(d.Ad, d.Bd, Q, R);
  ASSERT_EQ(r.K.rows(), 1);
  ASSERT_EQ(r.K.cols(), 4);
  EXPECT_LT(residual_norm(d.Ad, d.Bd, Q, R, r.S) / r.S.norm(), 1e-10);
  EXPECT_LT((r.S - r.S.transpose()).norm(), 1e-12 * r.S.norm());
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<MatrixXd>(r.S).eigenvalues().minCoeff(), 0.0);
  // Recompute the closed loop from K: every pole strictly inside the unit circle.
  const Eigen::VectorXcd cl = Eigen::EigenSolver<MatrixXd>(d.Ad - d.Bd * r.K, false).eigenvalues();
  for (Eigen::Index i = 0; i < cl.size(); ++i) EXPECT_LT(std::abs(cl[i]), 1.0) << cl[i];
  // The returned eigenvalues are those of A - B K, in descending modulus.
  for (Eigen::Index i = 0; i + 1 < r.closed_loop_eigenvalues.size(); ++i)
    EXPECT_GE(std::abs(r.closed_loop_eigenvalues[i]), std::abs(r.closed_loop_eigenvalues[i + 1]));
  EXPECT_LT(r.iterations, 30);
  // Optimality: the LQR cost from x0 is x0' S x0; a perturbed gain must cost more (simulated sum).
  const Eigen::Vector4d x0(0.1, 0.0, 0.0, 0.0);
  auto cost = [&](const MatrixXd& K) {
    Eigen::VectorXd x = x0;
    double j = 0.0;
    for (int k = 0; k < 20000; ++k) {
      const Eigen::VectorXd u = -K * x;
      j += x.dot(Q * x) + u.dot(R * u);
      x = d.Ad * x + d.Bd * u;
    }
    return j;
  };
  const double j_opt = cost(r.K);
  const Eigen::VectorXd s_x0 = r.S * x0;  // named: GCC 12 sees a use after free in the temporary's (-Wuse-after-free, a false positive)
  EXPECT_NEAR(j_opt, x0.dot(s_x0), 1e-6 * j_opt);
  for (int i = 0; i < 4; ++i) {
    MatrixXd Kp = r.K;
    Kp(0, i) *= 1.05;
    EXPECT_GT(cost(Kp), j_opt) << "perturbing K[" << i << "]";
  }
}

TEST(Dare, UncontrollableStableModeIsAccepted) {
  MatrixXd A(2, 2), B(2, 1);
  A << 0.5, 0.0, 0.0, 2.0;
  B << 0.0, 1.0;
  const DlqrResult r = dlqr(A, B, MatrixXd::Identity(2, 2), m1(1.0));
  EXPECT_LT(r.closed_loop_eigenvalues.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_LT(residual_norm(A, B, MatrixXd::Identity(2, 2), m1(1.0), r.S), 1e-10);
}

TEST(DareErrors, RNotPositiveDefinite) {
  const MatrixXd A = m1(1.1), B = m1(1.0), Q = m1(1.0);
  EXPECT_EQ(failure_of(A, B, Q, m1(0.0)), DareFailure::r_not_positive_definite);
  EXPECT_EQ(failure_of(A, B, Q, m1(-2.0)), DareFailure::r_not_positive_definite);
  MatrixXd A2 = MatrixXd::Identity(2, 2) * 1.1, B2 = MatrixXd::Identity(2, 2), R2(2, 2);
  R2 << 1.0, 0.5, 0.0, 1.0;  // not symmetric
  EXPECT_EQ(failure_of(A2, B2, MatrixXd::Identity(2, 2), R2), DareFailure::r_not_positive_definite);
  R2 << 1.0, 2.0, 2.0, 1.0;  // symmetric, eigenvalues 3 and -1
  EXPECT_EQ(failure_of(A2, B2, MatrixXd::Identity(2, 2), R2), DareFailure::r_not_positive_definite);
  try {
    (void)dlqr(A, B, Q, m1(-2.0));
  } catch (const DareError& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
}

TEST(DareErrors, QNotPsdOrNotSymmetric) {
  MatrixXd A = MatrixXd::Identity(2, 2) * 1.1, B = MatrixXd::Identity(2, 2), Q(2, 2);
  Q << 1.0, 0.0, 0.0, -0.1;
  EXPECT_EQ(failure_of(A, B, Q, MatrixXd::Identity(2, 2)), DareFailure::q_not_psd);
  Q << 1.0, 0.3, 0.0, 1.0;
  EXPECT_EQ(failure_of(A, B, Q, MatrixXd::Identity(2, 2)), DareFailure::q_not_psd);
}

TEST(DareErrors, SizeMismatchAndNonFinite) {
  EXPECT_EQ(failure_of(MatrixXd::Identity(2, 3), MatrixXd::Ones(2, 1), MatrixXd::Identity(2, 2), m1(1.0)), DareFailure::size_mismatch);
  EXPECT_EQ(failure_of(MatrixXd::Identity(2, 2), MatrixXd::Ones(3, 1), MatrixXd::Identity(2, 2), m1(1.0)), DareFailure::size_mismatch);
  EXPECT_EQ(failure_of(MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Identity(3, 3), m1(1.0)), DareFailure::size_mismatch);
  EXPECT_EQ(failure_of(MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2)),
            DareFailure::size_mismatch);
  EXPECT_EQ(failure_of(m1(NAN), m1(1.0), m1(1.0), m1(1.0)), DareFailure::non_finite);
  EXPECT_EQ(failure_of(m1(1.0), m1(INFINITY), m1(1.0), m1(1.0)), DareFailure::non_finite);
}

TEST(DareErrors, NotStabilisable) {
  MatrixXd A(2, 2), B(2, 1);
  A << 2.0, 0.0, 0.0, 0.5;  // the unstable mode z = 2 does not see the input
  B << 0.0, 1.0;
  EXPECT_EQ(failure_of(A, B, MatrixXd::Identity(2, 2), m1(1.0)), DareFailure::not_stabilisable);
  A << 1.0, 0.0, 0.0, 0.5;  // marginal mode z = 1, also uncontrollable
  EXPECT_EQ(failure_of(A, B, MatrixXd::Identity(2, 2), m1(1.0)), DareFailure::not_stabilisable);
  EXPECT_EQ(failure_of(m1(1.5), m1(0.0), m1(1.0), m1(1.0)), DareFailure::not_stabilisable);
  // Repeated eigenvalue z = 1.5 (twice): one input cannot steer both copies (rank [0, B] = 1 < 2).
  EXPECT_EQ(failure_of(MatrixXd::Identity(2, 2) * 1.5, MatrixXd::Ones(2, 1), MatrixXd::Identity(2, 2), m1(1.0)),
            DareFailure::not_stabilisable);
  EXPECT_NO_THROW(dlqr(MatrixXd::Identity(2, 2) * 1.5, MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2)));
  // The 4-state, 1-input size (the robot's, solved on fixed-size matrices).
  MatrixXd A4 = Eigen::Vector4d(2.0, 0.5, 0.3, 0.2).asDiagonal(), B4(4, 1);
  B4 << 0.0, 1.0, 1.0, 1.0;
  EXPECT_EQ(failure_of(A4, B4, MatrixXd::Identity(4, 4), m1(1.0)), DareFailure::not_stabilisable);
}

TEST(DareErrors, UnitCircleModeNotWeightedByQ) {
  // z = 1 controllable but Q = 0 on it: the infimum cost 0 is not attained by any stabilising gain.
  MatrixXd A(2, 2), B(2, 1), Q(2, 2);
  A << 1.0, 0.0, 0.0, 0.5;
  B << 1.0, 1.0;
  Q << 0.0, 0.0, 0.0, 1.0;
  EXPECT_EQ(failure_of(A, B, Q, m1(1.0)), DareFailure::unit_circle_mode_unweighted);
}

TEST(DareErrors, NoConvergenceWithinTheIterationLimit) {
  DareOptions o;
  o.max_iterations = 1;
  EXPECT_EQ(failure_of(m1(2.0), m1(1.0), m1(1.0), m1(1.0), o), DareFailure::no_convergence);
}

TEST(DareErrors, MessageNamesTheMode) {
  MatrixXd A(2, 2), B(2, 1);
  A << 2.0, 0.0, 0.0, 0.5;
  B << 0.0, 1.0;
  try {
    (void)dlqr(A, B, MatrixXd::Identity(2, 2), m1(1.0));
    FAIL();
  } catch (const DareError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("not stabilisable"), std::string::npos) << msg;
    EXPECT_NE(msg.find("lambda = 2"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace bb
