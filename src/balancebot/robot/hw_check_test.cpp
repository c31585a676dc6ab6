/// hw-check against fake trees: every device ok, each missing device named,
/// and the motor test telling forward, backward, swapped and still apart.
#include "balancebot/robot/hw_check.hpp"

#include "balancebot/robot/detect.hpp"
#include "balancebot/robot/sysfs.hpp"
#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace bb {
namespace {

/// The line of `dev`; a failing line saying it is absent when there is none.
const HwCheckLine* find(const HwCheckResult& r, const std::string& dev) {
  static thread_local HwCheckLine absent;
  for (const auto& l : r.lines)
    if (l.device == dev) return &l;
  absent = {dev, false, "no line for " + dev};
  return &absent;
}

struct HwCheckRig {
  Board b = load_board("bbblue-5x");
  testing::TempTree tree{b};
  std::unique_ptr<FakeGpio> gpio = make_fake_gpio(b);
  BusFactory bus = [this] { return std::unique_ptr<RegisterBus>(make_fake_mpu(b, gpio.get())); };
};

TEST(HwCheck, EveryDeviceOkOnACompleteTree) {
  HwCheckRig r;
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, {});
  for (const auto& l : res.lines) EXPECT_TRUE(l.ok) << l.device << ": " << l.text;
  EXPECT_NE(find(res, "imu")->text.find("pitch 0.0 deg"), std::string::npos) << find(res, "imu")->text;
  EXPECT_NE(find(res, "battery")->text.find("7.40 V"), std::string::npos) << find(res, "battery")->text;
  EXPECT_NE(find(res, "button_pause")->text.find("released"), std::string::npos);
  EXPECT_TRUE(res.all_ok());
}

TEST(HwCheck, MissingDevicesAreEachNamed) {
  HwCheckRig r;
  std::filesystem::remove_all(r.tree.path("/sys/bus/counter/devices/counter1"));
  std::filesystem::remove(r.tree.path("/sys/class/leds/red/brightness"));
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, nullptr, {});
  EXPECT_FALSE(res.all_ok());
  EXPECT_TRUE(find(res, "encoder_left")->ok);
  EXPECT_FALSE(find(res, "encoder_right")->ok);
  EXPECT_NE(find(res, "encoder_right")->text.find("48302180"), std::string::npos) << find(res, "encoder_right")->text;
  EXPECT_FALSE(find(res, "led_red")->ok);
  EXPECT_NE(find(res, "led_red")->text.find("No such file"), std::string::npos);
  EXPECT_TRUE(find(res, "led_green")->ok);
  // No bus factory: the real i2c-dev open of a plain file fails with ENOTTY.
  EXPECT_FALSE(find(res, "imu")->ok);
  EXPECT_NE(find(res, "imu")->text.find(errno_text(ENOTTY)), std::string::npos) << find(res, "imu")->text;
}

/// Advances an encoder's count file while the given PWM channel has a duty.
class FakeWheel {
 public:
  FakeWheel(const testing::TempTree& t, std::string duty_file, std::string count_file, int step)
      : FakeWheel(t, std::move(duty_file), std::move(count_file), std::vector<int>{step}) {}
  /// Steps taken in turn, one per 5 ms while driven ({1, -1, -1, 1}: -1, 0, +1 as a counter seeing one input).
  FakeWheel(const testing::TempTree& t, std::string duty_file, std::string count_file, std::vector<int> steps)
      : t_(t), duty_(std::move(duty_file)), count_(std::move(count_file)), steps_(std::move(steps)), th_([this] { run(); }) {}
  ~FakeWheel() {
    stop_ = true;
    th_.join();
  }

 private:
  void run() {
    // Fixed-width writes in place, so a concurrent read never sees a cut value.
    const int fd = ::open(t_.path(count_).c_str(), O_WRONLY);
    long long c = 0;
    std::size_t k = 0;
    while (!stop_) {
      const std::string duty = t_.read(duty_);
      if (!duty.empty() && duty != "0") {
        c += steps_[k++ % steps_.size()];
        char buf[16];
        std::snprintf(buf, sizeof buf, "%010llu\n", static_cast<unsigned long long>(c) & 0xFFFFFFFFull);
        (void)::pwrite(fd, buf, 11, 0);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::close(fd);
  }
  const testing::TempTree& t_;
  std::string duty_, count_;
  std::vector<int> steps_;
  std::atomic<bool> stop_{false};
  std::thread th_;
};

HwCheckOptions motor_test() {
  HwCheckOptions o;
  o.motors = true;
  o.spin_s = 0.2;
  return o;
}

TEST(HwCheck, MotorTestForwardAndBackward) {
  HwCheckRig r;
  // Left wheel counts up when driven (forward), right counts down (inverted wiring).
  FakeWheel left(r.tree, "/sys/class/pwm/pwmchip0/pwm0/duty_cycle", "/sys/bus/counter/devices/counter0/count0/count", 3);
  FakeWheel right(r.tree, "/sys/class/pwm/pwmchip0/pwm1/duty_cycle", "/sys/bus/counter/devices/counter1/count0/count", -3);
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, motor_test());
  EXPECT_TRUE(find(res, "motor_test_left")->ok) << find(res, "motor_test_left")->text;
  EXPECT_FALSE(find(res, "motor_test_right")->ok);
  EXPECT_NE(find(res, "motor_test_right")->text.find("moved backward"), std::string::npos) << find(res, "motor_test_right")->text;
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm0/enable"), "0");  // left off afterwards
}

TEST(HwCheck, MotorTestSwappedEncoders) {
  HwCheckRig r;
  // Driving the left motor moves the right encoder's count.
  FakeWheel crossed(r.tree, "/sys/class/pwm/pwmchip0/pwm0/duty_cycle", "/sys/bus/counter/devices/counter1/count0/count", 3);
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, motor_test());
  EXPECT_NE(find(res, "motor_test_left")->text.find("swapped"), std::string::npos) << find(res, "motor_test_left")->text;
  EXPECT_NE(find(res, "motor_test_right")->text.find("did not move"), std::string::npos) << find(res, "motor_test_right")->text;
}

TEST(HwCheck, MotorTestUsesTheRobotPolarity) {
  HwCheckRig r;
  FakeWheel left(r.tree, "/sys/class/pwm/pwmchip0/pwm0/duty_cycle", "/sys/bus/counter/devices/counter0/count0/count", -3);
  HwCheckOptions o = motor_test();
  o.encoder_polarity[0] = -1;  // the robot's left encoder counts down going forward
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, o);
  EXPECT_TRUE(find(res, "motor_test_left")->ok) << find(res, "motor_test_left")->text;
}

// An encoder on a mis-muxed eQEP0A pad sees only its B input and toggles
// between -1, 0 and +1 while the wheel turns; the motor test called that
// "did not move", which sends one to the battery and the motor wiring.
TEST(HwCheck, MotorTestTellsCountsOnlyPlusMinusOneFromDoesNotCount) {
  HwCheckRig r;
  FakeWheel left(r.tree, "/sys/class/pwm/pwmchip0/pwm0/duty_cycle", "/sys/bus/counter/devices/counter0/count0/count",
                 std::vector<int>{1, -1, -1, 1});
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, motor_test());
  const std::string& t = find(res, "motor_test_left")->text;
  EXPECT_FALSE(find(res, "motor_test_left")->ok);
  EXPECT_NE(t.find("counts only +-1: encoder E1 changed"), std::string::npos) << t;
  EXPECT_NE(t.find("between -1 and 1"), std::string::npos) << t;
  EXPECT_NE(t.find("E1 eQEP0A (B12 mcasp0_aclkr): use the v5.10-ti unified device tree"), std::string::npos) << t;
  // The right wheel, never driven, still "did not move".
  EXPECT_NE(find(res, "motor_test_right")->text.find("did not move"), std::string::npos) << find(res, "motor_test_right")->text;
}

TEST(HwCheck, PinctrlPinsLinesOfOldAndNewKernels) {
  const auto pads = parse_pinctrl_pins(
      "registered pins: 142\n"
      "pin 104 (PIN104) 44e109a0 00000027 pinctrl-single \n"        // 4.19: no GPIO column
      "pin 105 (PIN105) 105:? 44e109a4 00000021 pinctrl-single \n"  // 5.10+: GPIO column
      "pin 18 (PIN18) 18:gpio-32-63 44e10848 0000000e pinctrl-single\n"
      "pin 1 (PIN1) zz 12 pinctrl-single\n"                          // not hex: skipped
      "garbage\n");
  ASSERT_EQ(pads.size(), 3u);
  EXPECT_EQ(pads.at(0x44e109a0), 0x27u);
  EXPECT_EQ(pads.at(0x44e109a4), 0x21u);
  EXPECT_EQ(pads.at(0x44e10848), 0x0eu);
}

TEST(HwCheck, PadModesOfACompleteTreeAreOk) {
  HwCheckRig r;
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, {});
  EXPECT_TRUE(find(res, "pinmux")->ok);
  EXPECT_NE(find(res, "pinmux")->text.find("14 pads in their modes"), std::string::npos) << find(res, "pinmux")->text;
}

TEST(HwCheck, MisMuxedPadsAreEachNamedWithTheirFix) {
  HwCheckRig r;
  const std::string pins = "/sys/kernel/debug/pinctrl/44e10800.pinmux-pinctrl-single/pins";
  std::string text;
  {
    std::ifstream in(r.tree.path(pins));
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  // Most device trees mux eQEP0A on MCASP0_AXR0: B12 stays in mode 7; and a PWM pad left as GPIO.
  const std::pair<std::string, std::string> edits[] = {{"44e109a0 00000021", "44e109a0 00000027"},
                                                       {"44e10848 00000026", "44e10848 00000027"}};
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from << " in\n" << text;
    text.replace(at, from.size(), to);
  }
  r.tree.write(pins, text);
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, {});
  EXPECT_FALSE(res.all_ok());
  const std::string& e1 = find(res, "pad_encoder_left_a")->text;
  EXPECT_NE(e1.find("E1 eQEP0A (B12 mcasp0_aclkr) mis-muxed: pad 0x44e109a0 (value 0x00000027) is in mode 7, needs mode 1: use the "
                    "v5.10-ti unified device tree"),
            std::string::npos)
      << e1;
  EXPECT_NE(e1.find("or move the encoder to E3"), std::string::npos) << e1;
  const std::string& pwm = find(res, "pad_motor_left_pwm")->text;
  EXPECT_NE(pwm.find("M1 PWM (ehrpwm1A, U14 gpmc_a2) mis-muxed"), std::string::npos) << pwm;
  EXPECT_NE(pwm.find("boot BeagleBoard's v5.10.x-ti-unified device tree"), std::string::npos) << pwm;
  EXPECT_FALSE(find(res, "pinmux")->ok) << "no all-ok pad line beside wrong pads";
  EXPECT_EQ(find(res, "pad_encoder_left_b")->text, "no line for pad_encoder_left_b") << "a pad in its mode has no line";
}

TEST(HwCheck, NoDebugfsIsSaidAndNotAProblem) {
  HwCheckRig r;
  std::filesystem::remove(r.tree.path("/sys/kernel/debug/pinctrl/44e10800.pinmux-pinctrl-single/pins"));
  const HwCheckResult res = run_hw_check(r.b, r.tree.root(), *r.gpio, r.bus, {});
  EXPECT_TRUE(res.all_ok());
  const std::string& t = find(res, "pinmux")->text;
  EXPECT_NE(t.find("pad modes not checked"), std::string::npos) << t;
  EXPECT_NE(t.find("sudo mount -t debugfs none /sys/kernel/debug"), std::string::npos) << t;
}

TEST(Detect, EachKernelGenerationMatchesItsBoard) {
  {
    testing::TempTree t(load_board("bbblue-5x"));
    const auto checks = detect_builtin_boards(t.root());
    ASSERT_EQ(checks.size(), 2u);
    EXPECT_FALSE(checks[0].matches());  // bbblue-4x-ti: kernel 5.10, no legacy eqep
    EXPECT_TRUE(checks[1].matches());
  }
  {
    FakeTreeOptions o;
    o.kernel_release = "4.19.94-ti-r73";
    testing::TempTree t(load_board("bbblue-4x-ti"), o);
    const auto checks = detect_builtin_boards(t.root());
    EXPECT_TRUE(checks[0].matches());
    EXPECT_FALSE(checks[1].matches());
  }
}

// No 6.x or mainline device tree enables ehrpwm1 (the left and right motor
// PWM): a 6.x Blue matches no built-in board, and says why.
TEST(Detect, ASixKernelMatchesNoBoardSinceItHasNoMotorPwm) {
  FakeTreeOptions o;
  o.kernel_release = "6.6.58-ti-arm32-r12";
  testing::TempTree t(load_board("bbblue-5x"), o);
  const auto checks = detect_builtin_boards(t.root());
  for (const auto& c : checks) EXPECT_FALSE(c.matches()) << c.board;
  bool said = false;
  for (const auto& f : checks[1].findings) said |= !f.ok && f.what.find("kernel 6.6.58-ti-arm32-r12 is outside major versions 5..5") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(Detect, NonBlueMachineMatchesNothingAndSaysWhy) {
  FakeTreeOptions o;
  o.model = "TI AM335x BeagleBone Black";
  testing::TempTree t(load_board("bbblue-5x"), o);
  const auto checks = detect_builtin_boards(t.root());
  for (const auto& c : checks) EXPECT_FALSE(c.matches());
  bool said = false;
  for (const auto& f : checks[1].findings) said |= !f.ok && f.what.find("does not contain 'BeagleBone Blue'") != std::string::npos;
  EXPECT_TRUE(said);
}

}  // namespace
}  // namespace bb
