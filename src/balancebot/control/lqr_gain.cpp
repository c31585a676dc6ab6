#include "balancebot/control/lqr_gain.hpp"

#include "balancebot/control/cascade.hpp"
#include "balancebot/control/dare.hpp"
#include "balancebot/model/planar_model.hpp"

#include <string>

namespace bb {

LqrDesign design_lqr(const DiscreteSystem& discrete, const LqrParams& lqr) {
  DlqrResult lq;
  try {
    lq = dlqr(discrete.Ad, discrete.Bd, lqr.q, Eigen::MatrixXd::Constant(1, 1, lqr.r));
  } catch (const DareError& e) {
    throw DareError(e.failure(), std::string("LQR design with control.lqr.q and control.lqr.r on the model at control.dt_s failed: ") + e.detail());
  }
  LqrDesign d;
  d.K = lq.K.row(0);
  d.S = lq.S;
  d.closed_loop_poles.assign(lq.closed_loop_eigenvalues.data(), lq.closed_loop_eigenvalues.data() + lq.closed_loop_eigenvalues.size());
  d.iterations = lq.iterations;
  d.relative_residual = lq.relative_residual;
  // For this model N̄ = K_phi (report §II.B.2: "N̄ = K3"): phi = r is an
  // equilibrium, phi entering only through the feedback; checked in the test.
  d.nbar = position_precompensator(discrete.Ad, discrete.Bd, lq.K);
  return d;
}

LqrDesign upright_lqr(const RobotParams& robot, const MotorPair& motors, const ControlParams& control) {
  const LinearModel lin = linearize_upright(robot, motors);
  return design_lqr(c2d_zoh(lin.A, lin.B, control.dt_s), control.lqr);
}

}  // namespace bb
