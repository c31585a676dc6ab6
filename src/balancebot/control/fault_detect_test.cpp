// The fault detectors' thresholds and filters tested on their documented values
// (docs/safety.md): the battery's first-order low-pass, the encoders' speed
// bound on both sides, and the motor detections' persistence to the tick.
// Every expectation is computed from the configured parameters.
#include "balancebot/control/fault_detect.hpp"

#include "balancebot/control/safety_params.hpp"
#include "balancebot/model/robot_params.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace bb {
namespace {

constexpr double kDt = 0.01;

FaultDetectConstants constants(const SafetyParams& p = SafetyParams{}, const MotorPair& motors = MotorPair{}) {
  return make_fault_detect_constants(p, RobotParams{}, motors, kDt);
}

SensorSample still(double battery_v = 12.0) {
  SensorSample x;
  x.battery_v = battery_v;
  x.accel_mps2 = {0.0, 0.0, 9.81};
  return x;
}

FaultDetectInputs active(const SensorSample& x) {
  FaultDetectInputs in;
  in.sample = &x;
  in.active = true;
  return in;
}

TEST(FaultDetect, BatteryIsAFirstOrderLowPassWithTheConfiguredTimeConstant) {
  for (double tau : {SafetyParams{}.battery_filter_s, 0.05, 0.5}) {
    SafetyParams p;
    p.battery_filter_s = tau;
    const FaultDetectConstants c = constants(p);
    FaultDetectState s;
    SensorSample x = still(12.0);
    FaultDetectInputs in = active(x);
    fault_detect_update(c, s, in);
    EXPECT_EQ(s.battery_v, 12.0) << "the first reading starts the filter";
    // A step to 10 V: after k ticks 10 + 2 exp(-k dt / tau), whether armed or not.
    x.battery_v = 10.0;
    const int n = static_cast<int>(std::lround(3.0 * tau / kDt));
    for (int k = 1; k <= n; ++k) {
      in.active = k % 2 == 0;
      fault_detect_update(c, s, in);
      ASSERT_NEAR(s.battery_v, 10.0 + 2.0 * std::exp(-k * kDt / tau), 1e-9) << "tau " << tau << " tick " << k;
    }
    // A one-tick drop to 0 V moves the filter by (1 - exp(-dt / tau)) of the drop only.
    const double before = s.battery_v;
    x.battery_v = 0.0;
    fault_detect_update(c, s, in);
    EXPECT_NEAR(s.battery_v, before * std::exp(-kDt / tau), 1e-9) << "tau " << tau;
    EXPECT_GT(s.battery_v, 0.5 * before) << "a glitch must not pass through";
  }
}

TEST(FaultDetect, EncoderSpeedBoundIsTheMarginTimesTheNoLoadSpeedNotMore) {
  // Both wheels turning alike (no yaw disagreement), the body still: a count
  // change of n counts per tick is a jump exactly when n count_rad / dt exceeds
  // encoder_speed_margin x the no-load speed at max(battery, nominal voltage).
  for (double battery : {12.0, 14.0, 8.0}) {
    for (int pol : {1, -1}) {
      MotorPair motors;
      motors.right.encoder_polarity = pol;
      const SafetyParams p;
      const FaultDetectConstants c = constants(p, motors);
      const double slower = std::min(motors.left.no_load_speed_radps * std::max(battery, motors.left.nominal_voltage_v) /
                                         motors.left.nominal_voltage_v,
                                     motors.right.no_load_speed_radps * std::max(battery, motors.right.nominal_voltage_v) /
                                         motors.right.nominal_voltage_v);
      const double faster = std::max(motors.left.no_load_speed_radps * std::max(battery, motors.left.nominal_voltage_v) /
                                         motors.left.nominal_voltage_v,
                                     motors.right.no_load_speed_radps * std::max(battery, motors.right.nominal_voltage_v) /
                                         motors.right.nominal_voltage_v);
      const double per_count = 2.0 * std::numbers::pi / RobotParams{}.encoder_counts_per_rev;
      // The fastest count change within both wheels' bounds, and the slowest beyond both.
      const auto within = static_cast<std::int64_t>(std::floor(p.encoder_speed_margin * slower * kDt / per_count));
      const auto beyond = static_cast<std::int64_t>(std::floor(p.encoder_speed_margin * faster * kDt / per_count)) + 1;
      ASSERT_GT(within, 1);
      for (const auto& [n, jump] : {std::pair{within, false}, std::pair{beyond, true}}) {
        FaultDetectState s;
        SensorSample x = still(battery);
        FaultDetectInputs in = active(x);
        fault_detect_update(c, s, in);  // the first tick only remembers
        x.enc_left = n;
        x.enc_right = pol * n;
        fault_detect_update(c, s, in);
        EXPECT_EQ(s.enc_jump[0], jump) << "battery " << battery << " V, " << n << " counts in a tick (left)";
        EXPECT_EQ(s.enc_jump[1], jump) << "battery " << battery << " V, " << n << " counts in a tick (right)";
        EXPECT_FALSE(s.enc_stuck[0] || s.enc_stuck[1]);
      }
    }
  }
}

TEST(FaultDetect, DeadAndWeakMotorsLatchOnTheTickTheirPersistTimeIsReached) {
  // Full duty on the left motor while the wheels do not turn: the observer sees
  // none of its torque, in the forward and the yaw channel alike, so the left
  // motor's strength estimate falls to 0, below the weak and the dead
  // thresholds; the right motor, not driven, is not judged. The detection
  // latches on the tick the estimate has been below for motor_persist_s
  // (persist / dt ticks, counting the first), not a tick later or earlier.
  for (double persist : {SafetyParams{}.motor_persist_s, 0.05, 0.1}) {
    SafetyParams p;
    p.motor_persist_s = persist;
    const FaultDetectConstants c = constants(p);
    const int n = static_cast<int>(std::lround(persist / kDt));
    FaultDetectState s;
    SensorSample x = still(12.0);
    FaultDetectInputs in = active(x);
    in.duty_forward = {1.0, 0.0};
    in.motors_were_enabled = true;
    int first_dead = -1, first_weak = -1;
    int latched_dead = -1, latched_weak = -1;
    std::size_t wheel = 2;
    for (int k = 0; k < 400 && latched_dead < 0; ++k) {
      fault_detect_update(c, s, in);
      for (std::size_t i = 0; i < 2; ++i) {
        if (s.dead_ticks[i] == 1 && first_dead < 0) first_dead = k, wheel = i;
        if (s.weak_ticks[i] == 1 && first_weak < 0) first_weak = k;
      }
      if (wheel < 2) {
        if (s.motor_weak[wheel] && latched_weak < 0) latched_weak = k;
        if (s.motor_dead[wheel] && latched_dead < 0) latched_dead = k;
        // Counted on consecutive ticks from the first.
        if (latched_dead < 0 && first_dead >= 0) {
          ASSERT_EQ(s.dead_ticks[wheel], k - first_dead + 1) << "tick " << k;
        }
      }
    }
    ASSERT_EQ(wheel, 0u) << "persist " << persist << ": the left motor's estimate did not fall below the dead strength";
    ASSERT_GE(first_weak, 0);
    EXPECT_EQ(latched_dead - first_dead + 1, n) << "persist " << persist << " s";
    EXPECT_EQ(latched_weak - first_weak + 1, n) << "persist " << persist << " s";
    EXPECT_FALSE(s.motor_dead[1] || s.motor_weak[1]) << "the right motor is not at fault";
    EXPECT_LT(s.strength[0], p.motor_dead_strength);
  }
}

}  // namespace
}  // namespace bb
