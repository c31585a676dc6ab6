#include "balancebot/runtime/live_control.hpp"

namespace bb {

void retune_control_state(const ControlState& p, ControlState& s) noexcept {
  s.est.theta_dot_lp.retune_from(p.est.theta_dot_lp);
  s.est.phi_dot_lp.retune_from(p.est.phi_dot_lp);
  s.d1.retune_from(p.d1);
  s.d2.retune_from(p.d2);
  s.d3.retune_from(p.d3);
  s.d3_path.retune_from(p.d3_path);
  s.d2_path.retune_from(p.d2_path);
  s.balance_limit.retune_from(p.balance_limit);
  s.accel_angle_lp.retune_from(p.accel_angle_lp);
}

}  // namespace bb
