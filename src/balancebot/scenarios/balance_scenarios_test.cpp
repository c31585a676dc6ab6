// Safety transitions of the control step against the simulator's faults: each
// fault must give the expected reason within a stated number of ticks, with the
// motors commanded to zero from then on.
#include "balancebot/config/config.hpp"
#include "balancebot/control/control_step.hpp"
#include "balancebot/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

/// The control step (its constants and state) driving the simulator directly.
struct StepLoop {
  explicit StepLoop(const Config& cfg) : c(make_control_constants(cfg)), s(make_control_state(c)) {}
  ControlOutputs step(const SensorSample& in, const ControlReference& ref) { return control_step(c, s, in, ref); }
  [[nodiscard]] const ControlState& state() const { return s; }
  ControlConstants c;
  ControlState s;
};

struct Bench {
  explicit Bench(Config cfg = Config{}) : config(std::move(cfg)), sim(plant_config(config), SimOptions{7, 0.01, true}),
        loop(config) {
    sim.reset(PlantState{});
  }
  Config config;
  Simulator sim;
  ControlReference ref;
  StepLoop loop;
  ControlOutputs row;
  ActuatorCommand cmd;
  bool hold = false;
  PlantState held;

  void tick() {
    if (hold) sim.set_state(held);
    row = loop.step(sim.sample(), ref);
    cmd = row.command;
    sim.command(cmd);
    sim.advance(config.control.dt_s);
  }
  /// Held upright and still for the bias, arm command, released, 1 s of balancing.
  void arm_and_balance() {
    hold = true;
    held = PlantState{};
    for (int i = 0; i < 110; ++i) tick();
    ref.arm = true;
    tick();
    ref.arm = false;
    hold = false;
    for (int i = 0; i < 100; ++i) tick();
    ASSERT_EQ(loop.state().safety.mode, SafetyMode::armed) << to_string(loop.state().safety.reason);
  }
  SafetyReason reason() const { return loop.state().safety.reason; }
  bool armed() const { return is_armed(loop.state().safety.mode); }
  /// Ticks until disarmed (at most `limit`); -1 if still armed.
  int ticks_to_disarm(int limit) {
    for (int i = 1; i <= limit; ++i) {
      tick();
      if (!armed()) return i;
    }
    return -1;
  }
  void expect_motors_off_for(int n) {
    for (int i = 0; i < n; ++i) {
      tick();
      EXPECT_FALSE(cmd.motors_enabled);
      EXPECT_EQ(cmd.duty_left, 0.0);
      EXPECT_EQ(cmd.duty_right, 0.0);
    }
  }
  void fault(FaultKind k, double duration = 0.0, double value = std::nan("")) {
    sim.schedule({k, sim.time_s(), duration, value});
  }
};

TEST(SafetyWithSimulator, ArmsOnCommandAfterBiasCalibrationAndBalances) {
  Bench b;
  b.arm_and_balance();
  EXPECT_EQ(b.reason(), SafetyReason::soft_start_done);
  EXPECT_LT(std::abs(b.sim.truth().theta_rad), 0.05);
}

TEST(SafetyWithSimulator, ArmCommandRefusedBeforeTheGyroBiasIsCalibrated) {
  Bench b;
  b.hold = true;
  for (int i = 0; i < 10; ++i) b.tick();
  b.ref.arm = true;
  b.tick();
  EXPECT_FALSE(b.armed());
  EXPECT_EQ(b.reason(), SafetyReason::bias_not_ready);
  EXPECT_FALSE(b.cmd.motors_enabled);
}

TEST(SafetyWithSimulator, ImuDropoutDisarmsWithinTheSensorTimeout) {
  // sensor_timeout_s = 0.05 s = 5 ticks: disarmed on the 6th stale tick.
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::imu_dropout);
  const int n = b.ticks_to_disarm(20);
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 7);
  EXPECT_EQ(b.reason(), SafetyReason::imu_stale);
  b.expect_motors_off_for(50);
}

TEST(SafetyWithSimulator, NonFiniteImuDisarmsAtOnce) {
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::imu_nan);
  EXPECT_EQ(b.ticks_to_disarm(3), 1);
  EXPECT_EQ(b.reason(), SafetyReason::sensor_nonfinite);
  b.expect_motors_off_for(50);
}

TEST(SafetyWithSimulator, StuckImuDisarmsAfterTheStuckTime) {
  // stuck_time_s = 0.25 s = 25 ticks of bit-identical readings.
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::imu_stuck);
  const int n = b.ticks_to_disarm(40);
  EXPECT_GE(n, 25);
  EXPECT_LE(n, 28);
  EXPECT_EQ(b.reason(), SafetyReason::imu_stuck);
  b.expect_motors_off_for(50);
}

TEST(SafetyWithSimulator, TipOverDisarmsAndMotorsStayOffUntilPickedUpAgain) {
  // A 1.5 N s push is far more than the robot can take: |theta| passes 0.85 rad.
  Bench b;
  b.arm_and_balance();
  b.sim.apply_impulse(1.5);
  const int n = b.ticks_to_disarm(200);
  ASSERT_GT(n, 0);
  EXPECT_EQ(b.reason(), SafetyReason::tip_over);
  b.expect_motors_off_for(100);  // no LQR at full duty forever (report §IV.A.2)
  // Re-arm by picking it up: it lies where it fell (|theta| > 0.6 rad) for 0.6 s, is
  // lifted smoothly to upright over 0.5 s (the gyro sees the rotation), then held.
  for (int i = 0; i < 60; ++i) b.tick();
  EXPECT_FALSE(b.armed());
  const double th0 = b.sim.truth().theta_rad;
  ASSERT_GT(std::abs(th0), 0.6);
  b.hold = true;
  for (int i = 1; i <= 50; ++i) {
    const double f = i / 50.0, sm = f * f * (3 - 2 * f), dsm = 6 * f * (1 - f) / 0.5;
    b.held = PlantState{};
    b.held.theta_rad = b.held.phi_left_rad = b.held.phi_right_rad = th0 * (1 - sm);
    b.held.theta_dot_radps = b.held.phi_left_dot_radps = b.held.phi_right_dot_radps = -th0 * dsm;
    b.tick();
  }
  b.held = PlantState{};
  int armed_after = -1;
  for (int i = 1; i <= 150 && armed_after < 0; ++i) {
    b.tick();
    if (b.armed()) armed_after = i;
  }
  ASSERT_GT(armed_after, 0);
  EXPECT_EQ(b.reason(), SafetyReason::picked_up);
  // 0.5 s = 50 ticks upright (counting from when |theta| fell below 0.1 rad during the lift).
  EXPECT_GE(armed_after, 30);
  EXPECT_LE(armed_after, 60);
  b.hold = false;
  for (int i = 0; i < 200; ++i) b.tick();
  EXPECT_TRUE(b.armed());
  EXPECT_LT(std::abs(b.sim.truth().theta_rad), 0.05);
}

TEST(SafetyWithSimulator, ImplausibleBatteryReadingDisarms) {
  // battery-sag of 9 V leaves ~3 V, under safety.battery_min_v = 5 V: a fault, not a constant.
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::battery_sag, 0.0, 9.0);
  EXPECT_LE(b.ticks_to_disarm(3), 2);
  EXPECT_EQ(b.reason(), SafetyReason::battery_implausible);
  b.expect_motors_off_for(20);
}

TEST(SafetyWithSimulator, LowBatteryWarnsAndRefusesToArm) {
  Config cfg;
  cfg.sim.battery.voltage_v = 10.0;  // under safety.battery_low_v = 10.5 V
  Bench b(cfg);
  b.hold = true;
  for (int i = 0; i < 110; ++i) b.tick();
  b.ref.arm = true;
  b.tick();
  EXPECT_FALSE(b.armed());
  EXPECT_EQ(b.reason(), SafetyReason::battery_low);
  EXPECT_TRUE(b.row.warnings & kWarnBatteryLow);
}

TEST(SafetyWithSimulator, RcLossHoldsPositionThenDisarmsAfterTheTimeout) {
  // rc_timeout_s = 1 s = 100 ticks: rc_hold at once, disarmed after 100 more ticks.
  Bench b;
  std::array<double, kRcChannels> ch{};
  ch[kRcThrottle] = 0.5;
  b.sim.set_rc(ch, true);
  b.arm_and_balance();
  b.ref.use_rc = true;
  for (int i = 0; i < 100; ++i) b.tick();
  EXPECT_GT(b.sim.truth().v_mps, 0.05);  // driving on the stick
  b.fault(FaultKind::rc_loss);
  b.tick();
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::rc_hold);
  EXPECT_EQ(b.reason(), SafetyReason::rc_link_lost);
  EXPECT_TRUE(b.cmd.motors_enabled);
  const int n = b.ticks_to_disarm(120);
  EXPECT_GE(n, 99);
  EXPECT_LE(n, 101);
  EXPECT_EQ(b.reason(), SafetyReason::rc_timeout);
  b.expect_motors_off_for(20);
}

TEST(SafetyWithSimulator, RcLinkRestoredReturnsToArmed) {
  Bench b;
  b.sim.set_rc({}, true);
  b.arm_and_balance();
  b.ref.use_rc = true;
  b.fault(FaultKind::rc_loss, 0.3);
  for (int i = 0; i < 10; ++i) b.tick();
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::rc_hold);
  for (int i = 0; i < 30; ++i) b.tick();
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::armed);
  EXPECT_EQ(b.reason(), SafetyReason::rc_link_restored);
}

// The state machine alone, for the transitions no simulator fault produces directly.
TEST(SafetyStateMachine, SaturatedTooLongDisarms) {
  const SafetyConstants c = make_safety_constants(SafetyParams{}, LimitParams{}, 0.01);
  SafetyState s;
  s.mode = SafetyMode::armed;
  SafetyInputs in;
  in.bias_ready = true;
  in.inner_saturated = true;
  int n = 0;
  while (is_armed(s.mode) && n < 1000) {
    safety_update(c, s, in);
    ++n;
  }
  EXPECT_EQ(n, c.saturation_ticks + 1);  // 1.0 s = 100 ticks, disarmed on the 101st
  EXPECT_EQ(s.reason, SafetyReason::saturated);
}

TEST(SafetyStateMachine, EstimateDisagreeingWithTheAccelerometerDisarms) {
  const SafetyConstants c = make_safety_constants(SafetyParams{}, LimitParams{}, 0.01);
  SafetyState s;
  s.mode = SafetyMode::armed;
  SafetyInputs in;
  in.bias_ready = true;
  in.theta_rad = 0.05;
  in.theta_accel_rad = 0.5;  // 0.45 rad apart > 0.35 rad
  int n = 0;
  while (is_armed(s.mode) && n < 1000) {
    const SafetyDecision d = safety_update(c, s, in);
    ++n;
    if (!is_armed(s.mode)) {
      EXPECT_FALSE(d.motors_enabled);
    }
  }
  EXPECT_EQ(n, c.disagree_ticks + 1);
  EXPECT_EQ(s.reason, SafetyReason::estimate_disagrees);
}

TEST(SafetyStateMachine, PickUpNeedsLyingThenUpright) {
  const SafetyConstants c = make_safety_constants(SafetyParams{}, LimitParams{}, 0.01);
  SafetyState s;
  SafetyInputs in;
  in.bias_ready = true;
  in.theta_rad = 0.0;
  for (int i = 0; i < 200; ++i) safety_update(c, s, in);  // upright only: never arms
  EXPECT_EQ(s.mode, SafetyMode::disarmed);
  in.theta_rad = 1.3;
  for (int i = 0; i < c.lying_ticks; ++i) safety_update(c, s, in);
  in.theta_rad = 0.02;
  int n = 0;
  SafetyDecision d;
  while (!is_armed(s.mode) && n < 1000) {
    d = safety_update(c, s, in);
    ++n;
  }
  EXPECT_EQ(n, c.upright_ticks);
  EXPECT_TRUE(d.just_armed);
  EXPECT_EQ(s.mode, SafetyMode::soft_start);
  EXPECT_EQ(s.reason, SafetyReason::picked_up);
  for (int i = 0; i < c.soft_start_ticks; ++i) safety_update(c, s, in);
  EXPECT_EQ(s.mode, SafetyMode::armed);
  EXPECT_EQ(s.reason, SafetyReason::soft_start_done);
}

TEST(SafetyStateMachine, DisarmCommand) {
  const SafetyConstants c = make_safety_constants(SafetyParams{}, LimitParams{}, 0.01);
  SafetyState s;
  s.mode = SafetyMode::armed;
  SafetyInputs in;
  in.bias_ready = true;
  in.disarm_request = true;
  EXPECT_FALSE(safety_update(c, s, in).motors_enabled);
  EXPECT_EQ(s.reason, SafetyReason::disarm_command);
}

}  // namespace
}  // namespace bb
