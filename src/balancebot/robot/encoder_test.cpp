/// Encoders over fake sysfs trees: enabling, ceiling, both interfaces, the
/// 32-bit wrap, sign and read errors.
#include "balancebot/robot/encoder.hpp"

#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

TEST(Encoder, WrapDeltaCrossesTheCounterLimit) {
  EXPECT_EQ(wrap_delta32(5u, 0xFFFFFFFBu), 10);   // 0xFFFFFFFB -> 5: +10 across the wrap
  EXPECT_EQ(wrap_delta32(0xFFFFFFFEu, 3u), -5);   // 3 -> -2 as unsigned
  EXPECT_EQ(wrap_delta32(100u, 40u), 60);
}

TEST(Encoder, CounterInterfaceSetsCeilingAndEnable) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  tree.write("/sys/bus/counter/devices/counter0/count0/count", "4294967290\n");  // near the top
  SysfsEncoder e(tree.root(), b.encoder_left, "left encoder");
  EXPECT_EQ(tree.read("/sys/bus/counter/devices/counter0/count0/ceiling"), "4294967295");
  EXPECT_EQ(tree.read("/sys/bus/counter/devices/counter0/count0/enable"), "1");
  std::int64_t c = -1;
  ASSERT_TRUE(e.read(c));
  EXPECT_EQ(c, 0);  // the first reading is the origin
  tree.write("/sys/bus/counter/devices/counter0/count0/count", "4\n");  // 4294967290 -> 4: +10 through the wrap
  ASSERT_TRUE(e.read(c));
  EXPECT_EQ(c, 10);
  tree.write("/sys/bus/counter/devices/counter0/count0/count", "4294967295\n");  // back down by 5
  ASSERT_TRUE(e.read(c));
  EXPECT_EQ(c, 5);
}

TEST(Encoder, EqepInterfaceEnablesAndReadsSignedPosition) {
  const Board b = load_board("bbblue-4x-ti");
  testing::TempTree tree(b);
  const std::string dir = b.encoder_right.path;
  tree.write(dir + "/position", "-7\n");
  EncoderBoardParams p = b.encoder_right;
  p.sign = -1;
  SysfsEncoder e(tree.root(), p, "right encoder");
  EXPECT_EQ(tree.read(dir + "/enabled"), "1");
  tree.write(dir + "/position", "93\n");
  std::int64_t c = 0;
  ASSERT_TRUE(e.read(c));
  EXPECT_EQ(c, -100);  // (93 - (-7)) * sign -1
}

TEST(Encoder, ReadErrorFailsAndKeepsTheCount) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  SysfsEncoder e(tree.root(), b.encoder_right, "right encoder");
  tree.write("/sys/bus/counter/devices/counter1/count0/count", "garbage\n");
  std::int64_t c = 42;
  EXPECT_FALSE(e.read(c));
  EXPECT_EQ(c, 42);
  EXPECT_EQ(e.last_error(), EINVAL);
  tree.write("/sys/bus/counter/devices/counter1/count0/count", "3\n");
  ASSERT_TRUE(e.read(c));
  EXPECT_EQ(c, 3);
}

TEST(Encoder, MissingDeviceNamesPathAndWhatToTry) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  EncoderBoardParams p = b.encoder_left;
  p.path = "48304180";  // eQEP2: not in this tree
  try {
    SysfsEncoder e(tree.root(), p, "left encoder (E3)");
    FAIL();
  } catch (const DeviceError& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("left encoder (E3)"), std::string::npos) << m;
    EXPECT_NE(m.find("48304180"), std::string::npos) << m;
    EXPECT_NE(m.find("ti_eqep"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace bb
