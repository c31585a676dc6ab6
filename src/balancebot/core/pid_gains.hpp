#pragma once
/// @file pid_gains.hpp
/// Gains of one PID controller with a filtered derivative (MATLAB
/// `pid(Kp, Ki, Kd, Tf)`), declared once for the configuration.

#include "balancebot/core/param_visitor.hpp"

namespace bb {

/// One PID with a first-order derivative filter, as MATLAB pid(Kp, Ki, Kd, Tf, Ts):
/// C(s) = Kp + Ki/s + Kd s / (Tf s + 1).
struct PidGains {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
  double tf_s = 0.02;  ///< derivative filter time constant

  template <class V>
  void visit(V& v) {
    v.num("kp", kp, "", Range::any(), "Proportional gain K_P.");
    v.num("ki", ki, "1/s", Range::any(), "Integral gain K_I.");
    v.num("kd", kd, "s", Range::any(), "Derivative gain K_D.");
    v.num("tf_s", tf_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "Derivative filter time constant T_f; must be at least dt/2.");
  }
};

}  // namespace bb
