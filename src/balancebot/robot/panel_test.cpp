#include "balancebot/robot/panel.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bb {
namespace {

// PAUSE as on the Blue: pressed pulls the line low (active low).
class PauseButton : public ::testing::Test {
 protected:
  void SetUp() override {
    gpio_.add_chip("481ac000.gpio");
    ref_.chip = "481ac000.gpio";
    ref_.line = 5;
    ref_.active_low = true;
    set(false);
  }
  void set(bool pressed) { gpio_.line(ref_.chip, ref_.line).level = !pressed; }
  /// Samples `levels` one per 10 ms tick from t0; counts released -> pressed changes.
  static int presses(Button& b, const std::vector<int>& levels, PauseButton& self, double& t, int& last) {
    int n = 0;
    for (int l : levels) {
      self.set(l != 0);
      const int p = b.state(t);
      if (p == 1 && last == 0) ++n;
      if (p >= 0) last = p;
      t += 0.01;
    }
    return n;
  }
  FakeGpio gpio_;
  GpioRef ref_;
};

TEST_F(PauseButton, BouncesAreIgnoredAndARealPressCountsOnce) {
  Button b(gpio_, ref_, "PAUSE", 0.03);
  double t = 0.0;
  int last = -1;
  // Released and steady: the first state is known after the debounce time.
  EXPECT_EQ(presses(b, {0, 0, 0, 0, 0}, *this, t, last), 0);
  EXPECT_EQ(last, 0);
  // Bounces shorter than 30 ms, as a contact gives on a touch: no press.
  EXPECT_EQ(presses(b, {1, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0}, *this, t, last), 0);
  EXPECT_EQ(last, 0);
  // A real press, bouncing at both ends, held 150 ms: exactly one.
  EXPECT_EQ(presses(b, {1, 0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 1, 0, 0, 0, 0, 0}, *this, t, last), 1);
  EXPECT_EQ(last, 0) << "released again after its bounces";
  // And the next one counts too.
  EXPECT_EQ(presses(b, {1, 1, 1, 1, 1, 0, 0, 0, 0, 0}, *this, t, last), 1);
}

TEST_F(PauseButton, APressCountsOnlyAfterTheDebounceTime) {
  Button b(gpio_, ref_, "PAUSE", 0.03);
  EXPECT_EQ(b.state(0.0), -1) << "not yet steady";
  EXPECT_EQ(b.state(0.03), 0);
  set(true);
  EXPECT_EQ(b.state(0.04), 0);
  EXPECT_EQ(b.state(0.05), 0);
  EXPECT_EQ(b.state(0.06), 0);
  EXPECT_EQ(b.state(0.07), 1) << "steady for 30 ms";
  EXPECT_EQ(b.pressed(), 1) << "the raw level";
}

TEST_F(PauseButton, AReadErrorRestartsTheDebounce) {
  Button b(gpio_, ref_, "PAUSE", 0.03);
  EXPECT_EQ(b.state(0.0), -1);
  EXPECT_EQ(b.state(0.05), 0);
  gpio_.line(ref_.chip, ref_.line).fail = true;
  EXPECT_EQ(b.state(0.06), -1);
  gpio_.line(ref_.chip, ref_.line).fail = false;
  EXPECT_EQ(b.state(0.07), -1);
  EXPECT_EQ(b.state(0.10), 0);
}

TEST_F(PauseButton, ZeroDebounceFollowsEverySample) {
  Button b(gpio_, ref_, "PAUSE", 0.0);
  EXPECT_EQ(b.state(0.0), 0);
  set(true);
  EXPECT_EQ(b.state(0.01), 1);
}

}  // namespace
}  // namespace bb
