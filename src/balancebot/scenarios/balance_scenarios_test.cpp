// Safety transitions of the control step against the simulator's faults: each
// fault must give the expected reason within a stated number of ticks, with the
// motors commanded to zero from then on.
#include "balancebot/config/config.hpp"
#include "balancebot/control/control_step.hpp"
#include "balancebot/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <functional>
#include <string>
#include <tuple>
#include <utility>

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
  explicit Bench(Config cfg = Config{}, std::uint64_t seed = 7) : config(std::move(cfg)), sim(plant_config(config), SimOptions{seed, 0.01, true}),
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
  /// The robot's encoder read error (robot/robot_backend.hpp): that wheel's
  /// sample has enc_valid false and the last good count.
  std::array<bool, 2> unreadable{};
  std::array<std::int64_t, 2> last_good{};

  void tick() {
    if (hold) sim.set_state(held);
    SensorSample in = sim.sample();
    std::int64_t* count[2] = {&in.enc_left, &in.enc_right};
    for (std::size_t i = 0; i < 2; ++i) {
      if (unreadable[i]) {
        in.enc_valid[i] = false;
        *count[i] = last_good[i];
      } else {
        last_good[i] = *count[i];
      }
    }
    row = loop.step(in, ref);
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
  /// Armed and balancing, then the fault `k` (as fault()): the ticks until
  /// disarmed, at most `limit` (-1 if still armed).
  int ticks_to_disarm_after(FaultKind k, int limit, double duration = 0.0, double value = std::nan("")) {
    arm_and_balance();
    fault(k, duration, value);
    return ticks_to_disarm(limit);
  }
  /// Disarmed for `why`; the motors then stay off for `n` ticks.
  void expect_disarmed_for(SafetyReason why, int n) {
    EXPECT_EQ(reason(), why);
    expect_motors_off_for(n);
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

TEST(SafetyWithSimulator, ImuDropoutDisarmsAfterTheBridge) {
  // imu_bridge_s = 0.03 s = 3 ticks (longer than sensor_timeout_s, 0.02 s):
  // bridged for 3 ticks, disarmed on the 4th stale tick.
  Bench b;
  EXPECT_EQ(b.ticks_to_disarm_after(FaultKind::imu_dropout, 20), 4);
  b.expect_disarmed_for(SafetyReason::imu_stale, 50);
}

TEST(SafetyWithSimulator, AThirtyMillisecondImuDropoutOrOneNanReadingIsRiddenThrough) {
  // The simulator's IMU gone for 0.03 s, or one NaN reading: bridged by the
  // model, each such tick flagged kWarnImuBridged, balancing on.
  for (const auto& [kind, duration, ticks] : {std::tuple{FaultKind::imu_dropout, 0.03, 3}, std::tuple{FaultKind::imu_nan, 0.01, 1}}) {
    Bench b;
    b.arm_and_balance();
    b.fault(kind, duration);
    int bridged = 0;
    for (int i = 0; i < 300; ++i) {
      b.tick();
      ASSERT_TRUE(b.armed()) << fault_name(kind) << " tick " << i << ": " << to_string(b.reason());
      if (b.row.warnings & kWarnImuBridged) ++bridged;
    }
    EXPECT_EQ(bridged, ticks) << fault_name(kind);
    EXPECT_LT(std::abs(b.sim.truth().theta_rad), 0.05) << fault_name(kind);
  }
}

TEST(FaultDetect, ADeadMotorCommandedHardIsFoundWithinTwentyTicks) {
  // A 0.2 N s push while balancing commands both motors hard; a motor that
  // dies (or weakens to half) at the push is found within 20 ticks, with
  // either controller, on either side.
  for (const ControllerKind ctl : {ControllerKind::lqr, ControllerKind::pid}) {
    for (const auto& [kind, reason] : {std::pair{FaultKind::motor_left_fail, SafetyReason::motor_left_dead},
                                       std::pair{FaultKind::motor_right_fail, SafetyReason::motor_right_dead},
                                       std::pair{FaultKind::motor_left_weak, SafetyReason::motor_left_weak},
                                       std::pair{FaultKind::motor_right_weak, SafetyReason::motor_right_weak}}) {
      Config cfg;
      cfg.control.controller = ctl;
      Bench b(cfg);
      b.arm_and_balance();
      b.sim.apply_impulse(0.2);
      const bool weak = reason == SafetyReason::motor_left_weak || reason == SafetyReason::motor_right_weak;
      b.fault(kind, 0.0, weak ? 0.5 : std::nan(""));
      int found = -1;
      for (int i = 0; i < 100 && found < 0; ++i) {
        b.tick();
        if (b.row.detected & reason_bit(reason)) found = i;
      }
      EXPECT_GE(found, 0) << fault_name(kind) << " " << to_string(ctl) << ": not found in 100 ticks";
      EXPECT_LE(found, 20) << fault_name(kind) << " " << to_string(ctl);
    }
  }
}

TEST(SafetyWithSimulator, NonFiniteImuDisarmsAfterTheBridge) {
  Bench b;
  EXPECT_EQ(b.ticks_to_disarm_after(FaultKind::imu_nan, 6), 4);
  EXPECT_EQ(b.reason(), SafetyReason::sensor_nonfinite);
  b.tick();
  b.tick();
  // NaN readings are not "repeated" readings: only the non-finite detector fires.
  EXPECT_EQ(b.row.detected, reason_bit(SafetyReason::sensor_nonfinite));
  b.expect_motors_off_for(50);
}

TEST(SafetyWithSimulator, StuckImuDisarmsAfterTheStuckTime) {
  // stuck_time_s = 0.01 s: three bit-identical samples. The fault's first
  // sample repeats the last good one, the second repeats it again: disarmed then.
  Bench b;
  EXPECT_EQ(b.ticks_to_disarm_after(FaultKind::imu_stuck, 40), 2);
  b.expect_disarmed_for(SafetyReason::imu_stuck, 50);
}

TEST(SafetyWithSimulator, TipOverDisarmsAndMotorsStayOffUntilPickedUpAgain) {
  // A 1.5 N s push is far more than the robot can take: |theta| passes 0.85 rad.
  Bench b;
  b.arm_and_balance();
  b.sim.apply_impulse(1.5);
  ASSERT_GT(b.ticks_to_disarm(200), 0);
  b.expect_disarmed_for(SafetyReason::tip_over, 100);  // no LQR at full duty forever (report §IV.A.2)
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
  EXPECT_LE(b.ticks_to_disarm_after(FaultKind::battery_sag, 3, 0.0, 9.0), 2);
  b.expect_disarmed_for(SafetyReason::battery_implausible, 20);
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

TEST(SafetyWithSimulator, RcLossStopsAndHoldsBalancingNeverDisarms) {
  // rc_hold at once; the speed reference falls at safety.stop_decel_mps2
  // (0.5 m/s^2) to a stop; after rc_timeout_s the reason says rc_timeout, the
  // motors stay on and the robot stays up where it stopped.
  Bench b;
  std::array<double, kRcChannels> ch{};
  ch[kRcThrottle] = 0.5;
  b.sim.set_rc(ch, true);
  b.arm_and_balance();
  b.ref.use_rc = true;
  for (int i = 0; i < 300; ++i) b.tick();  // 3 s: the speed has caught up with the stick's ramp
  const double v0 = b.sim.truth().v_mps;
  EXPECT_GT(v0, 0.05);  // driving on the stick
  b.fault(FaultKind::rc_loss);
  b.tick();
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::rc_hold);
  EXPECT_EQ(b.reason(), SafetyReason::rc_link_lost);
  EXPECT_TRUE(b.cmd.motors_enabled);
  // Controlled stop: the reference speed falls by 0.5 m/s^2 x 0.01 s a tick.
  double prev = b.row.ref_v_mps;
  EXPECT_NEAR(prev, v0, 0.1);
  for (int i = 0; i < 20; ++i) {
    b.tick();
    EXPECT_NEAR(prev - b.row.ref_v_mps, 0.005, 1e-9) << i;
    prev = b.row.ref_v_mps;
  }
  for (int i = 0; i < 300; ++i) {
    b.tick();
    ASSERT_TRUE(b.armed()) << i;
    EXPECT_TRUE(b.cmd.motors_enabled);
  }
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::rc_hold);
  EXPECT_EQ(b.reason(), SafetyReason::rc_timeout);
  EXPECT_EQ(b.row.ref_v_mps, 0.0);
  EXPECT_LT(std::abs(b.sim.truth().v_mps), 0.02);  // stopped
  EXPECT_LT(std::abs(b.sim.truth().theta_rad), 0.05);  // and balancing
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

/// Runs `n` ticks expecting the robot up and armed throughout; returns the largest |true theta|.
double stays_up(Bench& b, int n) {
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    b.tick();
    EXPECT_TRUE(b.armed()) << i;
    worst = std::max(worst, std::abs(b.sim.truth().theta_rad));
  }
  return worst;
}

/// Ticks until safety reports `r` (at most `limit`); -1 if it does not.
int ticks_to_reason(Bench& b, SafetyReason r, int limit) {
  for (int i = 1; i <= limit; ++i) {
    b.tick();
    if (b.reason() == r) return i;
  }
  return -1;
}

/// Drives forward at `v` by the velocity reference for `n` ticks.
void drive(Bench& b, double v, int n) {
  b.ref.linear = LinearRef::velocity;
  b.ref.velocity_mps = v;
  for (int i = 0; i < n; ++i) b.tick();
}

TEST(SafetyWithSimulator, FaultFreeBalancingAndDrivingRaiseNoDetection) {
  // Noise on (the Bench's simulator has its sensor errors), seeds 7: balance,
  // drive, turn; no detector may fire (the fault matrix does this for every scenario).
  Bench b;
  b.arm_and_balance();
  std::uint32_t seen = 0;
  for (int i = 0; i < 300; ++i) {
    b.tick();
    seen |= b.row.detected;
  }
  b.ref.linear = LinearRef::velocity;
  b.ref.velocity_mps = 0.3;
  b.ref.turn = TurnRef::rate;
  b.ref.turn_rate_radps = 0.8;
  for (int i = 0; i < 400; ++i) {
    b.tick();
    seen |= b.row.detected;
  }
  EXPECT_EQ(seen, 0u);
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::armed);
  EXPECT_NEAR(b.loop.state().detect.strength[0], 1.0, 0.2);
  EXPECT_NEAR(b.loop.state().detect.strength[1], 1.0, 0.2);
}

TEST(SafetyWithSimulator, EncoderJumpHoldsOnTheOtherEncoderInTheSameTick) {
  Bench b;
  b.arm_and_balance();
  const double phi_before = b.row.estimate.phi_rad;
  b.fault(FaultKind::enc_left_jump, 0.0, 100.0);  // 100 counts = 0.64 rad of wheel
  b.tick();
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
  EXPECT_EQ(b.reason(), SafetyReason::encoder_left_jump);
  EXPECT_TRUE(b.cmd.motors_enabled);
  // The jump never reached the wheel-angle estimate (half of it would be 0.32 rad).
  EXPECT_LT(std::abs(b.row.estimate.phi_rad - phi_before), 0.05);
  EXPECT_LT(stays_up(b, 300), 0.05);
  // Holding on the right encoder: the true wheel angle stays where it was.
  EXPECT_LT(std::abs(b.sim.truth().x_m), 0.05);
  EXPECT_EQ(b.loop.state().est.encoders, 2u);
}

TEST(SafetyWithSimulator, EncoderStuckWhileDrivingHoldsWithinFiveTicks) {
  // At 0.3 m/s a wheel turns 0.075 rad a tick; the stuck sum reaches
  // encoder_stuck_yaw_rad = 0.02 rad of yaw (0.1 rad of wheel) within two ticks.
  Bench b;
  b.arm_and_balance();
  drive(b, 0.3, 150);
  b.fault(FaultKind::enc_right_stuck);
  const int n = ticks_to_reason(b, SafetyReason::encoder_right_stuck, 50);
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 5);
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
  EXPECT_LT(stays_up(b, 300), 0.3);
  EXPECT_LT(std::abs(b.sim.truth().v_mps), 0.03);  // stopped
  EXPECT_EQ(b.loop.state().est.encoders, 1u);
}

TEST(SafetyWithSimulator, UnreadableEncoderWhileDrivingHoldsOnTheOtherInTheSameTick) {
  // One encoder lost (the robot's read error) leaves pitch control: the same
  // reaction as a stuck count, detected in the tick of the first failed read.
  Bench b;
  b.arm_and_balance();
  drive(b, 0.3, 150);
  const double phi_before = b.row.estimate.phi_rad;
  b.unreadable[0] = true;
  b.tick();
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
  EXPECT_EQ(b.reason(), SafetyReason::encoder_left_stuck);
  EXPECT_NE(b.row.detected & reason_bit(SafetyReason::encoder_left_stuck), 0u);
  EXPECT_EQ(b.row.detected & reason_bit(SafetyReason::encoder_right_stuck), 0u);
  EXPECT_EQ(b.row.detected & reason_bit(SafetyReason::encoder_right_jump), 0u);
  EXPECT_TRUE(b.cmd.motors_enabled);
  EXPECT_EQ(b.loop.state().est.encoders, 2u);  // the right encoder alone
  // The wheel angle goes on from the right wheel (0.3 m/s is 0.075 rad a tick).
  EXPECT_LT(std::abs(b.row.estimate.phi_rad - phi_before), 0.2);
  EXPECT_LT(stays_up(b, 300), 0.3);
  EXPECT_LT(std::abs(b.sim.truth().v_mps), 0.03);  // stopped in place
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
}

TEST(SafetyWithSimulator, UnreadableEncoderThatRecoversStaysLatchedUntilDisarmed) {
  Bench b;
  b.arm_and_balance();
  b.unreadable[1] = true;
  b.tick();
  EXPECT_EQ(b.reason(), SafetyReason::encoder_right_stuck);
  b.unreadable[1] = false;  // readable again: still not trusted
  EXPECT_LT(stays_up(b, 200), 0.1);
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
  EXPECT_EQ(b.loop.state().est.encoders, 1u);
}

TEST(SafetyWithSimulator, BothEncodersUnreadableDisarmInTheSameTick) {
  Bench b;
  b.arm_and_balance();
  b.unreadable[1] = true;
  b.tick();
  EXPECT_EQ(b.reason(), SafetyReason::encoder_right_stuck);
  EXPECT_TRUE(b.armed());
  b.unreadable[0] = true;
  EXPECT_EQ(b.ticks_to_disarm(3), 1);
  EXPECT_FALSE(b.cmd.motors_enabled);
  EXPECT_EQ(b.cmd.duty_left, 0.0);
  EXPECT_EQ(b.cmd.duty_right, 0.0);
  b.expect_disarmed_for(SafetyReason::encoders_lost, 10);
}

TEST(SafetyWithSimulator, BothEncodersFaultyDisarm) {
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::enc_left_jump, 0.0, 100.0);
  b.tick();
  EXPECT_EQ(b.reason(), SafetyReason::encoder_left_jump);
  // The right encoder then jumps by more than its motor can turn in a tick.
  b.fault(FaultKind::enc_right_jump, 0.0, 5000.0);
  EXPECT_EQ(b.ticks_to_disarm(3), 1);
  b.expect_disarmed_for(SafetyReason::encoders_lost, 10);
}

TEST(SafetyWithSimulator, DeadMotorIsFoundAndTheOtherWheelBalancesAlone) {
  Bench b;
  b.arm_and_balance();
  drive(b, 0.2, 100);
  b.fault(FaultKind::motor_left_fail);
  const int n = ticks_to_reason(b, SafetyReason::motor_left_dead, 400);
  ASSERT_GT(n, 0);
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
  EXPECT_LT(b.loop.state().detect.strength[0], 0.25);
  // The dead side gets no duty, the other carries the balance.
  b.tick();
  EXPECT_EQ(b.cmd.duty_left, 0.0);
  EXPECT_LT(stays_up(b, 500), 0.3);
}

/// Each controller, each motor dying, seeds 1..`seeds`: `before` (the push,
/// the motor's death and its detection, in an order of its own) on a balancing
/// robot, then 4 s on one wheel: still armed, the body within 0.5 rad.
void expect_upright_on_one_wheel(std::uint64_t seeds, const std::function<void(Bench&, FaultKind, SafetyReason, const std::string&)>& before) {
  for (const ControllerKind ctl : {ControllerKind::pid, ControllerKind::lqr}) {
    for (const auto& [kind, reason] : {std::pair{FaultKind::motor_left_fail, SafetyReason::motor_left_dead},
                                       std::pair{FaultKind::motor_right_fail, SafetyReason::motor_right_dead}}) {
      for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
        Config cfg;
        cfg.control.controller = ctl;
        Bench b(cfg, seed);
        b.arm_and_balance();
        const std::string what = std::string(fault_name(kind)) + " " + std::string(to_string(ctl)) + " seed " + std::to_string(seed);
        before(b, kind, reason, what);
        if (::testing::Test::HasFatalFailure()) return;
        double worst = 0.0;
        for (int i = 0; i < 400 && b.armed(); ++i) {
          b.tick();
          worst = std::max(worst, std::abs(b.sim.truth().theta_rad));
        }
        EXPECT_TRUE(b.armed()) << what << ": " << to_string(b.reason());
        EXPECT_LT(worst, 0.5) << what;
      }
    }
  }
}

TEST(FaultReaction, LqrStaysUprightOnOneWheelWherePidDoes) {
  // A 0.3 N s push with a motor dying at it: the robot rolls on (about
  // 0.6 m/s) before the motor is found dead, then balances on the other wheel
  // alone.
  // The PID holds it; so must the LQR, on either side, over seeds 1-3 (before
  // its references were moved to the robot at the detection, it drove back to
  // where it was pushed from at full duty and tipped over in 4 of these 6 runs).
  expect_upright_on_one_wheel(3, [](Bench& b, FaultKind kind, SafetyReason reason, const std::string& what) {
    b.sim.apply_impulse(0.3);
    b.fault(kind);
    ASSERT_GT(ticks_to_reason(b, reason, 100), 0) << what;
  });
}

TEST(FaultReaction, LqrRidesOutAPushOnOneWheelLongAfterTheMotorDied) {
  // The motor dies while the robot stands, is found, and seconds later a
  // 0.4 N s push comes. On one wheel the LQR holds the speed, not the position:
  // pulling the push's position error back at the two-wheel gain swung the robot
  // in a growing limit cycle of full-duty reversals (yaw +-2.5 rad) until it
  // fell, with the left motor dead in 4 of 6 seeds of
  // `sim --fault motor-left-fail@1 --fault push@5::0.4`, where the PID held.
  expect_upright_on_one_wheel(4, [](Bench& b, FaultKind kind, SafetyReason reason, const std::string& what) {
    b.fault(kind);
    ASSERT_GT(ticks_to_reason(b, reason, 400), 0) << what;
    for (int i = 0; i < 200; ++i) b.tick();
    b.sim.apply_impulse(0.4);
  });
}

TEST(SafetyWithSimulator, WeakMotorIsFoundWhileDrivingAndHolds) {
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::motor_right_weak, 0.0, 0.5);
  b.ref.linear = LinearRef::velocity;
  b.ref.velocity_mps = 0.3;
  b.ref.turn = TurnRef::rate;
  b.ref.turn_rate_radps = 1.0;
  const int n = ticks_to_reason(b, SafetyReason::motor_right_weak, 400);
  ASSERT_GT(n, 0);
  EXPECT_NEAR(b.loop.state().detect.strength[1], 0.5, 0.2);
  EXPECT_EQ(b.loop.state().safety.mode, SafetyMode::fault_hold);
  EXPECT_LT(stays_up(b, 300), 0.3);
}

TEST(SafetyWithSimulator, LowBatteryHoldsThenASpentOneDisarms) {
  // 12 V - 2.6 V = 9.4 V, low-passed with tau = 0.1 s: under battery_low_v = 10.5 V
  // after 0.1 ln(2.6 / 1.1) = 0.086 s, under battery_stop_v = 9.6 V after
  // 0.1 ln(2.6 / 0.2) = 0.256 s.
  Bench b;
  b.arm_and_balance();
  b.fault(FaultKind::battery_sag, 0.0, 2.6);
  const int hold = ticks_to_reason(b, SafetyReason::battery_low_hold, 50);
  EXPECT_GE(hold, 8);
  EXPECT_LE(hold, 10);
  EXPECT_TRUE(b.cmd.motors_enabled);
  const int stop = b.ticks_to_disarm(50);
  EXPECT_GE(hold + stop, 25);
  EXPECT_LE(hold + stop, 27);
  b.expect_disarmed_for(SafetyReason::battery_empty, 10);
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

namespace bb {
namespace {

TEST(SafetyWithSimulator, HealthyMotorsKeepTheirStrengthThroughHardPitching) {
  // Velocity steps back and forth pitch the body hard (theta_dot up to a few
  // rad/s); the momentum observer's mass matrix must then carry the rotors'
  // terms (-kappa J_rot / r theta_dot in p1: docs/model.md), or it reads the
  // pitching as torque the motors did not give.
  Bench b;
  b.arm_and_balance();
  b.ref.linear = LinearRef::velocity;
  double worst = 0.0;
  for (int i = 0; i < 1200; ++i) {
    b.ref.velocity_mps = (i / 150) % 2 ? -0.5 : 0.5;
    b.tick();
    ASSERT_TRUE(b.armed()) << i;
    if (i > 300)
      for (double k : b.loop.state().detect.strength) worst = std::max(worst, std::abs(k - 1.0));
  }
  // Measured: 0.0010 with the rotors' terms, 0.0085 without them.
  EXPECT_LT(worst, 0.004);
}

}  // namespace
}  // namespace bb
