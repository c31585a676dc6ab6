#include "balancebot/missions/startup.hpp"

#include <cmath>

namespace bb {

BalanceTimeline balance_timeline(const ControllerConfig& cfg) {
  BalanceTimeline tl;
  const double dt = cfg.control.dt_s;
  tl.arm_s = std::ceil((cfg.estimation.bias_time_s + 0.1) / dt) * dt;
  tl.release_s = tl.arm_s + 0.05;
  tl.event_s = tl.release_s + 2.0;
  return tl;
}

}  // namespace bb
