// Behaviours of the control step asserted by their effect (issue 16): the LQR's
// velocity feed-forward (a robot cruising on a velocity reference has no
// position lag, and its duty is the one that holds the wheel speed against the
// back-EMF), and the heading loop's duty limit (half of control.limits.duty_max,
// docs/control.md), in both heading modes.
#include "balancebot/control/control_step.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/control/planar_plant_testing.hpp"
#include "balancebot/model/planar_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {

using EffectsPlant = test_support::PlanarPlant;

struct EffectsLoop {
  explicit EffectsLoop(const ControllerConfig& cfg) : c(make_control_constants(cfg)), s(make_control_state(c)), plant(cfg) {}
  ControlConstants c;
  ControlState s;
  EffectsPlant plant;
  ControlOutputs row;
  ControlReference ref;

  void tick() {
    row = control_step(c, s, plant.sample(), ref);
    const ActuatorCommand& cmd = row.command;
    plant.step(cmd.motors_enabled ? 0.5 * (cmd.duty_left + cmd.duty_right) : 0.0, c.dt_s);
  }
  void arm() {
    for (int i = 0; i < c.estimator.bias_samples + 2; ++i) {
      row = control_step(c, s, plant.sample(), ref);
      plant.t += c.dt_s;
    }
    ref.arm = true;
    tick();
    ref.arm = false;
    ASSERT_TRUE(is_armed(s.safety.mode)) << to_string(s.safety.reason);
  }
};

/// The duty that holds the wheels at `omega` rad/s with no load: the motors'
/// torque sum(tau_s / V_nom) V u equals their damping sum(tau_s / omega_NL) omega
/// (both motors at the mean nominal voltage V).
double holding_duty(const MotorPair& m, double omega) {
  const double v = 0.5 * (m.left.nominal_voltage_v + m.right.nominal_voltage_v);
  const double gain = m.left.stall_torque_nm / m.left.nominal_voltage_v + m.right.stall_torque_nm / m.right.nominal_voltage_v;
  const double damping = m.left.stall_torque_nm / m.left.no_load_speed_radps + m.right.stall_torque_nm / m.right.no_load_speed_radps;
  return damping * omega / (gain * v);
}

TEST(LqrFeedForward, CruisingOnAVelocityReferenceHasNoPositionLag) {
  // Without the feed-forward the LQR must hold the cruise duty u_ff with a
  // wheel-position error: u_ff = -K_phi (phi - phi_ref), a lag of
  // r u_ff / |K_phi| = 6 mm at 0.3 m/s for the seed robot. With it, the error goes to 0.
  ControllerConfig cfg;
  cfg.control.controller = ControllerKind::lqr;
  EffectsLoop loop(cfg);
  loop.arm();
  const double v = 0.3, r = cfg.robot.wheel_radius_m;
  loop.ref.linear = LinearRef::velocity;
  loop.ref.velocity_mps = v;
  for (int i = 0; i < 1000; ++i) loop.tick();
  ASSERT_TRUE(is_armed(loop.s.safety.mode));
  ASSERT_NEAR(loop.row.ref_v_mps, v, 1e-12);
  const double u_ff = holding_duty(cfg.motors, v / r);
  const double lag_without_ff = r * u_ff / std::abs(loop.c.lqr_k[kPhi]);
  ASSERT_GT(lag_without_ff, 4e-3);
  // Averages over 5 s of cruising (the encoder's quantisation keeps the duty
  // dithering); the lag compares the reference with the wheel angle the control
  // step saw (the plant's angle before the tick's step).
  const int n = 500;
  double mean_lag = 0.0, mean_u = 0.0, mean_v = 0.0, mean_theta = 0.0;
  for (int i = 0; i < n; ++i) {
    const double phi_seen = loop.plant.x[kPhi];
    loop.tick();
    mean_lag += (loop.row.ref_phi_rad - phi_seen) * r / n;
    mean_u += loop.row.u_balance / n;
    mean_v += loop.plant.x[kPhiDot] * r / n;
    mean_theta += loop.plant.x[kTheta] / n;
  }
  EXPECT_NEAR(mean_v, v, 1e-3);
  EXPECT_LT(std::abs(mean_lag), 0.1 * lag_without_ff) << "lag " << mean_lag << " m; without feed-forward " << lag_without_ff << " m";
  // The duty is the one that holds the speed against the back-EMF (no lean needed).
  EXPECT_NEAR(mean_u, u_ff, 0.03 * u_ff);
  EXPECT_LT(std::abs(mean_theta), 1e-3);
}

TEST(HeadingLoop, DutyIsLimitedToHalfTheDutyRange) {
  for (double duty_max : {ControllerConfig{}.control.limits.duty_max, 0.6}) {
    for (double sign : {1.0, -1.0}) {
      ControllerConfig cfg;
      cfg.control.limits.duty_max = duty_max;
      EffectsLoop loop(cfg);
      loop.arm();
      // A large heading error saturates D3 (kp 3 rad = 1.2 before the limit).
      loop.ref.turn = TurnRef::heading;
      loop.ref.heading_rad = sign * 3.0;
      loop.tick();
      EXPECT_DOUBLE_EQ(loop.row.u_turn, sign * 0.5 * duty_max) << "duty_max " << duty_max;
      // A small one does not reach it: the limit is a limit, not a constant.
      EffectsLoop small(cfg);
      small.arm();
      small.ref.turn = TurnRef::heading;
      small.ref.heading_rad = sign * 0.05;
      small.tick();
      EXPECT_GT(sign * small.row.u_turn, 0.0);
      EXPECT_LT(std::abs(small.row.u_turn), 0.5 * duty_max);
    }
  }
}

TEST(HeadingLoop, PathHeadingLoopHasTheSameLimit) {
  ControllerConfig cfg;
  cfg.control.limits.duty_max = 0.8;
  EffectsLoop loop(cfg);
  loop.arm();
  loop.ref.linear = LinearRef::path;
  loop.ref.turn = TurnRef::path;
  loop.ref.heading_rad = 3.0;
  loop.ref.turn_rate_radps = 2.0;
  loop.tick();
  EXPECT_DOUBLE_EQ(loop.row.u_turn, 0.4);
  loop.ref.heading_rad = -3.0;
  loop.ref.turn_rate_radps = -2.0;
  for (int i = 0; i < 5; ++i) loop.tick();
  EXPECT_DOUBLE_EQ(loop.row.u_turn, -0.4);
}

}  // namespace
}  // namespace bb
