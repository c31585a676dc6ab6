// The safety thresholds tested on both sides of their configured values: the
// tip-over fault trips just past control.limits.tip_angle_rad and not just
// below it; the IMU timeout, a stuck IMU, saturation and disagreement fire on
// the first tick past their times and not a tick earlier. Every expectation is
// computed from the configured parameters, so a change of a default keeps these
// tests meaningful.
#include "balancebot/control/control_step.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/hal/backend.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <stdexcept>
#include <string>

namespace bb {
namespace {

/// Inputs of a healthy, upright robot.
SafetyInputs healthy() {
  SafetyInputs in;
  in.bias_ready = true;
  in.battery_v = 12.0;
  return in;
}

SafetyState armed_state() {
  SafetyState s;
  s.mode = SafetyMode::armed;
  s.reason = SafetyReason::soft_start_done;
  return s;
}

/// Ticks of the control period in `seconds`, as the documentation states them.
int ticks_of(double seconds, double dt) { return static_cast<int>(std::lround(seconds / dt)); }

TEST(SafetyThresholds, TipOverTripsJustPastTheConfiguredAngleAndNotJustBelowIt) {
  for (double tip : {LimitParams{}.tip_angle_rad, 0.5, 1.2}) {
    LimitParams limits;
    limits.tip_angle_rad = tip;
    const SafetyConstants c = make_safety_constants(SafetyParams{}, limits, 0.01);
    for (double sign : {1.0, -1.0}) {
      // Just below: armed for as long as it lasts (well short of the other faults' times).
      SafetyState s = armed_state();
      SafetyInputs in = healthy();
      in.theta_rad = sign * (tip - 1e-3);
      in.theta_accel_rad = in.theta_rad;
      for (int k = 0; k < 20; ++k) {
        const SafetyDecision d = safety_update(c, s, in);
        ASSERT_TRUE(d.motors_enabled) << "tip " << tip << " sign " << sign << " tick " << k << ": " << to_string(s.reason);
      }
      EXPECT_EQ(s.mode, SafetyMode::armed);
      // Just past: disarmed on that very tick, for tip-over.
      in.theta_rad = sign * (tip + 1e-3);
      in.theta_accel_rad = in.theta_rad;
      const SafetyDecision d = safety_update(c, s, in);
      EXPECT_FALSE(d.motors_enabled) << "tip " << tip << " sign " << sign;
      EXPECT_EQ(s.mode, SafetyMode::disarmed);
      EXPECT_EQ(s.reason, SafetyReason::tip_over) << to_string(s.reason);
    }
  }
}

TEST(SafetyThresholds, ImuTimeoutFiresOnTheFirstTickPastTheTimeoutNotEarlier) {
  // "No fresh IMU sample for longer than sensor_timeout_s" (and than the IMU
  // bridge, imu_bridge_s): with n = max(timeout, bridge) / dt ticks, n stale
  // ticks are tolerated and the (n+1)-th disarms.
  for (double timeout : {SafetyParams{}.sensor_timeout_s, 0.02, 0.08}) {
    SafetyParams p;
    p.sensor_timeout_s = timeout;
    const double dt = 0.01;
    const SafetyConstants c = make_safety_constants(p, LimitParams{}, dt);
    const int n = std::max(ticks_of(timeout, dt), c.bridge_ticks);
    ASSERT_GE(n, 1);
    SafetyState s = armed_state();
    SafetyInputs in = healthy();
    in.imu_fresh = false;
    for (int k = 1; k <= n; ++k) {
      safety_update(c, s, in);
      ASSERT_EQ(s.mode, SafetyMode::armed) << "timeout " << timeout << " s: disarmed after only " << k << " stale ticks";
    }
    safety_update(c, s, in);
    EXPECT_EQ(s.mode, SafetyMode::disarmed) << "timeout " << timeout << " s: still armed after " << n + 1 << " stale ticks";
    EXPECT_EQ(s.reason, SafetyReason::imu_stale) << to_string(s.reason);
    // A fresh sample resets the count: n stale ticks after it are tolerated again.
    SafetyState s2 = armed_state();
    for (int k = 0; k < n; ++k) safety_update(c, s2, in);
    SafetyInputs fresh = healthy();
    safety_update(c, s2, fresh);
    for (int k = 0; k < n; ++k) safety_update(c, s2, in);
    EXPECT_EQ(s2.mode, SafetyMode::armed) << "timeout " << timeout;
  }
}

TEST(SafetyThresholds, StuckImuSaturationAndDisagreementFireOnTheFirstTickPastTheirTimesNotEarlier) {
  // Each timed fault: n = time / dt ticks of the condition are tolerated, the
  // (n+1)-th disarms with the fault's reason; n ticks, one good tick, n ticks
  // again stay armed (the count starts over).
  struct Case {
    const char* name;
    SafetyReason reason;
    double SafetyParams::*time;
    void (*bad)(SafetyInputs&, const SafetyParams&);
  };
  const Case cases[] = {
      {"imu_stuck", SafetyReason::imu_stuck, &SafetyParams::stuck_time_s, [](SafetyInputs& in, const SafetyParams&) { in.imu_repeated = true; }},
      {"saturated", SafetyReason::saturated, &SafetyParams::saturation_time_s,
       [](SafetyInputs& in, const SafetyParams&) { in.inner_saturated = true; }},
      {"estimate_disagrees", SafetyReason::estimate_disagrees, &SafetyParams::disagree_time_s,
       [](SafetyInputs& in, const SafetyParams& p) { in.theta_accel_rad = in.theta_rad + p.disagree_angle_rad + 1e-3; }},
  };
  const double dt = 0.01;
  for (const Case& k : cases) {
    for (double scale : {1.0, 2.0, 3.0}) {
      SafetyParams p;
      p.*k.time = scale * (SafetyParams{}.*k.time);
      const SafetyConstants c = make_safety_constants(p, LimitParams{}, dt);
      const int n = ticks_of(p.*k.time, dt);
      ASSERT_GE(n, 1) << k.name;
      SafetyInputs bad = healthy();
      k.bad(bad, p);
      SafetyState s = armed_state();
      for (int i = 1; i <= n; ++i) {
        safety_update(c, s, bad);
        ASSERT_EQ(s.mode, SafetyMode::armed) << k.name << " x" << scale << ": disarmed after only " << i << " of " << n << " ticks";
      }
      safety_update(c, s, bad);
      EXPECT_EQ(s.mode, SafetyMode::disarmed) << k.name << " x" << scale << ": still armed after " << n + 1 << " ticks";
      EXPECT_EQ(s.reason, k.reason) << k.name << ": " << to_string(s.reason);
      SafetyState s2 = armed_state();
      for (int i = 0; i < n; ++i) safety_update(c, s2, bad);
      safety_update(c, s2, healthy());
      for (int i = 0; i < n; ++i) safety_update(c, s2, bad);
      EXPECT_EQ(s2.mode, SafetyMode::armed) << k.name << " x" << scale << ": the count did not start over";
    }
  }
}

// 3e7 s at 100 Hz is 3e9 ticks: an int cast wrapped it to one tick, so a
// 30 ms IMU gap disarmed. The conversion refuses what it cannot hold.
TEST(SafetyThresholds, AHugeTimeoutIsRefusedNeverOneTick) {
  SafetyParams p;
  p.sensor_timeout_s = 3e7;
  try {
    (void)make_safety_constants(p, LimitParams{}, 0.01);
    FAIL() << "3e9 ticks taken";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("safety.sensor_timeout_s = 3e+07 s"), std::string::npos) << e.what();
  }
  p.sensor_timeout_s = 3600.0;  // the configuration's bound: 360000 ticks
  EXPECT_EQ(make_safety_constants(p, LimitParams{}, 0.01).stale_ticks, 360000);
  EXPECT_EQ(seconds_to_ticks(0.004, 0.01, "x"), 1);  // at least one
  EXPECT_THROW((void)seconds_to_ticks(std::nan(""), 0.01, "x"), std::out_of_range);
  EXPECT_THROW((void)seconds_to_ticks(1.0, 0.0, "x"), std::out_of_range);
}

TEST(SafetyThresholds, PickUpCountsOnlyPastTheLyingAngleAndBelowTheUprightAngle) {
  // Pick-up: |theta| > lying angle for lying_ticks, then |theta| < upright angle for
  // upright_ticks. Each angle tested on both sides; the tick of arming is exact.
  const SafetyParams p;
  const SafetyConstants c = make_safety_constants(p, LimitParams{}, 0.01);
  ASSERT_GE(c.upright_ticks, 2);
  auto feed = [&](SafetyState& s, double theta, int ticks) {
    SafetyInputs in = healthy();
    in.theta_rad = theta;
    in.theta_accel_rad = theta;
    bool armed = false;
    for (int k = 0; k < ticks && !armed; ++k) armed = safety_update(c, s, in).just_armed;
    return armed;
  };
  // Lying just short of the lying angle, however long: the upright phase never arms.
  {
    SafetyState s;
    EXPECT_FALSE(feed(s, p.pickup_lying_angle_rad - 1e-3, 5 * c.lying_ticks));
    EXPECT_FALSE(feed(s, 0.0, 5 * c.upright_ticks));
    EXPECT_EQ(s.mode, SafetyMode::disarmed);
  }
  // Lying just past it, then held just above the upright angle for a long time:
  // that time does not count, so once below it the full upright time is needed again.
  for (double sign : {1.0, -1.0}) {
    SafetyState s;
    EXPECT_FALSE(feed(s, sign * (p.pickup_lying_angle_rad + 1e-3), c.lying_ticks));
    EXPECT_FALSE(feed(s, sign * (p.pickup_upright_angle_rad + 1e-3), 3 * c.upright_ticks));
    EXPECT_EQ(s.mode, SafetyMode::disarmed);
    EXPECT_FALSE(feed(s, sign * (p.pickup_upright_angle_rad - 1e-3), c.upright_ticks - 1)) << "armed too early, sign " << sign;
    EXPECT_TRUE(feed(s, sign * (p.pickup_upright_angle_rad - 1e-3), 1)) << "sign " << sign;
    EXPECT_TRUE(is_armed(s.mode));
    EXPECT_EQ(s.reason, SafetyReason::picked_up);
  }
}

/// The whole control step fed synthetic IMU samples: a robot held by hand and
/// tilted slowly (gyro and accelerometer consistent, so the complementary filter
/// tracks the angle exactly), armed by command at upright.
struct HeldRobot {
  explicit HeldRobot(ControllerConfig cfg) : cfg_(cfg), c(make_control_constants(cfg)), s(make_control_state(c)) {}
  ControllerConfig cfg_;
  ControlConstants c;
  ControlState s;
  ControlOutputs out;
  double t = 0.0, theta = 0.0;
  int k = 0;

  SensorSample sample(double theta_rate) const {
    SensorSample in;
    in.t_s = t;
    const double g = cfg_.robot.gravity_mps2;
    // A little "noise" so that no two IMU samples are bit-identical (stuck check).
    in.gyro_radps = {1e-5 * std::sin(37.0 * k), theta_rate, 1e-5 * std::cos(41.0 * k)};
    in.accel_mps2 = {-g * std::sin(theta), 0.0, g * std::cos(theta)};
    in.battery_v = 12.0;
    return in;
  }
  void tick(double theta_rate, bool imu_ok = true) {
    ++k;
    t += c.dt_s;
    theta += theta_rate * c.dt_s;
    SensorSample in = sample(theta_rate);
    in.imu_valid = imu_ok;
    ControlReference ref;
    ref.arm = arm;
    out = control_step(c, s, in, ref);
  }
  void arm_upright() {
    for (int i = 0; i < c.estimator.bias_samples + 5; ++i) tick(0.0);
    arm = true;
    tick(0.0);
    arm = false;
    for (int i = 0; i < c.safety.soft_start_ticks + 5; ++i) tick(0.0);
    ASSERT_EQ(s.safety.mode, SafetyMode::armed) << to_string(s.safety.reason);
  }
  bool arm = false;
};

ControllerConfig tolerant_config() {
  // Held at a large angle the balance loop saturates and the estimate lags the
  // low-passed accelerometer angle: give those faults time enough not to interfere.
  ControllerConfig cfg;
  cfg.safety.saturation_time_s = 20.0;
  cfg.safety.disagree_time_s = 20.0;
  // Held still past the from-rest recovery bound the fall prediction would
  // disarm first (recovery_test.cpp tests it): here only the angle decides.
  cfg.control.recovery.predict_fall = false;
  return cfg;
}

TEST(SafetyThresholds, ControlStepTipsOverPastTheConfiguredAngleNotBelow) {
  const ControllerConfig cfg = tolerant_config();
  const double tip = cfg.control.limits.tip_angle_rad;
  const double margin = 0.01;
  for (double sign : {1.0, -1.0}) {
    // Tilted to just below the tip angle over 2 s and held there for 1 s: stays armed.
    HeldRobot below(cfg);
    below.arm_upright();
    const int ramp = 200;
    const double rate = sign * (tip - margin) / (ramp * below.c.dt_s);
    for (int i = 0; i < ramp; ++i) below.tick(rate);
    for (int i = 0; i < 100; ++i) below.tick(0.0);
    EXPECT_NEAR(below.out.estimate.theta_rad, sign * (tip - margin), 2e-3);
    EXPECT_EQ(below.s.safety.mode, SafetyMode::armed) << "sign " << sign << ": " << to_string(below.s.safety.reason);
    // Tilted the same way on past it: disarmed for tip-over within a tick of
    // crossing the angle (the estimate is the held angle to within 2 mrad).
    HeldRobot past(cfg);
    past.arm_upright();
    int crossed = -1, disarmed = -1;
    for (int i = 0; i < ramp + 50 && disarmed < 0; ++i) {
      past.tick(rate);
      if (crossed < 0 && std::abs(past.theta) > tip) crossed = i;
      if (!is_armed(past.s.safety.mode)) disarmed = i;
    }
    ASSERT_GE(crossed, 0);
    ASSERT_GE(disarmed, 0) << "sign " << sign << ": never tripped";
    EXPECT_EQ(past.s.safety.reason, SafetyReason::tip_over) << to_string(past.s.safety.reason);
    EXPECT_LE(std::abs(disarmed - crossed), 1) << "crossed at tick " << crossed << ", disarmed at " << disarmed;
    EXPECT_FALSE(past.out.command.motors_enabled);
  }
}

TEST(SafetyThresholds, ControlStepImuTimeoutAtItsTick) {
  // imu_valid false from one tick on: the (n+1)-th such tick disarms, n = max(timeout, bridge) / dt.
  for (double timeout : {ControllerConfig{}.safety.sensor_timeout_s, 0.1}) {
    ControllerConfig cfg;
    cfg.safety.sensor_timeout_s = timeout;
    HeldRobot r(cfg);
    r.arm_upright();
    const int n = std::max(ticks_of(timeout, r.c.dt_s), r.c.safety.bridge_ticks);
    for (int i = 1; i <= n; ++i) {
      r.tick(0.0, false);
      ASSERT_TRUE(r.out.command.motors_enabled) << "timeout " << timeout << ": disarmed after " << i << " stale ticks";
    }
    r.tick(0.0, false);
    EXPECT_FALSE(r.out.command.motors_enabled) << "timeout " << timeout;
    EXPECT_EQ(r.s.safety.reason, SafetyReason::imu_stale) << to_string(r.s.safety.reason);
  }
}

TEST(SafetyThresholds, ControlStepTreatsARepeatedTimeStampAsStale) {
  // A sample whose time stamp does not advance is not fresh, valid or not.
  ControllerConfig cfg;
  HeldRobot r(cfg);
  r.arm_upright();
  const int n = std::max(ticks_of(cfg.safety.sensor_timeout_s, r.c.dt_s), r.c.safety.bridge_ticks);
  const double t_frozen = r.t;
  for (int i = 1; i <= n + 1; ++i) {
    r.t = t_frozen - r.c.dt_s;  // tick() adds dt back: the same stamp every tick
    r.tick(0.0);
    if (i <= n) {
      ASSERT_TRUE(r.out.command.motors_enabled) << i;
    }
  }
  EXPECT_FALSE(r.out.command.motors_enabled);
  EXPECT_EQ(r.s.safety.reason, SafetyReason::imu_stale) << to_string(r.s.safety.reason);
}

}  // namespace
}  // namespace bb
