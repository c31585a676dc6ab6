// The cross-key rules of the configuration tested on both sides (issue 16): a
// value at the limit is refused with the key and the rule named, a value just
// inside it loads.
#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace bb {
namespace {

/// The issues of loading the seed robot with `overrides` (empty: it loaded).
std::vector<ConfigIssue> issues_with(const std::vector<std::string>& overrides) {
  try {
    (void)load_config("", overrides);
  } catch (const ConfigError& e) {
    return e.issues();
  }
  return {};
}

std::string all(const std::vector<ConfigIssue>& issues) {
  std::string s;
  for (const auto& i : issues) s += i.str() + "\n";
  return s;
}

void expect_only(const std::vector<ConfigIssue>& issues, const std::string& key, const std::string& reason) {
  ASSERT_EQ(issues.size(), 1u) << all(issues);
  EXPECT_EQ(issues[0].key, key) << all(issues);
  EXPECT_NE(issues[0].reason.find(reason), std::string::npos) << all(issues);
}

TEST(ConfigRules, PickUpUprightAngleMustBeBelowTheTipAngle) {
  // The lying angle is raised out of the way so that only the tip rule applies.
  const std::string lying = "safety.pickup_lying_angle_rad=1.5";
  expect_only(issues_with({lying, "control.limits.tip_angle_rad=0.3", "safety.pickup_upright_angle_rad=0.3"}),
              "safety.pickup_upright_angle_rad", "must be below control.limits.tip_angle_rad (0.3)");
  expect_only(issues_with({lying, "control.limits.tip_angle_rad=0.3", "safety.pickup_upright_angle_rad=0.4"}),
              "safety.pickup_upright_angle_rad", "must be below control.limits.tip_angle_rad");
  EXPECT_TRUE(issues_with({lying, "control.limits.tip_angle_rad=0.3", "safety.pickup_upright_angle_rad=0.29"}).empty())
      << all(issues_with({lying, "control.limits.tip_angle_rad=0.3", "safety.pickup_upright_angle_rad=0.29"}));
}

TEST(ConfigRules, PickUpUprightAngleMustBeBelowTheLyingAngle) {
  expect_only(issues_with({"safety.pickup_lying_angle_rad=0.4", "safety.pickup_upright_angle_rad=0.4"}),
              "safety.pickup_upright_angle_rad", "must be below safety.pickup_lying_angle_rad (0.4)");
  EXPECT_TRUE(issues_with({"safety.pickup_lying_angle_rad=0.4", "safety.pickup_upright_angle_rad=0.39"}).empty());
}

TEST(ConfigRules, BatteryRangeAndLowLevel) {
  auto has = [](const std::vector<ConfigIssue>& issues, const std::string& key, const std::string& reason) {
    for (const auto& i : issues)
      if (i.key == key && i.reason.find(reason) != std::string::npos) return true;
    return false;
  };
  // battery_min_v < battery_max_v: equal is refused (the low level then cannot lie between either).
  const auto equal = issues_with({"safety.battery_min_v=11", "safety.battery_max_v=11"});
  EXPECT_TRUE(has(equal, "safety.battery_min_v", "must be below safety.battery_max_v (11)")) << all(equal);
  EXPECT_TRUE(issues_with({"safety.battery_min_v=9", "safety.battery_max_v=10.6"}).empty());
  // battery_low_v strictly between min and max.
  const auto low5 = issues_with({"safety.battery_low_v=5"});
  EXPECT_TRUE(has(low5, "safety.battery_low_v", "must lie between")) << all(low5);
  expect_only(issues_with({"safety.battery_low_v=17"}), "safety.battery_low_v", "must lie between");
  EXPECT_TRUE(issues_with({"safety.battery_low_v=16.99"}).empty());
  // battery_stop_v strictly between min and the low level.
  const double stop = Config{}.safety.battery_stop_v, lo = Config{}.safety.battery_low_v, mn = Config{}.safety.battery_min_v;
  auto set = [](const char* k, double v) { return std::string(k) + "=" + std::to_string(v); };
  expect_only(issues_with({set("safety.battery_low_v", stop)}), "safety.battery_stop_v", "must lie between");
  EXPECT_TRUE(issues_with({set("safety.battery_low_v", stop + 0.01)}).empty());
  expect_only(issues_with({set("safety.battery_stop_v", mn)}), "safety.battery_stop_v", "must lie between");
  expect_only(issues_with({set("safety.battery_stop_v", lo)}), "safety.battery_stop_v", "must lie between");
  EXPECT_TRUE(issues_with({set("safety.battery_stop_v", mn + 0.01)}).empty());
}

TEST(ConfigRules, SensorTimeoutAtLeastOnePeriod) {
  expect_only(issues_with({"safety.sensor_timeout_s=0.009"}), "safety.sensor_timeout_s", "at least one control period (0.01 s)");
  EXPECT_TRUE(issues_with({"safety.sensor_timeout_s=0.01"}).empty());
}

// The safety's times are counted in control periods: each has a finite
// range (an hour), so none can pass the tick counter (3e7 s wrapped to 1 tick).
TEST(ConfigRules, SafetyTimesAreBoundedSoTheyFitTheTickCounter) {
  for (const char* key : {"sensor_timeout_s", "rc_timeout_s", "saturation_time_s", "stuck_time_s", "disagree_time_s",
                          "pickup_lying_time_s", "pickup_upright_time_s", "soft_start_s"}) {
    const std::string k = std::string("safety.") + key;
    expect_only(issues_with({k + "=3e7"}), k, "must be in");
    EXPECT_TRUE(issues_with({k + "=3600"}).empty()) << k;
  }
}

TEST(ConfigRules, DerivativeFilterAtLeastHalfAPeriod) {
  expect_only(issues_with({"control.pid.heading.tf_s=0.0049"}), "control.pid.heading.tf_s", "must be at least dt/2 = 0.005 s");
  EXPECT_TRUE(issues_with({"control.pid.heading.tf_s=0.005"}).empty());
}

TEST(ConfigRules, PolarityZeroIsRefused) {
  expect_only(issues_with({"motors.right.encoder_polarity=0"}), "motors.right.encoder_polarity", "must be +1 or -1, got 0");
  expect_only(issues_with({"motors.left.motor_polarity=0"}), "motors.left.motor_polarity", "must be +1 or -1, got 0");
}

}  // namespace
}  // namespace bb
