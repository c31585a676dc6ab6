/// Motors over a fake sysfs PWM tree and fake GPIO lines: forced off at open,
/// duty and direction with polarity, brake and free spin, export, disable.
#include "balancebot/robot/motor.hpp"

#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

struct Rig {
  Board b = load_board("bbblue-5x");
  testing::TempTree tree{b};
  std::unique_ptr<FakeGpio> gpio = make_fake_gpio(b);
  std::string pwm(int ch, const char* file) const { return "/sys/class/pwm/pwmchip0/pwm" + std::to_string(ch) + "/" + file; }
  bool line(const GpioRef& r) { return gpio->active(r.chip, r.line); }
};

TEST(Motor, OpenForcesEverythingOff) {
  Rig r;
  r.tree.write(r.pwm(0, "duty_cycle"), "30000\n");  // left over from a crashed run
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  EXPECT_EQ(r.tree.read(r.pwm(0, "duty_cycle")), "0");
  EXPECT_EQ(r.tree.read(r.pwm(0, "period")), "40000");
  EXPECT_EQ(r.tree.read(r.pwm(1, "period")), "40000");
  EXPECT_EQ(r.tree.read(r.pwm(0, "enable")), "1");
  EXPECT_FALSE(r.line(r.b.motors.standby));  // drivers in standby
  EXPECT_FALSE(r.line(r.b.motors.left.dir_a));
  EXPECT_FALSE(r.line(r.b.motors.left.dir_b));
}

TEST(Motor, DutyAndDirectionFollowPolarity) {
  Rig r;
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  ASSERT_TRUE(m.set(0.25, 0.5));
  EXPECT_TRUE(r.line(r.b.motors.standby));
  // Left, polarity +1: A high, 0.25 x 40000 ns.
  EXPECT_EQ(r.tree.read(r.pwm(0, "duty_cycle")), "10000");
  EXPECT_TRUE(r.line(r.b.motors.left.dir_a));
  EXPECT_FALSE(r.line(r.b.motors.left.dir_b));
  // Right, polarity -1: +0.5 drives B, 20000 ns.
  EXPECT_EQ(r.tree.read(r.pwm(1, "duty_cycle")), "20000");
  EXPECT_FALSE(r.line(r.b.motors.right.dir_a));
  EXPECT_TRUE(r.line(r.b.motors.right.dir_b));
  // Clamped to 1, and NaN means 0 (coast).
  ASSERT_TRUE(m.set(-3.0, std::nan("")));
  EXPECT_EQ(r.tree.read(r.pwm(0, "duty_cycle")), "40000");
  EXPECT_TRUE(r.line(r.b.motors.left.dir_b));
  EXPECT_EQ(r.tree.read(r.pwm(1, "duty_cycle")), "0");
  EXPECT_FALSE(r.line(r.b.motors.right.dir_a));
  EXPECT_FALSE(r.line(r.b.motors.right.dir_b));
}

TEST(Motor, BrakeAndFreeSpin) {
  Rig r;
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  ASSERT_TRUE(m.set(0.5, 0.5));
  ASSERT_TRUE(m.brake());
  EXPECT_EQ(r.tree.read(r.pwm(0, "duty_cycle")), "0");
  EXPECT_TRUE(r.line(r.b.motors.left.dir_a));
  EXPECT_TRUE(r.line(r.b.motors.left.dir_b));
  ASSERT_TRUE(m.free_spin());
  EXPECT_FALSE(r.line(r.b.motors.left.dir_a));
  EXPECT_FALSE(r.line(r.b.motors.left.dir_b));
}

TEST(Motor, DisableIsIdempotentAndTurnsPwmOff) {
  Rig r;
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  ASSERT_TRUE(m.set(0.5, -0.5));
  m.disable();
  m.disable();
  EXPECT_EQ(r.tree.read(r.pwm(0, "enable")), "0");
  EXPECT_EQ(r.tree.read(r.pwm(1, "duty_cycle")), "0");
  EXPECT_FALSE(r.line(r.b.motors.standby));
  // Enabled again by the next set().
  ASSERT_TRUE(m.set(0.1, 0.0));
  EXPECT_EQ(r.tree.read(r.pwm(0, "enable")), "1");
}

TEST(Motor, UnexportedChannelIsExported) {
  Rig r;
  std::filesystem::remove_all(r.tree.path("/sys/class/pwm/pwmchip0/pwm1"));
  try {
    SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
    FAIL() << "a plain file does not create the channel";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("exported, but the channel directory did not appear"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/export"), "1");
  EXPECT_FALSE(r.line(r.b.motors.standby));
}

TEST(Motor, MissingPwmChipNamesItAndNothingIsEnabled) {
  Rig r;
  MotorsBoardParams p = r.b.motors;
  p.right.pwm_chip = "48304200";  // ehrpwm2: not in the tree
  EXPECT_THROW(SysfsMotorDriver(r.tree.root(), p, *r.gpio), DeviceError);
  EXPECT_FALSE(r.line(r.b.motors.standby));
}

TEST(Motor, MissingGpioChipIsRefused) {
  Rig r;
  MotorsBoardParams p = r.b.motors;
  p.standby.chip = "nosuch.gpio";
  try {
    SysfsMotorDriver m(r.tree.root(), p, *r.gpio);
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("GPIO nosuch.gpio line 20"), std::string::npos) << e.what();
  }
}

TEST(Motor, VendorChannelNameIsFound) {
  Rig r;
  const std::string chip = r.tree.path("/sys/class/pwm/pwmchip0");
  std::filesystem::rename(chip + "/pwm1", chip + "/pwm-0:1");
  EXPECT_EQ(pwm_channel_dir(chip, 1), chip + "/pwm-0:1");
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  ASSERT_TRUE(m.set(0.0, 1.0));
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm-0:1/duty_cycle"), "40000");
}

}  // namespace
}  // namespace bb
