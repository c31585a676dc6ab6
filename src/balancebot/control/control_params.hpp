#pragma once
/// @file control_params.hpp
/// The `control` section: control period, controller choice, PID gains (report
/// Table I), LQR weights (report eq. 28) and limits.

#include "balancebot/control/recovery_params.hpp"
#include "balancebot/core/enum_names.hpp"
#include "balancebot/core/param_visitor.hpp"
#include "balancebot/core/pid_gains.hpp"

#include <optional>
#include <string_view>
#include <utility>

namespace bb {

enum class ControllerKind { pid, lqr };

/// The controllers' names, declared once: the configuration's
/// control.controller, --controller, summary.json's "controller".
inline constexpr EnumNames<ControllerKind, 2> kControllerNames{{{{"pid", ControllerKind::pid}, {"lqr", ControllerKind::lqr}}}};

/// "pid" or "lqr".
inline std::string_view to_string(ControllerKind kind) { return kControllerNames.name(kind); }

/// The controller of that name, or nullopt.
inline std::optional<ControllerKind> parse_controller_kind(std::string_view name) { return kControllerNames.parse(name); }

/// `control.pid`: the cascade of report Fig. 1 and the heading loop (Table I).
struct PidParams {
  // D1 and D2 are designed on the model with the rotors turning with the motors
  // (docs/model.md; docs/control.md, "The PID cascade"): both loops at least
  // 6 dB of gain margin and 60 deg (inner) / 85 deg (outer) of phase margin,
  // the 0.3 m position step at 19 % overshoot, 4.8 s settling. It leaves one
  // pole pair damped only 0.07 at 0.2 rad/s (70 s): after a large tilt the
  // position wanders up to 0.6 m for a minute. A search with every pole damped
  // at least 0.4 found none under 28 % overshoot (e.g. D1 5.9/62/0.38,
  // D2 0.0017/0.00014/0.0059: 31 %, 6.8 s). Report Table I:
  // D1 = {3, 14, 0.05}, D2 = {0.005, 0.0003, 0.003}, D3 = {0.01, 0.0003, 0.003};
  // on the corrected model Table I's D1 with the previously shipped D2 is an
  // unstable closed loop.
  PidGains theta{2.8, 40.0, 0.37, 0.02};       ///< D1: body angle error (rad) -> duty
  PidGains phi{0.00039, 0.00029, 0.0078, 0.05};  ///< D2: wheel position error (rad) -> body angle reference (rad)
  PidGains heading{0.4, 0.0, 0.03, 0.02};      ///< D3: heading error (rad) -> differential duty
  double theta_trim_rad = 0.0;                 ///< constant body-angle offset added to the reference

  template <class V>
  void visit(V& v) {
    v.section("theta", theta, "D1, inner loop: body-angle error (rad) to duty.");
    v.section("phi", phi, "D2, outer loop: wheel-position error (rad) to body-angle reference (rad).");
    v.section("heading", heading, "D3: heading error (rad) to differential duty u3 (report eq. 31-32).");
    v.num("theta_trim_rad", theta_trim_rad, "rad", Range::closed(-0.3, 0.3),
          "Body-angle trim added to the reference (the report used 0.03 on its robot).");
  }
};

/// `control.lqr`: weights of J = sum x'Qx + u'Ru (report eq. 26-28).
struct LqrParams {
  // From `balancebot tune --controller lqr --iterations 20` on the seed robot
  // (docs/robustness.md): the square in all 9 cells of body mass x COM height
  // +-30 %, where Q = diag(50, 10, 1000, 0.1), R = 500 fell in 2.
  Eigen::Matrix4d q = Eigen::Vector4d(31.1044, 38.9868, 226.643, 0.461648).asDiagonal();
  double r = 459.637;

  template <class V>
  void visit(V& v) {
    v.matrix("q", q, "", "State weight Q, state order [theta, theta_dot, phi, phi_dot]: a list of 4 numbers (its diagonal) or 4 rows of 4; symmetric positive semi-definite.");
    v.num("r", r, "", Range::positive(), "Input weight R on the duty cycle; positive.");
  }
};

/// `control.limits`.
struct LimitParams {
  double duty_max = 1.0;        ///< |duty| saturation
  double tip_angle_rad = 1.1;   ///< |theta| past which the robot counts as tipped over

  template <class V>
  void visit(V& v) {
    v.num("duty_max", duty_max, "", Range::open_closed(0.0, 1.0), "Duty-cycle saturation |u| <= duty_max.");
    v.num("tip_angle_rad", tip_angle_rad, "rad", Range::open_closed(0.0, 1.5),
          "Body angle |theta| past which the robot is tipped over and the motors are disarmed (the estimate lags the body by up to 0.15 rad while the wheels accelerate hard; no fall is stopped past 1.35 rad). With control.recovery.predict_fall a certain fall disarms earlier.");
  }
};

struct ControlParams {
  double dt_s = 0.01;
  ControllerKind controller = ControllerKind::lqr;
  PidParams pid;
  LqrParams lqr;
  LimitParams limits;
  RecoveryParams recovery;

  template <class V>
  void visit(V& v) {
    v.num("dt_s", dt_s, "s", Range::open_closed(0.0, 1.0), "Control period DT (report: 0.01 s, 100 Hz).");
    v.choice("controller", controller, ChoiceList<ControllerKind>{kControllerNames.names[0], kControllerNames.names[1]},
             "Balance controller in use: pid (cascade D1/D2) or lqr (full-state feedback; the default: it meets the "
             "report's targets in the +-30 % mass x centre-of-mass corners, where the cascade does not).");
    v.section("pid", pid, "PID gains, designed on the corrected model (report Table I: theta 3/14/0.05, phi 0.005/0.0003/0.003, heading 0.01/0.0003/0.003).");
    v.section("lqr", lqr, "LQR weights (report eq. 28).");
    v.section("limits", limits, "Actuator and safety limits.");
    v.section("recovery", recovery, "Large-angle recovery: a righting law far from upright and the fall prediction (docs/control.md).",
              Presence::optional);
  }
};

}  // namespace bb
