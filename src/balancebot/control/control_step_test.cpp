#include "balancebot/control/control_step.hpp"
#include "balancebot/control/lqr_gain.hpp"
#include "balancebot/control/planar_plant_testing.hpp"

#include "balancebot/control/controller_config.hpp"
#include "balancebot/model/planar_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>
#include <vector>

// GCC pairs the malloc in operator new with the free in operator delete across
// inlining and flags them; they are a matched pair here by construction.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Allocation counter: every global operator new in this test binary counts.
static std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every
// form then allocates with malloc and frees with free, which AddressSanitizer
// requires of a replaced allocator (else: alloc-dealloc-mismatch).
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace bb {
namespace {

using test_support::PlanarPlant;

struct StepLoop {
  explicit StepLoop(const ControllerConfig& cfg) : c(make_control_constants(cfg)), s(make_control_state(c)), plant(cfg) {}
  ControlConstants c;
  ControlState s;
  PlanarPlant plant;
  ControlOutputs row;
  ActuatorCommand cmd;
  ControlReference ref;

  void tick() {
    row = control_step(c, s, plant.sample(), ref);
    cmd = row.command;
    const double u = cmd.motors_enabled ? 0.5 * (cmd.duty_left + cmd.duty_right) : 0.0;
    plant.step(u, c.dt_s);
  }
  /// Holds the robot upright (plant frozen) until calibrated, then arms by command.
  void arm() {
    for (int i = 0; i < c.estimator.bias_samples + 2; ++i) {
      row = control_step(c, s, plant.sample(), ref);
      cmd = row.command;
      plant.t += c.dt_s;
    }
    ref.arm = true;
    tick();
    ref.arm = false;
  }
};

ControllerConfig with_controller(ControllerKind k) {
  ControllerConfig cfg;
  cfg.control.controller = k;
  return cfg;
}

class BothControllers : public ::testing::TestWithParam<ControllerKind> {};

TEST_P(BothControllers, BalancesAndHoldsPositionAfterASmallTilt) {
  StepLoop loop(with_controller(GetParam()));
  loop.arm();
  ASSERT_EQ(loop.s.safety.mode, SafetyMode::soft_start);
  loop.plant.x[kTheta] = 0.05;
  double max_dx = 0.0;
  for (int i = 0; i < 3000; ++i) {
    loop.tick();
    ASSERT_TRUE(is_armed(loop.s.safety.mode)) << "disarmed at tick " << i << ": " << to_string(loop.s.safety.reason);
    if (i > 2000) max_dx = std::max(max_dx, std::abs(loop.plant.x[kPhi] * loop.c.wheel_radius_m));
  }
  EXPECT_EQ(loop.s.safety.mode, SafetyMode::armed);
  EXPECT_LT(std::abs(loop.plant.x[kTheta]), 0.01);
  // The shipped cascade has a lightly damped position mode (0.2 rad/s, damping
  // 0.07: docs/control.md): it holds the body but lets the wheels wander
  // (measured 0.13 m); the LQR holds them within a few millimetres.
  EXPECT_LT(max_dx, GetParam() == ControllerKind::pid ? 0.2 : 0.05);
}

TEST_P(BothControllers, PositionStepSettlesWithoutSteadyStateError) {
  StepLoop loop(with_controller(GetParam()));
  loop.arm();
  loop.ref.linear = LinearRef::position;
  loop.ref.position_m = 0.3;
  for (int i = 0; i < 6000; ++i) loop.tick();
  // The cascade's lightly damped position mode is still ringing out at 60 s
  // (measured 12.6 mm short); the LQR has settled.
  EXPECT_NEAR(loop.plant.x[kPhi] * loop.c.wheel_radius_m, 0.3, GetParam() == ControllerKind::pid ? 0.02 : 0.003);
}

INSTANTIATE_TEST_SUITE_P(Control, BothControllers, ::testing::Values(ControllerKind::pid, ControllerKind::lqr),
                         [](const auto& p) { return p.param == ControllerKind::pid ? "pid" : "lqr"; });

TEST(ControlStep, MakesNoHeapAllocationAcrossThousandsOfSteps) {
  for (ControllerKind kind : {ControllerKind::pid, ControllerKind::lqr}) {
    StepLoop loop(with_controller(kind));
    loop.arm();
    loop.ref.use_rc = false;
    SensorSample in = loop.plant.sample();
    const long before = g_allocations.load();
    for (int i = 0; i < 5000; ++i) {
      in = loop.plant.sample();
      in.rc_valid = (i / 700) % 2 == 0;
      loop.ref.linear = (i / 1000) % 2 ? LinearRef::velocity : LinearRef::position;
      loop.ref.turn = (i / 1500) % 2 ? TurnRef::rate : TurnRef::heading;
      loop.ref.use_rc = i > 4000;
      const ActuatorCommand cmd = control_step(loop.c, loop.s, in, loop.ref).command;
      loop.plant.step(cmd.motors_enabled ? 0.5 * (cmd.duty_left + cmd.duty_right) : 0.0, loop.c.dt_s);
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << (kind == ControllerKind::pid ? "pid" : "lqr");
  }
}

TEST(ControlStep, MakesNoHeapAllocationInLargeAngleRecoveryAndFallPrediction) {
  for (ControllerKind kind : {ControllerKind::pid, ControllerKind::lqr}) {
    long allocations = 0;
    bool engaged = false;
    // engaging the recovery law near the from-rest bound (0.678 rad: docs/model.md), then a certain fall;
    // each released armed from its tilt (the estimate starting there, as after a hand tilts the body)
    for (double tilt : {0.65, -0.65, 1.1}) {
      StepLoop loop(with_controller(kind));
      loop.plant.x = State4(tilt, 0.0, 0.0, 0.0);
      force_armed(loop.c, loop.s);
      const long before = g_allocations.load();
      for (int i = 0; i < 300; ++i) {
        const ControlOutputs o = control_step(loop.c, loop.s, loop.plant.sample(), loop.ref);
        engaged = engaged || o.recovering;
        loop.plant.step(o.command.motors_enabled ? 0.5 * (o.command.duty_left + o.command.duty_right) : 0.0, loop.c.dt_s);
        if (std::abs(loop.plant.x[kTheta]) > 1.45) loop.plant.x = State4(std::copysign(1.45, loop.plant.x[kTheta]), 0.0, 0.0, 0.0);
      }
      allocations += g_allocations.load() - before;
    }
    EXPECT_TRUE(engaged);
    EXPECT_EQ(allocations, 0) << (kind == ControllerKind::pid ? "pid" : "lqr");
  }
}

TEST(ControlStep, StaysDisarmedWithMotorsOffUntilArmed) {
  StepLoop loop(ControllerConfig{});
  for (int i = 0; i < 300; ++i) {
    loop.row = control_step(loop.c, loop.s, loop.plant.sample(), loop.ref);
    const ActuatorCommand cmd = loop.row.command;
    loop.plant.t += 0.01;
    EXPECT_FALSE(cmd.motors_enabled);
    EXPECT_EQ(cmd.duty_left, 0.0);
    EXPECT_EQ(cmd.duty_right, 0.0);
  }
  EXPECT_FALSE(is_armed(loop.row.mode));
  EXPECT_EQ(loop.row.mode, SafetyMode::disarmed);
}

TEST(ControlStep, AnInvalidImuReadingIsAbsentNotNonFinite) {
  // The robot backend marks a failed IMU read invalid and fills it with NaN:
  // the stale timeout decides (sensor_timeout_s, after the bridge), not the
  // non-finite check. A reading marked valid that is NaN disarms once the
  // bridge (safety.imu_bridge_s) is spent.
  for (const bool marked_invalid : {true, false}) {
    StepLoop loop(ControllerConfig{});
    loop.arm();
    for (int i = 0; i < 100; ++i) loop.tick();
    ASSERT_TRUE(is_armed(loop.row.mode));
    const int bridge = loop.c.safety.bridge_ticks;
    const int stale_ticks = std::max(loop.c.safety.stale_ticks, bridge);
    int disarmed_at = -1;
    for (int k = 0; k < 3 * stale_ticks + 5 && disarmed_at < 0; ++k) {
      SensorSample s = loop.plant.sample();
      s.imu_valid = !marked_invalid;
      s.gyro_radps.fill(std::nan(""));
      s.accel_mps2.fill(std::nan(""));
      loop.row = control_step(loop.c, loop.s, s, loop.ref);
      loop.plant.step(0.0, loop.c.dt_s);
      if (!is_armed(loop.row.mode)) disarmed_at = k;
    }
    if (marked_invalid) {
      EXPECT_EQ(loop.row.reason, SafetyReason::imu_stale);
      EXPECT_EQ(disarmed_at, stale_ticks);
    } else {
      EXPECT_EQ(loop.row.reason, SafetyReason::sensor_nonfinite);
      EXPECT_EQ(disarmed_at, bridge);
    }
    EXPECT_FALSE(loop.row.command.motors_enabled);
  }
}

/// Balancing for a second after arming, then `gap` ticks whose IMU reading is
/// NaN (`nan`) or missing, then `after` good ticks (or until disarmed).
struct GapRun {
  StepLoop loop;
  std::vector<ControlOutputs> gap_rows;
  int armed_after = 0;  ///< good ticks after the gap still armed
  GapRun(const ControllerConfig& cfg, int gap, bool nan, int after) : loop(cfg) {
    loop.arm();
    for (int i = 0; i < 100; ++i) loop.tick();
    for (int k = 0; k < gap && is_armed(loop.row.mode); ++k) {
      SensorSample s = loop.plant.sample();
      if (nan) s.gyro_radps[1] = std::nan("");
      s.imu_valid = nan;  // NaN marked valid (a corrupt driver), or missing
      loop.row = control_step(loop.c, loop.s, s, loop.ref);
      gap_rows.push_back(loop.row);
      const double u = loop.row.command.motors_enabled ? 0.5 * (loop.row.command.duty_left + loop.row.command.duty_right) : 0.0;
      loop.plant.step(u, loop.c.dt_s);
    }
    for (int i = 0; i < after && is_armed(loop.row.mode); ++i) {
      loop.tick();
      ++armed_after;
    }
  }
};

TEST(ControlStep, OneNanImuSampleIsBridgedAndLogged) {
  // One non-finite reading is bridged by the model, flagged in the tick's
  // warnings, and the robot balances on.
  GapRun r(ControllerConfig{}, 1, true, 300);
  ASSERT_EQ(r.gap_rows.size(), 1u);
  EXPECT_TRUE(is_armed(r.gap_rows[0].mode)) << to_string(r.gap_rows[0].reason);
  EXPECT_TRUE(r.gap_rows[0].warnings & kWarnImuBridged);
  EXPECT_EQ(r.armed_after, 300);
  EXPECT_FALSE(r.loop.row.warnings & kWarnImuBridged);  // the next good reading ends it
  EXPECT_LT(std::abs(r.loop.plant.x[kTheta]), 0.05);
}

TEST(ControlStep, AThirtyMillisecondImuGapIsBridgedAndALongerOneDisarms) {
  // safety.imu_bridge_s = 0.03 s: three missing (or NaN) readings ride
  // through; a fourth disarms (imu_stale, sensor_nonfinite).
  for (const bool nan : {false, true}) {
    GapRun three(ControllerConfig{}, 3, nan, 300);
    EXPECT_EQ(three.armed_after, 300) << "nan " << nan;
    for (const ControlOutputs& o : three.gap_rows) EXPECT_TRUE(o.warnings & kWarnImuBridged) << "nan " << nan;
    GapRun four(ControllerConfig{}, 4, nan, 10);
    ASSERT_EQ(four.gap_rows.size(), 4u);
    EXPECT_TRUE(is_armed(four.gap_rows[2].mode));
    EXPECT_FALSE(is_armed(four.gap_rows[3].mode));
    EXPECT_EQ(four.gap_rows[3].reason, nan ? SafetyReason::sensor_nonfinite : SafetyReason::imu_stale);
    EXPECT_FALSE(four.gap_rows[3].warnings & kWarnImuBridged);
  }
}

TEST(ControlStep, ABridgeOfZeroDisarmsOnTheFirstNonFiniteReading) {
  ControllerConfig cfg;
  cfg.safety.imu_bridge_s = 0.0;
  GapRun r(cfg, 1, true, 10);
  ASSERT_EQ(r.gap_rows.size(), 1u);
  EXPECT_EQ(r.gap_rows[0].reason, SafetyReason::sensor_nonfinite);
  EXPECT_FALSE(r.gap_rows[0].command.motors_enabled);
}

TEST(ControlStep, ABridgedGapFollowsTheBodyFromTheModel) {
  // The body falling forward at 0.6 rad/s when the IMU goes: over three
  // ticks the model (with the duty that catches it) predicts the body angle
  // and rate much closer to the truth than holding the last rate.
  StepLoop loop(ControllerConfig{});
  loop.arm();
  for (int i = 0; i < 100; ++i) loop.tick();
  loop.plant.x[kThetaDot] += 0.6;
  for (int i = 0; i < 5; ++i) loop.tick();
  const double theta0 = loop.row.estimate.theta_rad, rate0 = loop.row.estimate.theta_dot_radps;
  State4 truth = loop.plant.x;  // the body when the last bridged reading was due
  for (int k = 0; k < 3; ++k) {
    truth = loop.plant.x;
    SensorSample s = loop.plant.sample();
    s.imu_valid = false;
    loop.row = control_step(loop.c, loop.s, s, loop.ref);
    ASSERT_TRUE(loop.row.warnings & kWarnImuBridged);
    loop.plant.step(0.5 * (loop.row.command.duty_left + loop.row.command.duty_right), loop.c.dt_s);
  }
  const double held_theta = theta0 + 3 * loop.c.dt_s * rate0;
  EXPECT_LT(std::abs(loop.row.estimate.theta_rad - truth[kTheta]), 0.5 * std::abs(held_theta - truth[kTheta]));
  EXPECT_LT(std::abs(loop.row.estimate.theta_dot_radps - truth[kThetaDot]), 0.5 * std::abs(rate0 - truth[kThetaDot]));
}

TEST(LqrGain, ComesFromTheConfigurationAndNbarEqualsKphi) {
  // Different weights give a different K (nothing hard-coded); N̄ = K_phi because
  // phi is a pure integrator of the model (u = -K (x - [0 0 r 0]')).
  ControllerConfig cfg;
  const LqrDesign a = upright_lqr(cfg.robot, cfg.motors, cfg.control);
  cfg.control.lqr.q(kPhi, kPhi) = 10.0;
  const LqrDesign b = upright_lqr(cfg.robot, cfg.motors, cfg.control);
  EXPECT_GT(std::abs(a.K(kPhi) - b.K(kPhi)), 0.1);
  EXPECT_NEAR(a.nbar, a.K(kPhi), 1e-9 * std::abs(a.K(kPhi)));
  EXPECT_NEAR(b.nbar, b.K(kPhi), 1e-9 * std::abs(b.K(kPhi)));
  // Sign: a forward lean (theta > 0) is caught by forward duty, u = -K x > 0.
  EXPECT_LT(a.K(kTheta), 0.0);
  // The control step runs exactly this gain.
  const ControlConstants c = make_control_constants(cfg);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(c.lqr_k[static_cast<std::size_t>(i)], b.K(i));
}

TEST(ControlStep, RcStickDeadZoneAndScaling) {
  EXPECT_EQ(rc_stick(0.04, 0.05), 0.0);
  EXPECT_NEAR(rc_stick(0.525, 0.05), 0.5, 1e-12);  // (0.525 - 0.05)/0.95 = 0.5
  EXPECT_NEAR(rc_stick(-1.0, 0.05), -1.0, 1e-12);
  EXPECT_EQ(rc_stick(3.0, 0.05), 1.0);
  EXPECT_EQ(rc_stick(std::nan(""), 0.05), 0.0);
}

TEST(ControlStep, MixingTurnsCounterClockwiseForPositiveHeadingErrorAndCompensatesBattery) {
  // Standing still armed, ask for heading +0.5 rad: u3 > 0, right duty above left.
  ControllerConfig cfg;
  StepLoop loop(cfg);
  loop.arm();
  loop.ref.turn = TurnRef::heading;
  loop.ref.heading_rad = 0.5;
  loop.tick();
  EXPECT_GT(loop.row.u_turn, 0.0);
  EXPECT_GT(loop.cmd.duty_right - loop.cmd.duty_left, 0.0);
  // eq. 32 and compensation: left = (u1 - u3) V_nom / V_batt.
  EXPECT_NEAR(loop.cmd.duty_left, (loop.row.u_balance - loop.row.u_turn) * 12.0 / 12.0, 1e-12);
  loop.plant.battery_v = 11.0;
  loop.tick();
  EXPECT_NEAR(loop.cmd.duty_right, (loop.row.u_balance + loop.row.u_turn) * 12.0 / 11.0, 1e-12);
}

TEST(ControlStep, MotorPolarityFlipsTheCommandSent) {
  ControllerConfig cfg;
  cfg.motors.left.motor_polarity = -1;
  StepLoop loop(cfg);
  loop.arm();
  loop.plant.x[kTheta] = 0.05;
  loop.tick();
  loop.tick();
  EXPECT_NEAR(loop.cmd.duty_left, -(loop.row.u_balance - loop.row.u_turn), 1e-12);
  EXPECT_NEAR(loop.cmd.duty_right, loop.row.u_balance + loop.row.u_turn, 1e-12);
}

}  // namespace
}  // namespace bb
