#include "balancebot/control/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bb {

RecoveryConstants make_recovery_constants(const RecoveryParams& p, const PlanarCoefficients& model, double duty_max) {
  if (!(p.release_angle_rad < p.engage_angle_rad))
    throw std::invalid_argument("control.recovery.release_angle_rad must be below control.recovery.engage_angle_rad");
  RecoveryConstants c;
  c.enabled = p.enabled;
  c.engage_rad = p.engage_angle_rad;
  c.release_rad = p.release_angle_rad;
  c.decel = p.approach_decel_radps2;
  c.gain = p.rate_gain_per_radps;
  c.duty_max = duty_max;
  c.predict = p.enabled && p.predict_fall;
  c.fall_rad = p.fall_angle_rad;
  c.step_s = 0.02;  // RK4: the pitch dynamics' time constants are about 0.1 s
  c.horizon_steps = std::max(1, static_cast<int>(std::lround(p.predict_horizon_s / c.step_s)));
  c.model = model;
  return c;
}

double recovery_duty(const RecoveryConstants& c, double theta, double theta_dot) noexcept {
  const double target = -std::copysign(std::sqrt(2.0 * c.decel * std::abs(theta)), theta);
  const double u = c.duty_max * std::clamp(c.gain * (theta_dot - target), -1.0, 1.0);
  return u == u ? u : 0.0;
}

bool recovery_fall_predicted(const RecoveryConstants& c, double theta, double theta_dot, double phi_dot,
                             double battery_v) noexcept {
  if (!c.predict || !std::isfinite(theta) || !std::isfinite(theta_dot) || !std::isfinite(phi_dot) ||
      !std::isfinite(battery_v) || theta == 0.0)
    return false;
  const double side = theta > 0.0 ? 1.0 : -1.0;
  const double u = side * c.duty_max;
  State4 x(theta, theta_dot, 0.0, phi_dot);
  const double h = c.step_s;
  for (int i = 0; i < c.horizon_steps; ++i) {
    const State4 k1 = planar_dynamics(c.model, x, u, battery_v);
    const State4 k2 = planar_dynamics(c.model, x + 0.5 * h * k1, u, battery_v);
    const State4 k3 = planar_dynamics(c.model, x + 0.5 * h * k2, u, battery_v);
    const State4 k4 = planar_dynamics(c.model, x + h * k3, u, battery_v);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    const double th = x[kTheta];
    if (side * th <= 0.0) return false;         // passed upright: caught
    if (side * th >= c.fall_rad) return true;   // reached the ground angle: a fall
  }
  return false;
}

}  // namespace bb
