#include "balancebot/control/lqr_gain.hpp"

#include "balancebot/control/design.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

namespace bb {

LqrGain lqr_gain(const Config& cfg) {
  // The same LQR `balancebot design` reports. For this model N̄ = K_phi
  // (report §II.B.2: "N̄ = K3"): phi = r is an equilibrium, phi entering only
  // through the feedback; checked in the test.
  const LinearModel lin = linearize_upright(cfg);
  const LqrDesign d = design_lqr(c2d_zoh(lin.A, lin.B, cfg.control.dt_s), cfg);  // throws DareError with the reason
  LqrGain g;
  g.k = d.K;
  g.nbar = d.nbar;
  return g;
}

}  // namespace bb
