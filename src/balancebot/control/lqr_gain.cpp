#include "balancebot/control/lqr_gain.hpp"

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
  // A constant wheel-angle reference r: theta = theta_dot = phi_dot = 0, phi = r is an
  // equilibrium of the model (phi enters only through the feedback), so
  // u = -K (x - [0 0 r 0]') = -K x + K_phi r, i.e. N̄ = K_phi (report §II.B.2: "N̄ = K3").
  g.nbar = g.k(kPhi);
  return g;
}

}  // namespace bb
