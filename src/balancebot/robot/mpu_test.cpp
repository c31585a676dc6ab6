/// MPU-9250 driver against the register-level fake: set-up registers, SI
/// conversion with the board rotation, stale samples, bus errors, identity,
/// and the kernel-driver refusal of the i2c-dev bus.
#include "balancebot/robot/mpu.hpp"

#include "balancebot/robot/fake_mpu.hpp"
#include "balancebot/robot/sysfs.hpp"
#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <numbers>
#include <optional>

namespace bb {
namespace {

Mpu9250::Options fast(double rate_hz = 100.0) {
  Mpu9250::Options o;
  o.rate_hz = rate_hz;
  o.reset_wait_s = 0.015;  // the chip answers 11 ms after H_RESET (FakeMpu::kStartUp)
  return o;
}

/// What the driver's set-up on `chip` throws; nothing (and a test failure) if it sets the chip up.
std::optional<DeviceError> set_up_error(FakeMpu& chip, const Mpu9250::Options& o = fast()) {
  try {
    Mpu9250 mpu(chip, ImuBoardParams{}, o);
  } catch (const DeviceError& e) {
    return e;
  }
  ADD_FAILURE() << "set up a chip that should have been refused";
  return std::nullopt;
}

/// What opening the IMU's i2c-dev bus under `root` throws; nothing (and a test failure) if it opens.
std::optional<DeviceError> open_error(const std::string& root, const ImuBoardParams& imu) {
  try {
    (void)open_i2c_register_bus(root, imu);
  } catch (const DeviceError& e) {
    return e;
  }
  ADD_FAILURE() << "opened a bus that should have been refused";
  return std::nullopt;
}

TEST(Mpu, SetUpWritesRangesLowPassAndDivider) {
  FakeMpu chip;
  ImuBoardParams p;  // 2000 deg/s, 8 g, 41 Hz, falling edge
  Mpu9250 mpu(chip, p, fast(100.0));
  EXPECT_EQ(chip.resets(), 1);
  EXPECT_EQ(chip.reg(mpu_reg::kSmplrtDiv), 9);           // 1000 / (1 + 9) = 100 Hz
  EXPECT_EQ(chip.reg(mpu_reg::kGyroConfig), 3 << 3);     // FS_SEL 3 = 2000 deg/s
  EXPECT_EQ(chip.reg(mpu_reg::kAccelConfig), 2 << 3);    // 8 g
  EXPECT_EQ(chip.reg(mpu_reg::kConfig), 3);              // DLPF_CFG 3 = 41 Hz
  EXPECT_EQ(chip.reg(mpu_reg::kAccelConfig2), 3);
  EXPECT_EQ(chip.reg(mpu_reg::kIntPinCfg), 0x80 | 0x20 | 0x10);  // active low, latched, any-read clear
  EXPECT_EQ(chip.reg(mpu_reg::kIntEnable), 0x01);
  EXPECT_EQ(chip.reg(mpu_reg::kPwrMgmt1), 0x01);
  EXPECT_EQ(mpu.who_am_i(), 0x71);
}

TEST(Mpu, ResetWaitShorterThanTheStartUpIsRefused) {
  // After H_RESET the chip does not answer for its start-up time (11 ms typical).
  FakeMpu chip;
  Mpu9250::Options o = fast();
  o.reset_wait_s = 0.0;
  const auto e = set_up_error(chip, o);
  ASSERT_TRUE(e) << "set up a chip that was not answering";
  EXPECT_EQ(e->error_number(), EREMOTEIO);
  EXPECT_NE(std::string(e->what()).find("writing register 0x6b failed"), std::string::npos) << e->what();
}

TEST(Mpu, SetUpLeavesIntReleased) {
  // A sample at every transaction of the set-up (the clock runs 10 ms a look,
  // the sample period once SMPLRT_DIV is set): whatever latched INT during
  // it, the set-up ends with the pin released.
  FakeMpu chip;
  auto t = FakeMpu::Clock::time_point{} + std::chrono::hours(1);
  chip.set_clock([&t] { return t += std::chrono::milliseconds(10); });
  chip.hold_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  Mpu9250::Options o = fast();
  o.reset_wait_s = 0.0;  // the fake clock runs past the start-up on its own
  Mpu9250 mpu(chip, ImuBoardParams{}, o);
  EXPECT_GT(chip.int_assertions(), 0) << "no sample landed after RAW_RDY_EN: the test proves nothing";
  EXPECT_FALSE(chip.int_asserted());
}

TEST(Mpu, RateDivider) {
  EXPECT_EQ(mpu_rate_divider(1000.0), 0);
  EXPECT_EQ(mpu_rate_divider(200.0), 4);
  EXPECT_EQ(mpu_rate_divider(125.0), 7);
  EXPECT_THROW(mpu_rate_divider(300.0), std::invalid_argument);  // 1000/300 - 1 = 2.33
  EXPECT_THROW(mpu_rate_divider(2.0), std::invalid_argument);    // div 499 > 255
}

TEST(Mpu, ConvertsToSiInTheBodyFrame) {
  FakeMpu chip;
  ImuBoardParams p;
  p.gyro_range_dps = 500;
  p.accel_range_g = 4;
  p.rotation << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // body = [x, -z, y] of the chip
  Mpu9250 mpu(chip, p, fast());
  // Raw counts: accel x = 8192 (1 g at 4 g range: 8192 LSB/g), y = 0, z = -4096 (-0.5 g);
  // gyro z = 6550 (100 deg/s at 65.5 LSB/(deg/s)); temp 3339 -> 21 + 3339/333.87 = 31.0 degC.
  chip.set_raw({8192, 0, -4096}, 3339, {0, 0, 6550});
  ImuSample s;
  ASSERT_TRUE(mpu.read(s));
  EXPECT_TRUE(s.fresh);
  const double g = 9.80665;
  EXPECT_NEAR(s.accel_mps2[0], g, 1e-9);
  EXPECT_NEAR(s.accel_mps2[1], 0.5 * g, 1e-9);  // -chip z
  EXPECT_NEAR(s.accel_mps2[2], 0.0, 1e-9);      // chip y
  EXPECT_NEAR(s.gyro_radps[1], -6550.0 * 500.0 / 32768.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(s.gyro_radps[1], -100.0 * std::numbers::pi / 180.0, 2e-3);
  EXPECT_NEAR(s.temp_c, 21.0 + 3339.0 / 333.87, 1e-9);
}

TEST(Mpu, SecondReadWithoutNewDataIsStale) {
  FakeMpu chip;
  Mpu9250 mpu(chip, ImuBoardParams{}, fast());
  chip.set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  ImuSample s;
  ASSERT_TRUE(mpu.read(s));
  EXPECT_TRUE(s.fresh);
  ASSERT_TRUE(mpu.read(s));
  EXPECT_FALSE(s.fresh);
}

TEST(Mpu, BusErrorFailsTheRead) {
  FakeMpu chip;
  Mpu9250 mpu(chip, ImuBoardParams{}, fast());
  chip.fail_next(1, EIO);
  ImuSample s;
  EXPECT_FALSE(mpu.read(s));
  EXPECT_EQ(mpu.last_error(), EIO);
  chip.set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  EXPECT_TRUE(mpu.read(s));  // the next transaction works again
}

TEST(Mpu, WrongWhoAmIIsRefused) {
  FakeMpu chip(0x68);  // an MPU-6050
  const auto e = set_up_error(chip);
  ASSERT_TRUE(e);
  EXPECT_NE(std::string(e->what()).find("WHO_AM_I reads 0x68"), std::string::npos) << e->what();
}

TEST(Mpu, NoAnswerIsRefusedWithTheErrno) {
  FakeMpu chip;
  chip.fail_always(true, ENXIO);
  const auto e = set_up_error(chip);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error_number(), ENXIO);
  EXPECT_NE(std::string(e->what()).find(errno_text(ENXIO)), std::string::npos) << e->what();
}

TEST(Mpu, RegisterThatDoesNotReadBackIsRefused) {
  FakeMpu chip;
  chip.make_read_only(mpu_reg::kGyroConfig);
  const auto e = set_up_error(chip);
  ASSERT_TRUE(e);
  EXPECT_NE(std::string(e->what()).find("register 0x1b reads back 0x00"), std::string::npos) << e->what();
}

TEST(Mpu, WrongRangeInTheDriverWouldShow) {
  // The fake converts with the ranges the driver programmed, so the driver's
  // own scale must agree: 1 g in gives 1 g out at every accel range.
  for (int range : {2, 4, 8, 16}) {
    FakeMpu chip;
    ImuBoardParams p;
    p.accel_range_g = range;
    Mpu9250 mpu(chip, p, fast());
    chip.set_sample({0, 0, 9.80665}, {0, 0.5, 0}, 25);
    ImuSample s;
    ASSERT_TRUE(mpu.read(s));
    EXPECT_NEAR(s.accel_mps2[2], 9.80665, 2.0 * range * 9.80665 / 32768.0) << range;
    EXPECT_NEAR(s.gyro_radps[1], 0.5, 2000.0 / 32768.0 * std::numbers::pi / 180.0) << range;
  }
}

TEST(I2cBus, KernelDriverBoundIsRefusedNamingItAndTheUnbind) {
  FakeTreeOptions o;
  o.kernel_imu_driver = true;
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b, o);
  EXPECT_EQ(kernel_driver_of(tree.root(), b.imu.sysfs_device), "inv-mpu6050-i2c");
  const auto e = open_error(tree.root(), b.imu);
  ASSERT_TRUE(e);
  const std::string m = e->what();
  EXPECT_NE(m.find("inv-mpu6050-i2c"), std::string::npos) << m;
  EXPECT_NE(m.find("echo 2-0068 | sudo tee /sys/bus/i2c/drivers/inv-mpu6050-i2c/unbind"), std::string::npos) << m;
}

TEST(I2cBus, MissingDeviceNamesPathAndErrno) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  std::filesystem::remove(tree.path("/dev/i2c-2"));
  const auto e = open_error(tree.root(), b.imu);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->path(), tree.path("/dev/i2c-2"));
  EXPECT_NE(std::string(e->what()).find("No such file or directory"), std::string::npos) << e->what();
  EXPECT_NE(std::string(e->what()).find("modprobe i2c-dev"), std::string::npos) << e->what();
}

TEST(I2cBus, PlainFileIsNotAnI2cDevice) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  const auto e = open_error(tree.root(), b.imu);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->error_number(), ENOTTY) << e->what();
}

}  // namespace
}  // namespace bb
