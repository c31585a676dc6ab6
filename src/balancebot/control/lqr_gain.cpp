#include "balancebot/control/lqr_gain.hpp"

#include "balancebot/control/cascade.hpp"
#include "balancebot/control/dare.hpp"
#include "balancebot/io/config.hpp"
#include "balancebot/model/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

namespace bb {

LqrGain lqr_gain(const Config& cfg) {
  const LinearModel lin = linearize_upright(cfg);
  const DiscreteSystem d = c2d_zoh(lin.A, lin.B, cfg.control.dt_s);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, cfg.control.lqr.r);
  const DlqrResult res = dlqr(d.Ad, d.Bd, cfg.control.lqr.q, R);  // throws DareError with the reason
  LqrGain g;
  g.k = res.K.row(0);
  // N̄ from design's position_precompensator (phi -> r in steady state). For this
  // model theta = theta_dot = phi_dot = 0, phi = r is an equilibrium (phi enters only
  // through the feedback), so N̄ = K_phi (report §II.B.2: "N̄ = K3"), checked in the test.
  g.nbar = position_precompensator(d.Ad, d.Bd, res.K);
  return g;
}

}  // namespace bb
