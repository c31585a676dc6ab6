/// Board file: the built-in boards load; every kind of bad board file is
/// refused with file, line, key and reason.
#include "balancebot/robot/board.hpp"
#include "balancebot/core/test_line_edit.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

std::vector<ConfigIssue> issues_of(const std::string& yaml) {
  try {
    (void)load_board_text(yaml, "board.yaml");
  } catch (const BoardError& e) {
    return e.issues();
  }
  ADD_FAILURE() << "the board was accepted";
  return {};
}

/// The 5.x board with the line holding `needle` replaced (or removed); `line_out` gets its number.
std::string board_with(const std::string& needle, const std::string& replacement, int* line_out = nullptr) {
  const LineEdit e = replace_line(builtin_board_yaml("bbblue-5x"), needle, replacement);
  EXPECT_TRUE(e.found) << needle;
  if (line_out) *line_out = e.line;
  return e.text;
}

TEST(Board, BuiltinBoardsLoad) {
  ASSERT_EQ(builtin_board_names().size(), 2u);
  const Board b4 = load_board("bbblue-4x-ti");
  EXPECT_EQ(b4.name, "bbblue-4x-ti");
  EXPECT_EQ(b4.encoder_left.interface, EncoderInterface::eqep);
  EXPECT_EQ(b4.dsm.uart, "/dev/ttyS4");
  const Board b5 = load_board("bbblue-5x");
  EXPECT_EQ(b5.encoder_left.interface, EncoderInterface::counter);
  EXPECT_EQ(b5.imu.i2c_address, 0x68);  // written 0x68 in the file: hex is read
  EXPECT_EQ(b5.imu.data_ready.gpio.line, 21);
  EXPECT_EQ(b5.motors.right.polarity, -1);
  EXPECT_NEAR(b5.adc.battery.scale_v * 4095.0, 1.8 * 11.0, 1e-9);
}

// Both librobotcontrol users balance about the chip's x axis (the ROB 550
// template: ORIENTATION_Z_UP, theta = TB_PITCH_X), so on the built-in boards a
// rotation about chip x must be pitch (about body y, the wheel axis) and chip
// z must stay up. With the identity rotation chip x was body x: roll.
TEST(Board, DefaultOrientationBalancesTheWrongAxis) {
  for (const auto& name : builtin_board_names()) {
    const Eigen::Matrix3d r = load_board(name).imu.rotation;
    // A forward lean (+pitch about body y, left) is +rotation about chip x.
    EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY())) << name << ":\n" << r;
    EXPECT_TRUE((r * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ())) << name << ":\n" << r;
    // Body forward is chip -y (chip y points backward).
    EXPECT_TRUE((r.transpose() * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY())) << name << ":\n" << r;
  }
}

TEST(Board, UnknownKeyNamesFileLineAndKey) {
  int line = 0;
  const auto issues = issues_of(board_with("  gyro_range_dps:", "  gyro_range_dps: 2000\n  gyro_colour: red", &line));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "imu.gyro_colour");
  EXPECT_EQ(issues[0].line, line + 1);
  EXPECT_NE(issues[0].str().find("board.yaml:" + std::to_string(line + 1) + ":3: imu.gyro_colour: unknown key"), std::string::npos)
      << issues[0].str();
}

TEST(Board, MissingKeyIsReported) {
  const auto issues = issues_of(board_with("  i2c_device:", ""));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "imu.i2c_device");
  EXPECT_NE(issues[0].reason.find("missing key"), std::string::npos);
}

TEST(Board, RotationMustBeOrthonormal) {
  int line = 0;
  const auto issues = issues_of(board_with("  rotation:", "  rotation: [[1, 0, 0], [0, 1, 0], [0, 0.5, 1]]", &line));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "imu.rotation");
  EXPECT_EQ(issues[0].line, line);
  EXPECT_NE(issues[0].reason.find("orthonormal"), std::string::npos) << issues[0].str();
}

TEST(Board, RotationMustNotBeAReflection) {
  const auto issues = issues_of(board_with("  rotation:", "  rotation: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]"));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].reason.find("det -1"), std::string::npos) << issues[0].str();
}

TEST(Board, SignedPermutationRotationIsAccepted) {
  // librobotcontrol's ORIENTATION_Y_UP: body = [x, -z, y] of the chip.
  const Board b = load_board_text(board_with("  rotation:", "  rotation: [[1, 0, 0], [0, 0, -1], [0, 1, 0]]"), "b.yaml");
  EXPECT_DOUBLE_EQ(b.imu.rotation(1, 2), -1.0);
}

TEST(Board, ValuesOutsideTheirSetsAreRefused) {
  EXPECT_EQ(issues_of(board_with("  gyro_range_dps:", "  gyro_range_dps: 300"))[0].key, "imu.gyro_range_dps");
  EXPECT_EQ(issues_of(board_with("  dlpf_hz:", "  dlpf_hz: 100"))[0].key, "imu.dlpf_hz");
  const auto sign = issues_of(board_with("  sign: 1", "  sign: 0"));
  ASSERT_EQ(sign.size(), 1u);
  EXPECT_EQ(sign[0].key, "encoder_left.sign");
  const auto iface = issues_of(board_with("  interface: counter", "  interface: quadrature"));
  ASSERT_EQ(iface.size(), 1u);
  EXPECT_NE(iface[0].reason.find("must be one of eqep, counter"), std::string::npos);
}

TEST(Board, PinmuxIsOptionalAndItsModesMustFitTheMask) {
  // A board file written before the pinmux section still loads, with no pad to check.
  std::string yaml = builtin_board_yaml("bbblue-5x");
  const Board full = load_board_text(yaml, "b.yaml");
  EXPECT_EQ(full.pinmux.encoder_left_a.offset, 0x9a0);
  EXPECT_EQ(full.pinmux.encoder_left_a.mode, 1);
  EXPECT_EQ(full.pinmux.base, 0x44e10000);
  const Board none = load_board_text(yaml.substr(0, yaml.find("pinmux:")), "b.yaml");
  EXPECT_TRUE(none.pinmux.pins_file.empty());
  EXPECT_EQ(none.pinmux.encoder_left_a.offset, 0);
  const auto issues = issues_of(board_with("  motor_standby:", "  motor_standby: {offset: 0x9b4, mode: 9}"));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "pinmux.motor_standby.mode");
  EXPECT_NE(issues[0].reason.find("must fit in pinmux.mode_mask (7), got 9"), std::string::npos) << issues[0].str();
}

TEST(Board, SameChannelForBothMotorsIsRefused) {
  const auto issues = issues_of(board_with("    pwm_channel: 1", "    pwm_channel: 0"));
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key, "motors.right.pwm_channel");
}

TEST(Board, MissingFileNamesTheBuiltins) {
  try {
    (void)load_board("/nonexistent/board.yaml");
    FAIL();
  } catch (const BoardError& e) {
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bbblue-5x"), std::string::npos) << e.what();
  }
}

TEST(Board, MalformedYamlGivesLineAndColumn) {
  const auto issues = issues_of("name: x\nimu: [1, 2\n");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_GT(issues[0].line, 0);
  EXPECT_NE(issues[0].reason.find("malformed YAML"), std::string::npos);
}

TEST(Board, RootedPaths) {
  EXPECT_EQ(rooted("/", "/dev/i2c-2"), "/dev/i2c-2");
  EXPECT_EQ(rooted("", "/dev/i2c-2"), "/dev/i2c-2");
  EXPECT_EQ(rooted("/tmp/t/", "/sys/x"), "/tmp/t/sys/x");
}

TEST(Board, ReferenceListsEveryKey) {
  const std::string md = board_reference_markdown();
  for (const char* key : {"`imu.data_ready.gpio.chip`", "`encoder_left.interface`", "`motors.standby.line`", "`adc.battery.scale_v`",
                          "`dsm.uart`", "`leds.green`", "`match.kernel_major_min`"})
    EXPECT_NE(md.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace bb
