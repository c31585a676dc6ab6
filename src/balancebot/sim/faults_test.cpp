#include "balancebot/sim/faults.hpp"
#include "balancebot/core/test_thrown.hpp"

#include "balancebot/sim/simulator.hpp"

#include "balancebot/config/config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

namespace bb {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

/// The message parse_fault throws for `text` ("" if it accepts it).
std::string fault_error(const std::string& text) {
  return what_thrown<std::invalid_argument>([&] { parse_fault(text); });
}

TEST(ParseFault, ReadsEveryField) {
  const FaultEvent e = parse_fault("battery-sag@1.5:0.25:3");
  EXPECT_EQ(e.kind, FaultKind::battery_sag);
  EXPECT_DOUBLE_EQ(e.start_s, 1.5);
  EXPECT_DOUBLE_EQ(e.duration_s, 0.25);
  EXPECT_DOUBLE_EQ(e.value, 3.0);
  // Left-out fields take the defaults: duration 0 (to the end), the kind's value.
  const FaultEvent d = parse_fault("enc-left-jump@2");
  EXPECT_DOUBLE_EQ(d.duration_s, 0.0);
  EXPECT_DOUBLE_EQ(d.value, 100.0);
}

TEST(ParseFault, AcceptsTheEndsOfEveryRange) {
  EXPECT_DOUBLE_EQ(parse_fault("imu-dropout@1000000:1000000").start_s, kFaultMaxTimeS);
  EXPECT_DOUBLE_EQ(parse_fault("push@0::-10").value, -kFaultMaxImpulseNs);
  EXPECT_DOUBLE_EQ(parse_fault("push@0::10").value, kFaultMaxImpulseNs);
  EXPECT_DOUBLE_EQ(parse_fault("enc-right-jump@0::-2147483647").value, -kFaultMaxEncoderJumpCounts);
  EXPECT_DOUBLE_EQ(parse_fault("enc-left-jump@0:0:2147483647").value, kFaultMaxEncoderJumpCounts);
  EXPECT_DOUBLE_EQ(parse_fault("motor-left-weak@0:0:0").value, 0.0);
  EXPECT_DOUBLE_EQ(parse_fault("motor-right-weak@0:0:1").value, 1.0);
  EXPECT_DOUBLE_EQ(parse_fault("battery-sag@0:0:100").value, kFaultMaxBatterySagV);
}

// Regression: a fuzzed `--fault enc-left-jump@...:...:HUGE` reached the
// simulator, whose count arithmetic overflowed a signed integer
// (UBSan: -1 + -9223372036854775808). It is now refused at parse time.
TEST(ParseFault, RefusesAHugeEncoderJumpNamingTheFaultAndTheRange) {
  const std::string e = fault_error("enc-left-jump@1:0:1e300");
  EXPECT_THAT(e, StartsWith("enc-left-jump@1:0:1e300: "));
  EXPECT_THAT(e, HasSubstr("enc-left-jump value must be >= -2147483647 and <= 2147483647 counts, got 1e+300"));
  EXPECT_THAT(fault_error("enc-right-jump@0::-9223372036854775808"),
              HasSubstr("enc-right-jump value must be >= -2147483647 and <= 2147483647 counts"));
  EXPECT_THAT(fault_error("enc-left-jump@0::2147483648"), HasSubstr("<= 2147483647 counts, got 2147483648"));
  EXPECT_THAT(fault_error("enc-left-jump@0::12.5"), HasSubstr("enc-left-jump value 12.5 is not a whole number of counts"));
}

TEST(ParseFault, RefusesEveryOtherNumberOutOfRange) {
  // Each fault, and what its refusal says.
  const std::pair<const char*, const char*> cases[] = {
      {"imu-dropout@-1", "imu-dropout start time must be >= 0 and <= 1000000 s, got -1"},
      {"imu-dropout@1e7", "start time must be >= 0 and <= 1000000 s, got 10000000"},
      {"imu-nan@1:-0.5", "imu-nan duration must be >= 0 and <= 1000000 s, got -0.5"},
      {"imu-nan@1:1e9", "duration must be >= 0 and <= 1000000 s"},
      {"push@1::11", "push value must be >= -10 and <= 10 N s, got 11"},
      {"push@1::-1e20", "push value must be >= -10 and <= 10 N s"},
      {"motor-left-weak@1:0:1.5", "motor-left-weak value must be >= 0 and <= 1, got 1.5"},
      {"motor-right-weak@1:0:-0.1", "motor-right-weak value must be >= 0 and <= 1"},
      {"battery-sag@1:0:-1", "battery-sag value must be >= 0 and <= 100 V, got -1"},
      {"battery-sag@1:0:1e6", "<= 100 V"},
  };
  for (const auto& [fault, says] : cases) EXPECT_THAT(fault_error(fault), HasSubstr(says)) << fault;
}

TEST(ParseFault, RefusesNonNumbersAndMeaninglessFields) {
  EXPECT_THAT(fault_error("push@x"), HasSubstr("start time 'x' is not a number"));
  EXPECT_THAT(fault_error("push@inf"), HasSubstr("start time 'inf' is not a number"));
  EXPECT_THAT(fault_error("imu-nan@1:nan"), HasSubstr("duration 'nan' is not a number"));
  EXPECT_THAT(fault_error("battery-sag@1:0:1e999"), HasSubstr("value '1e999' is not a number"));
  EXPECT_THAT(fault_error("push@1:0.5:0.2"), HasSubstr("push is instantaneous: DURATION must be 0 or left out, got 0.5"));
  EXPECT_THAT(fault_error("rc-loss@1:0:5"), HasSubstr("rc-loss takes no VALUE, got '5'"));
  EXPECT_THAT(fault_error("rc-loss@1:0:0:0"), HasSubstr("too many ':' fields"));
  EXPECT_THAT(fault_error("rc-loss"), HasSubstr("missing '@T'"));
  // A NUL byte inside the text is refused (what() ends the message at it).
  EXPECT_THAT(fault_error(std::string("imu-nan@1\0:2", 12)), StartsWith("imu-nan@1"));
}

// The same overflow for an event built in code (parse_fault bypassed): the
// simulator clamps the jump to the allowed range, so the count moves by
// exactly kFaultMaxEncoderJumpCounts. Under UBSan (scripts/sanitize.sh) the
// unclamped value was a signed overflow report.
TEST(SimulatorFaultValues, AHugeEncoderJumpBuiltInCodeIsClampedNotOverflowed) {
  const Config cfg = load_config("");
  SimOptions o;
  o.sensor_errors = false;
  for (const double huge : {1e300, -1e300, 9.3e18}) {
    Simulator sim(plant_config(cfg), o);
    sim.schedule(FaultEvent{FaultKind::enc_left_jump, 0.02, 0.0, huge});
    sim.schedule(FaultEvent{FaultKind::enc_right_jump, 0.02, 0.0, huge});
    sim.command({0.0, 0.0, false});
    const SensorSample before = sim.sample();
    for (int k = 0; k < 3; ++k) sim.advance(0.01);
    const SensorSample after = sim.sample();
    const double expected = std::copysign(kFaultMaxEncoderJumpCounts, huge);
    // At rest with the motors off the wheels do not turn: the change is the jump alone.
    EXPECT_DOUBLE_EQ(static_cast<double>(after.enc_left - before.enc_left), expected) << huge;
    EXPECT_DOUBLE_EQ(static_cast<double>(after.enc_right - before.enc_right), expected) << huge;
  }
  // NaN stands for the kind's default (100 counts).
  Simulator sim(plant_config(cfg), o);
  sim.schedule(FaultEvent{FaultKind::enc_left_jump, 0.0, 0.0, std::nan("")});
  sim.command({0.0, 0.0, false});
  EXPECT_EQ(sim.sample().enc_left, 100);
}

}  // namespace
}  // namespace bb
