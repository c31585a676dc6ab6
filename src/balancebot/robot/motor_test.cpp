/// Motors over a fake sysfs PWM tree and fake GPIO lines: forced off at open,
/// duty and direction with polarity, brake and free spin, export, disable.
#include "balancebot/robot/motor.hpp"

#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <csignal>
#include <filesystem>
#include <vector>

namespace bb {
namespace {

/// The channel number of a channel directory path (.../pwmM or .../pwm-N:M), or -1.
int channel_dir_number(const std::string& dir) {
  const std::string name = dir.substr(dir.rfind('/') + 1);
  if (name.rfind("pwmchip", 0) == 0 || name.rfind("pwm", 0) != 0) return -1;
  const auto colon = name.find(':');
  const std::string digits = colon != std::string::npos ? name.substr(colon + 1) : name.substr(3);
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stoi(digits);
}

struct MotorRig {
  explicit MotorRig(const FakeTreeOptions& o = {}) : tree(b, o) {}
  Board b = load_board("bbblue-5x");
  testing::TempTree tree;
  std::unique_ptr<FakeGpio> gpio = make_fake_gpio(b);
  std::string pwm(int ch, const char* file) const { return "/sys/class/pwm/pwmchip0/pwm" + std::to_string(ch) + "/" + file; }
  bool line(const GpioRef& r) { return gpio->active(r.chip, r.line); }
  /// Writes as a user of the attribute (through the kernel's rules): 0 or the errno.
  int user_write(const std::string& p, const std::string& text) const { return write_text_file(tree.path(p), text); }
};

/// Direction-line writes put in the kernel's log beside the PWM writes.
class LoggedGpio : public GpioProvider {
 public:
  LoggedGpio(GpioProvider& inner, FakeKernel& kernel) : inner_(inner), kernel_(kernel) {}
  std::unique_ptr<GpioOut> output(const GpioRef& ref, bool initial, const std::string& consumer) override {
    struct Out : GpioOut {
      std::unique_ptr<GpioOut> inner;
      FakeKernel* kernel = nullptr;
      std::string name;
      bool set(bool active) noexcept override {
        kernel->note(name, active ? "1" : "0");
        return inner->set(active);
      }
    };
    auto o = std::make_unique<Out>();
    o->inner = inner_.output(ref, initial, consumer);
    o->kernel = &kernel_;
    o->name = "gpio " + ref.chip + ":" + std::to_string(ref.line);
    kernel_.note(o->name, initial ? "1" : "0");
    return o;
  }
  std::unique_ptr<GpioIn> input(const GpioRef& ref, const std::string& consumer) override { return inner_.input(ref, consumer); }
  std::unique_ptr<GpioEdge> edge(const GpioRef& ref, Edge e, const std::string& consumer) override { return inner_.edge(ref, e, consumer); }

 private:
  GpioProvider& inner_;
  FakeKernel& kernel_;
};

TEST(Motor, OpenForcesEverythingOff) {
  MotorRig r;
  // Left over from a crashed run: exported, configured, enabled at duty 30000.
  ASSERT_EQ(r.user_write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  ASSERT_EQ(r.user_write(r.pwm(0, "period"), "40000"), 0);
  ASSERT_EQ(r.user_write(r.pwm(0, "duty_cycle"), "30000"), 0);
  ASSERT_EQ(r.user_write(r.pwm(0, "enable"), "1"), 0);
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  EXPECT_EQ(r.tree.read(r.pwm(0, "duty_cycle")), "0");
  EXPECT_EQ(r.tree.read(r.pwm(0, "period")), "40000");
  EXPECT_EQ(r.tree.read(r.pwm(1, "period")), "40000");
  EXPECT_EQ(r.tree.read(r.pwm(0, "enable")), "1");
  EXPECT_FALSE(r.line(r.b.motors.standby));  // drivers in standby
  EXPECT_FALSE(r.line(r.b.motors.left.dir_a));
  EXPECT_FALSE(r.line(r.b.motors.left.dir_b));
  EXPECT_EQ(r.tree.kernel().refusals(), 0);
}

// After a boot the ehrpwm channel is exported with period 0, and the kernel
// refuses any duty or enable until the period is set: writing duty 0 first
// stopped the motors from ever opening.
TEST(MotorsOpenAfterBoot, PeriodIsWrittenBeforeDutyOnAFreshChannel) {
  for (const char* board : {"bbblue-5x", "bbblue-4x-ti"}) {
    Board b = load_board(board);
    testing::TempTree tree(b);
    auto gpio = make_fake_gpio(b);
    std::unique_ptr<SysfsMotorDriver> m;
    try {
      m = std::make_unique<SysfsMotorDriver>(tree.root(), b.motors, *gpio);
    } catch (const DeviceError& e) {
      FAIL() << board << ": " << e.what();
    }
    EXPECT_EQ(tree.kernel().refusals(), 0) << board;
    // Per channel: period, then duty 0, then enable 1.
    for (int ch = 0; ch < 2; ++ch) {
      std::vector<std::string> order;
      for (const auto& e : tree.kernel().events()) {
        const auto slash = e.path.rfind('/');
        const std::string dir = e.path.substr(0, slash);
        if (channel_dir_number(dir) == ch) order.push_back(e.path.substr(slash + 1) + "=" + e.value);
      }
      ASSERT_GE(order.size(), 3U) << board;
      EXPECT_EQ(order[0], "period=40000") << board << " channel " << ch;
      EXPECT_EQ(order[1], "duty_cycle=0") << board << " channel " << ch;
      EXPECT_EQ(order[2], "enable=1") << board << " channel " << ch;
    }
  }
}

TEST(MotorsOpenAfterBoot, ARefusedWriteNamesTheFileTheValueAndWhy) {
  MotorRig r;
  MotorsBoardParams p = r.b.motors;
  p.right.period_ns = 20000;  // both channels of ehrpwm1 share one period
  try {
    SysfsMotorDriver m(r.tree.root(), p, *r.gpio);
    FAIL() << "a second period on the same ehrpwm was taken";
  } catch (const DeviceError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("pwm1/period"), std::string::npos) << w;
    EXPECT_NE(w.find("cannot write period 20000"), std::string::npos) << w;
    EXPECT_NE(w.find("conflicts with pwm0, which has 40000 ns"), std::string::npos) << w;
    EXPECT_EQ(e.error_number(), EINVAL);
  }
  EXPECT_FALSE(r.line(r.b.motors.standby));
  EXPECT_EQ(r.tree.read(r.pwm(0, "enable")), "0");  // the channel opened first is off again
}

TEST(MotorsOpenAfterBoot, PwmRefusalReasons) {
  MotorRig r;
  ASSERT_EQ(r.user_write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  const std::string dir = r.tree.path("/sys/class/pwm/pwmchip0/pwm0");
  EXPECT_EQ(r.user_write(r.pwm(0, "duty_cycle"), "0"), EINVAL);
  EXPECT_EQ(pwm_refusal_reason(dir, "duty_cycle", 0, EINVAL), "period is 0: write period first");
  EXPECT_EQ(pwm_refusal_reason(dir, "enable", 1, EINVAL), "period is 0: write period first");
  ASSERT_EQ(r.user_write(r.pwm(0, "period"), "40000"), 0);
  ASSERT_EQ(r.user_write(r.pwm(0, "duty_cycle"), "30000"), 0);
  EXPECT_EQ(r.user_write(r.pwm(0, "period"), "20000"), EINVAL);
  EXPECT_EQ(pwm_refusal_reason(dir, "period", 20000, EINVAL), "period 20000 ns is below the duty 30000 ns: lower the duty first");
  EXPECT_EQ(r.user_write(r.pwm(0, "duty_cycle"), "50000"), EINVAL);
  EXPECT_EQ(pwm_refusal_reason(dir, "duty_cycle", 50000, EINVAL), "duty 50000 ns is above the period 40000 ns");
}

TEST(Motor, DutyAndDirectionFollowPolarity) {
  MotorRig r;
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
  MotorRig r;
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
  MotorRig r;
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

TEST(Motor, ExportCreatesTheChannelAndAnExportedOneIsKept) {
  MotorRig r;
  EXPECT_FALSE(std::filesystem::exists(r.tree.path("/sys/class/pwm/pwmchip0/pwm1")));
  ASSERT_EQ(r.user_write("/sys/class/pwm/pwmchip0/export", "1"), 0);  // exported by someone before (EBUSY on the driver's export)
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  EXPECT_EQ(r.tree.read(r.pwm(1, "period")), "40000");
  EXPECT_EQ(r.tree.read(r.pwm(0, "period")), "40000");
  EXPECT_EQ(r.tree.kernel().refusals(), 0);
}

TEST(Motor, ExportedButNoDirectoryIsNamed) {
  Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  auto gpio = make_fake_gpio(b);
  FakeKernel* k = &tree.kernel();
  install_device_write_rules(nullptr);  // a plain file: export makes no directory
  try {
    SysfsMotorDriver m(tree.root(), b.motors, *gpio);
    FAIL() << "a plain file does not create the channel";
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("exported, but the channel directory did not appear"), std::string::npos) << e.what();
  }
  install_device_write_rules(k);
  EXPECT_EQ(tree.read("/sys/class/pwm/pwmchip0/export"), "0");
  EXPECT_FALSE(gpio->active(b.motors.standby.chip, b.motors.standby.line));
}

TEST(Motor, MissingPwmChipNamesItAndNothingIsEnabled) {
  MotorRig r;
  MotorsBoardParams p = r.b.motors;
  p.right.pwm_chip = "48304200";  // ehrpwm2: not in the tree
  EXPECT_THROW(SysfsMotorDriver(r.tree.root(), p, *r.gpio), DeviceError);
  EXPECT_FALSE(r.line(r.b.motors.standby));
}

TEST(Motor, MissingGpioChipIsRefused) {
  MotorRig r;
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
  FakeTreeOptions o;
  o.kernel_release = "4.14.108-ti-r143";  // BeagleBoard/TI 4.11-4.19: pwm-N:M
  MotorRig r(o);
  SysfsMotorDriver m(r.tree.root(), r.b.motors, *r.gpio);
  const std::string chip = r.tree.path("/sys/class/pwm/pwmchip0");
  EXPECT_EQ(pwm_channel_dir(chip, 1), chip + "/pwm-0:1");
  ASSERT_TRUE(m.set(0.0, 1.0));
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm-0:1/duty_cycle"), "40000");
}

// "Duty down before a direction change, so the bridge never reverses at full
// duty": every direction-line change of a wheel that was driven comes after
// that wheel's duty was written 0.
TEST(Motor, DutyIsZeroBeforeTheDirectionLinesChange) {
  MotorRig r;
  LoggedGpio gpio(*r.gpio, r.tree.kernel());
  SysfsMotorDriver m(r.tree.root(), r.b.motors, gpio);
  r.tree.kernel().clear_events();
  const double steps[][2] = {{0.8, 0.8}, {-0.8, -0.8}, {0.5, -0.5}, {-1.0, 1.0}, {0.0, 0.3}, {0.3, 0.0}, {1.0, -1.0}};
  for (const auto& s : steps) ASSERT_TRUE(m.set(s[0], s[1]));
  const MotorBoardParams* side[2] = {&r.b.motors.left, &r.b.motors.right};
  int reversals = 0;
  for (int ch = 0; ch < 2; ++ch) {
    const std::string duty = "/sys/class/pwm/pwmchip0/pwm" + std::to_string(ch) + "/duty_cycle";
    const std::string a = "gpio " + side[ch]->dir_a.chip + ":" + std::to_string(side[ch]->dir_a.line);
    const std::string b = "gpio " + side[ch]->dir_b.chip + ":" + std::to_string(side[ch]->dir_b.line);
    std::string last_duty = "0";
    std::string level_a = "0", level_b = "0";
    for (const auto& e : r.tree.kernel().events()) {
      if (e.path == duty) last_duty = e.value;
      const bool is_a = e.path == a, is_b = e.path == b;
      if (!is_a && !is_b) continue;
      std::string& level = is_a ? level_a : level_b;
      if (e.value == level) continue;
      level = e.value;
      ++reversals;
      EXPECT_EQ(last_duty, "0") << "channel " << ch << ": " << e.path << " set to " << e.value << " with the duty at " << last_duty;
    }
  }
  EXPECT_GE(reversals, 16);  // the steps above change each wheel's lines at least 8 times
}

/// The robot run's cut-off (add_motor_cutoff) after a SIGKILL of a control
/// process that was driving both wheels: what each channel's `attr` reads.
std::vector<std::string> after_sigkill(const char* attr) {
  Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  MotorCutoff cutoff;
  add_motor_cutoff(cutoff, tree.root(), b.motors);
  cutoff.prepare();
  const SupervisedExit ex = run_supervised(cutoff, [&] {
    auto gpio = make_fake_gpio(b);
    SysfsMotorDriver m(tree.root(), b.motors, *gpio);
    if (!m.set(0.6, -0.6)) return 3;
    std::raise(SIGKILL);
    return 4;
  });
  EXPECT_EQ(ex.signal, SIGKILL);
  EXPECT_EQ(ex.failed_actions, 0);
  std::vector<std::string> v;
  for (int ch = 0; ch < 2; ++ch) v.push_back(tree.read("/sys/class/pwm/pwmchip0/pwm" + std::to_string(ch) + "/" + attr));
  return v;
}

TEST(MotorCutoff, AfterASigkillEveryPwmEnableReadsZero) {
  EXPECT_EQ(after_sigkill("enable"), (std::vector<std::string>{"0", "0"}));
}

TEST(MotorCutoff, AfterASigkillEveryPwmDutyReadsZero) {
  EXPECT_EQ(after_sigkill("duty_cycle"), (std::vector<std::string>{"0", "0"}));
}

}  // namespace
}  // namespace bb
