// The panel in the service: MODE ends a run only before arming, the first
// disarm after arming ends it, the mission's own end does not (it keeps
// holding), PAUSE still arms and disarms, and the green LED blinks the
// mission's number while disarmed. Outside the service, the mission's end is
// the run's and MODE is not read.
#include "balancebot/onboard/panel_mission.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bb {
namespace {

constexpr double kDt = 0.01;

struct RecordingLed final : Led {
  bool set(bool o) noexcept override {
    on = o;
    return true;
  }
  bool on = false;
};

struct DoneMission final : Mission {
  MissionOutput update(const MissionInput&) override { return {}; }
  [[nodiscard]] bool done() const override { return finished; }
  bool finished = false;
};

class ServicePanel : public ::testing::Test {
 protected:
  ServicePanel() {
    gpio_.add_chip("chip");
    pause_ref_ = {"chip", 1, true};
    mode_ref_ = {"chip", 2, true};
    press(pause_ref_, false);
    press(mode_ref_, false);
    pause_ = std::make_unique<Button>(gpio_, pause_ref_, "PAUSE", 0.0);
    mode_ = std::make_unique<Button>(gpio_, mode_ref_, "MODE", 0.0);
  }
  void press(const GpioRef& r, bool pressed) { gpio_.line(r.chip, r.line).level = !pressed; }
  PanelMission make(bool service, int blinks = 2) {
    return PanelMission(inner_, pause_.get(), &red_, &green_, kDt, PanelService{service, mode_.get(), blinks});
  }
  /// One tick with the safety mode `mode`.
  MissionOutput tick(PanelMission& p, SafetyMode mode, SafetyReason reason = SafetyReason::startup) {
    state_.safety.mode = mode;
    state_.safety.reason = reason;
    const MissionOutput out = p.update(MissionInput{static_cast<double>(k_) * kDt, k_, &state_});
    ++k_;
    return out;
  }
  /// A press and release of `r` over two ticks in `mode`; returns the first tick's output.
  MissionOutput click(PanelMission& p, const GpioRef& r, SafetyMode mode) {
    press(r, true);
    const MissionOutput out = tick(p, mode);
    press(r, false);
    tick(p, mode);
    return out;
  }

  FakeGpio gpio_;
  GpioRef pause_ref_, mode_ref_;
  std::unique_ptr<Button> pause_, mode_;
  RecordingLed red_, green_;
  DoneMission inner_;
  ControlState state_;
  std::int64_t k_ = 0;
};

TEST_F(ServicePanel, ModeBeforeArmingEndsTheRun) {
  PanelMission p = make(true);
  tick(p, SafetyMode::disarmed);
  EXPECT_FALSE(p.done());
  click(p, mode_ref_, SafetyMode::disarmed);
  EXPECT_TRUE(p.done());
  EXPECT_EQ(p.end_reason(), "mode");
  EXPECT_LT(p.armed_at_s(), 0.0);
}

TEST_F(ServicePanel, ModeWhileArmedDoesNothingAndTheDisarmEndsTheRun) {
  PanelMission p = make(true);
  tick(p, SafetyMode::disarmed);
  EXPECT_TRUE(click(p, pause_ref_, SafetyMode::disarmed).ref.arm);
  tick(p, SafetyMode::armed);
  EXPECT_NEAR(p.armed_at_s(), 3 * kDt, 1e-12);
  click(p, mode_ref_, SafetyMode::armed);
  EXPECT_FALSE(p.done()) << p.end_reason();
  inner_.finished = true;  // the square's last corner: still holding
  tick(p, SafetyMode::armed);
  EXPECT_FALSE(p.done());
  EXPECT_TRUE(green_.on);
  EXPECT_TRUE(click(p, pause_ref_, SafetyMode::armed).ref.disarm);
  EXPECT_FALSE(p.done());
  tick(p, SafetyMode::disarmed, SafetyReason::disarm_command);
  EXPECT_TRUE(p.done());
  EXPECT_EQ(p.end_reason(), "disarmed: " + std::string(to_string(SafetyReason::disarm_command)));
  EXPECT_EQ(p.presses(), 2);
}

TEST_F(ServicePanel, GreenBlinksTheMissionNumberWhileDisarmed) {
  PanelMission p = make(true, 2);
  // 0.25 s slots of 25 ticks: on, off, on, off, then four dark slots; again.
  std::string pattern;
  for (int slot = 0; slot < 16; ++slot) {
    int on = 0;
    for (int i = 0; i < 25; ++i) {
      tick(p, SafetyMode::disarmed);
      on += green_.on;
    }
    EXPECT_TRUE(on == 0 || on == 25) << "slot " << slot;
    pattern += on ? '1' : '0';
    EXPECT_TRUE(red_.on);
  }
  EXPECT_EQ(pattern, "1010000010100000");
}

TEST_F(ServicePanel, OutsideTheServiceTheMissionEndsTheRunAndModeIsNotRead) {
  PanelMission p = make(false);
  click(p, mode_ref_, SafetyMode::disarmed);
  EXPECT_FALSE(p.done());
  EXPECT_FALSE(green_.on);
  inner_.finished = true;
  EXPECT_TRUE(p.done());
}

}  // namespace
}  // namespace bb
