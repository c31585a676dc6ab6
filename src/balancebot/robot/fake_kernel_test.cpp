/// The fake kernel refuses what the kernel refuses: the PWM core's state
/// rules, the ehrpwm's shared period, export and unexport, the counter's
/// ceiling and enable, and the parsing of each attribute; and what is not
/// under its root, or written by the device itself, is not asked.
#include "balancebot/robot/fake_kernel.hpp"

#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <fcntl.h>
#include <filesystem>
#include <memory>

namespace bb {
namespace {

struct Tree {
  explicit Tree(const char* board = "bbblue-5x", const FakeTreeOptions& o = {}) : b(load_board(board)), tree(b, o) {}
  Board b;
  testing::TempTree tree;
  int write(const std::string& p, const std::string& text) const { return write_text_file(tree.path(p), text); }
  static std::string ch(int c, const char* attr) { return "/sys/class/pwm/pwmchip0/pwm" + std::to_string(c) + "/" + attr; }
};

TEST(FakeKernel, ExportCreatesAChannelWithPeriodZero) {
  Tree t;
  EXPECT_FALSE(std::filesystem::exists(t.tree.path("/sys/class/pwm/pwmchip0/pwm0")));
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0\n"), 0);
  EXPECT_EQ(t.tree.read(Tree::ch(0, "period")), "0");
  EXPECT_EQ(t.tree.read(Tree::ch(0, "duty_cycle")), "0");
  EXPECT_EQ(t.tree.read(Tree::ch(0, "enable")), "0");
  EXPECT_EQ(t.tree.read(Tree::ch(0, "polarity")), "normal");
  EXPECT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), EBUSY);
  EXPECT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "2"), ENODEV);  // npwm 2
  EXPECT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "one"), EINVAL);
  EXPECT_EQ(t.write("/sys/class/pwm/pwmchip0/unexport", "1"), ENODEV);
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/unexport", "0"), 0);
  EXPECT_FALSE(std::filesystem::exists(t.tree.path("/sys/class/pwm/pwmchip0/pwm0")));
}

TEST(FakeKernel, VendorKernelsNameTheChannelByChip) {
  EXPECT_TRUE(pwm_vendor_channel_names("4.14.108-ti-r143"));
  EXPECT_TRUE(pwm_vendor_channel_names("4.19.94-ti-r73"));
  EXPECT_FALSE(pwm_vendor_channel_names("4.9.147-ti-r121"));
  EXPECT_FALSE(pwm_vendor_channel_names("5.10.168-ti-r73"));
  EXPECT_FALSE(pwm_vendor_channel_names("4.19.94"));  // mainline 4.19: pwmM
  Tree t("bbblue-4x-ti");  // its fake tree is a 4.19-ti kernel
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "1"), 0);
  EXPECT_TRUE(std::filesystem::is_directory(t.tree.path("/sys/class/pwm/pwmchip0/pwm-0:1")));
}

TEST(FakeKernel, PeriodZeroRefusesEveryOtherWrite) {
  Tree t;
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "0"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "enable"), "1"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "enable"), "0"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "polarity"), "normal"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "period"), "0"), EINVAL);
  EXPECT_EQ(t.tree.read(Tree::ch(0, "duty_cycle")), "0");  // a refused write leaves the file as it was
  EXPECT_EQ(t.tree.kernel().refusals(), 5);
  ASSERT_EQ(t.write(Tree::ch(0, "period"), "40000"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "0"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "enable"), "1"), 0);
}

TEST(FakeKernel, DutyAbovePeriodAndPeriodBelowDutyAreRefused) {
  Tree t;
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  ASSERT_EQ(t.write(Tree::ch(0, "period"), "40000"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "40001"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "40000"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "period"), "39999"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "period"), "2000000000"), ERANGE);  // above 1 s
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "-1"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "12.5"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "0x100\n"), 0);  // kstrtou64 base 0
  EXPECT_EQ(t.tree.read(Tree::ch(0, "duty_cycle")), "0x100");
  EXPECT_EQ(t.write(Tree::ch(0, "enable"), "2"), EINVAL);
}

TEST(FakeKernel, TheTwoChannelsOfAnEhrpwmShareOnePeriod) {
  Tree t;
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "1"), 0);
  ASSERT_EQ(t.write(Tree::ch(0, "period"), "40000"), 0);
  EXPECT_EQ(t.write(Tree::ch(1, "period"), "20000"), EINVAL);
  EXPECT_EQ(t.write(Tree::ch(1, "period"), "40000"), 0);
  // Unexported, a channel's period no longer binds the other.
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/unexport", "1"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "period"), "50000"), 0);
}

TEST(FakeKernel, PolarityChangesOnlyWhileDisabled) {
  Tree t;
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  ASSERT_EQ(t.write(Tree::ch(0, "period"), "40000"), 0);
  ASSERT_EQ(t.write(Tree::ch(0, "enable"), "1"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "polarity"), "inversed"), EBUSY);
  EXPECT_EQ(t.write(Tree::ch(0, "polarity"), "normal"), 0);  // no change
  EXPECT_EQ(t.write(Tree::ch(0, "polarity"), "backwards"), EINVAL);
  ASSERT_EQ(t.write(Tree::ch(0, "enable"), "0"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "polarity"), "inversed"), 0);
}

TEST(FakeKernel, CounterCeilingEnableAndCount) {
  Tree t;
  const std::string c = "/sys/bus/counter/devices/counter0/count0/";
  EXPECT_EQ(t.tree.read(c + "ceiling"), "0");  // reset value
  EXPECT_EQ(t.write(c + "count", "1"), EINVAL);  // above the ceiling
  EXPECT_EQ(t.write(c + "ceiling", "4294967296"), ERANGE);
  EXPECT_EQ(t.write(c + "ceiling", "4294967295"), 0);
  EXPECT_EQ(t.write(c + "count", "1000"), 0);
  EXPECT_EQ(t.write(c + "enable", "maybe"), EINVAL);
  EXPECT_EQ(t.write(c + "enable", "1"), 0);
  EXPECT_EQ(t.write(c + "enable", "off"), 0);
  EXPECT_EQ(t.write(c + "function", "quadrature x2"), EINVAL);
  EXPECT_EQ(t.write(c + "function", "quadrature x4"), 0);
}

TEST(FakeKernel, CounterWrapsAtItsCeiling) {
  EXPECT_EQ(counter_after(0, 5, 0), 0U);  // ceiling 0: never counts
  EXPECT_EQ(counter_after(0, 5, 0xFFFFFFFFULL), 5U);
  EXPECT_EQ(counter_after(0, -1, 0xFFFFFFFFULL), 0xFFFFFFFFULL);
  EXPECT_EQ(counter_after(0xFFFFFFFEULL, 3, 0xFFFFFFFFULL), 1U);
  EXPECT_EQ(counter_after(2, -5, 9), 7U);
  EXPECT_EQ(counter_after(7, 25, 9), 2U);
  EXPECT_EQ(counter_after(3, -30, 9), 3U);
}

TEST(FakeKernel, LegacyEqepAttributes) {
  Tree t("bbblue-4x-ti");
  const std::string d = t.b.encoder_left.path + "/";
  EXPECT_EQ(t.write(d + "enabled", "2"), EINVAL);
  EXPECT_EQ(t.write(d + "enabled", "1"), 0);
  EXPECT_EQ(t.write(d + "position", "-12"), 0);
  EXPECT_EQ(t.write(d + "position", "x"), EINVAL);
}

TEST(FakeKernel, DeviceSideWritesAndOtherTreesAreNotAsked) {
  Tree t;
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  SysfsFile f;
  ASSERT_EQ(f.open(t.tree.path(Tree::ch(0, "duty_cycle")), O_WRONLY), 0);
  EXPECT_FALSE(f.write_text("5"));
  EXPECT_EQ(f.last_error(), EINVAL);
  f.mark_device_side();
  EXPECT_TRUE(f.write_text("5"));
  // A path beside the root that shares its prefix is not under it.
  const std::string beside = t.tree.root() + "x";
  std::filesystem::create_directories(beside);
  EXPECT_EQ(write_text_file(beside + "/duty_cycle", "1"), ENOENT);
  std::filesystem::remove_all(beside);
}

TEST(FakeKernel, KernelsDestroyedInAnyOrderLeaveNoneDangling) {
  DeviceWriteRules* const before = installed_device_write_rules();
  const Board b = load_board("bbblue-5x");
  {
    auto ta = std::make_unique<testing::TempTree>(b);
    auto tb = std::make_unique<testing::TempTree>(b);  // each installs a kernel: tb's is the newest
    ASSERT_EQ(installed_device_write_rules(), &tb->kernel());
    auto c = std::make_unique<FakeKernel>(tb->root());
    EXPECT_EQ(installed_device_write_rules(), c.get());
    ta.reset();  // the oldest first: the newest stays installed
    EXPECT_EQ(installed_device_write_rules(), c.get());
    c.reset();
    EXPECT_EQ(installed_device_write_rules(), &tb->kernel());
    tb.reset();
  }
  EXPECT_EQ(installed_device_write_rules(), before);  // the rules below the first kernel, not a destroyed one
}

TEST(FakeKernel, EventsKeepEveryWriteInOrder) {
  Tree t;
  t.tree.kernel().clear_events();
  ASSERT_EQ(t.write("/sys/class/pwm/pwmchip0/export", "0"), 0);
  EXPECT_EQ(t.write(Tree::ch(0, "duty_cycle"), "0"), EINVAL);
  t.tree.kernel().note("gpio x:1", "1");
  const auto ev = t.tree.kernel().events();
  ASSERT_EQ(ev.size(), 3U);
  EXPECT_EQ(ev[0].path, "/sys/class/pwm/pwmchip0/export");
  EXPECT_EQ(ev[0].value, "0");
  EXPECT_EQ(ev[1].path, Tree::ch(0, "duty_cycle"));
  EXPECT_EQ(ev[1].err, EINVAL);
  EXPECT_EQ(ev[2].path, "gpio x:1");
}

}  // namespace
}  // namespace bb
