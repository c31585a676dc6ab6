#include "balancebot/robot/mpu.hpp"

#include "balancebot/robot/sysfs.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <thread>

namespace bb {

namespace {
std::string register_hex(int v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02x", v);
  return buf;
}
std::int16_t be16(const std::uint8_t* p) { return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1])); }

/// The full-scale select code (bits 4:3 of GYRO_CONFIG or ACCEL_CONFIG) of
/// `value`, the i-th of the chip's four `ranges`: i << 3.
/// @throws std::invalid_argument "`must`, got VALUE" for any other value.
std::uint8_t full_scale_code(int value, const std::array<int, 4>& ranges, const std::string& must) {
  for (std::size_t i = 0; i < ranges.size(); ++i)
    if (ranges[i] == value) return static_cast<std::uint8_t>(i << 3);
  throw std::invalid_argument(must + ", got " + std::to_string(value));
}
}  // namespace

std::uint8_t mpu_dlpf_code(int dlpf_hz) {
  switch (dlpf_hz) {
    case 184: return 1;
    case 92: return 2;
    case 41: return 3;
    case 20: return 4;
    case 10: return 5;
    case 5: return 6;
    default: throw std::invalid_argument("MPU low-pass must be 184, 92, 41, 20, 10 or 5 Hz, got " + std::to_string(dlpf_hz));
  }
}

std::uint8_t mpu_gyro_fs_code(int range_dps) {
  return full_scale_code(range_dps, {250, 500, 1000, 2000}, "gyro range must be 250, 500, 1000 or 2000 deg/s");
}

std::uint8_t mpu_accel_fs_code(int range_g) {
  return full_scale_code(range_g, {2, 4, 8, 16}, "accelerometer range must be 2, 4, 8 or 16 g");
}

std::uint8_t mpu_rate_divider(double rate_hz) {
  if (!(rate_hz > 0.0)) throw std::invalid_argument("IMU sample rate must be positive");
  const double div = 1000.0 / rate_hz - 1.0;
  const double rounded = std::round(div);
  if (std::abs(div - rounded) > 1e-6 || rounded < 0.0 || rounded > 255.0)
    throw std::invalid_argument("IMU sample rate " + std::to_string(rate_hz) +
                                " Hz is not 1000 Hz / N for an integer N in [1, 256] (e.g. 100, 200, 125, 50)");
  return static_cast<std::uint8_t>(rounded);
}

Mpu9250::Mpu9250(RegisterBus& bus, const ImuBoardParams& p, const Options& o) : bus_(bus), rotation_(p.rotation) {
  const std::uint8_t dlpf = mpu_dlpf_code(p.dlpf_hz);
  const std::uint8_t gyro_fs = mpu_gyro_fs_code(p.gyro_range_dps);
  const std::uint8_t accel_fs = mpu_accel_fs_code(p.accel_range_g);
  const std::uint8_t div = mpu_rate_divider(o.rate_hz);

  std::uint8_t who = 0;
  if (!bus_.read_regs(mpu_reg::kWhoAmI, &who, 1))
    throw DeviceError("IMU", bus_.describe(), bus_.last_error(),
                      "no answer at this address: check imu.i2c_address (0x68, or 0x69 with AD0 high) and the bus");
  if (who != mpu_reg::kWhoAmI9250 && who != mpu_reg::kWhoAmI9255 && who != mpu_reg::kWhoAmI6500)
    throw DeviceError("IMU", bus_.describe(), 0,
                      "WHO_AM_I reads " + register_hex(who) + ", not an MPU-9250 (0x71), MPU-9255 (0x73) or MPU-6500 (0x70)");
  who_am_i_ = who;

  write_checked(mpu_reg::kPwrMgmt1, mpu_reg::kHReset, false);
  std::this_thread::sleep_for(std::chrono::duration<double>(o.reset_wait_s));
  write_checked(mpu_reg::kPwrMgmt1, mpu_reg::kClkPll, true);
  write_checked(mpu_reg::kPwrMgmt2, 0x00, true);
  write_checked(mpu_reg::kConfig, dlpf, true);          // FIFO_MODE 0, EXT_SYNC off, DLPF_CFG
  write_checked(mpu_reg::kSmplrtDiv, div, true);
  write_checked(mpu_reg::kGyroConfig, gyro_fs, true);   // FCHOICE_B = 00: low-pass on
  write_checked(mpu_reg::kAccelConfig, accel_fs, true);
  write_checked(mpu_reg::kAccelConfig2, dlpf, true);    // ACCEL_FCHOICE_B = 0: low-pass on
  const std::uint8_t pin = static_cast<std::uint8_t>((p.data_ready.edge == Edge::falling ? mpu_reg::kActlLow : 0) |
                                                     mpu_reg::kLatchInt | mpu_reg::kAnyReadClear);
  write_checked(mpu_reg::kIntPinCfg, pin, true);
  write_checked(mpu_reg::kIntEnable, o.data_ready_interrupt ? mpu_reg::kRawRdyEn : 0, true);
  // A sample since RAW_RDY was enabled latched INT; reading INT_STATUS
  // releases it, so the next sample makes an edge on the (already requested) line.
  std::uint8_t status = 0;
  if (!bus_.read_regs(mpu_reg::kIntStatus, &status, 1))
    throw DeviceError("IMU", bus_.describe(), bus_.last_error(), "reading INT_STATUS (0x3a) failed");

  accel_scale_ = p.accel_range_g * mpu_reg::kStandardGravity / 32768.0;
  gyro_scale_ = p.gyro_range_dps / 32768.0 * std::numbers::pi / 180.0;
}

void Mpu9250::write_checked(std::uint8_t reg, std::uint8_t value, bool verify) {
  if (!bus_.write_reg(reg, value))
    throw DeviceError("IMU", bus_.describe(), bus_.last_error(), "writing register " + register_hex(reg) + " failed");
  if (!verify) return;
  std::uint8_t back = 0;
  if (!bus_.read_regs(reg, &back, 1))
    throw DeviceError("IMU", bus_.describe(), bus_.last_error(), "reading back register " + register_hex(reg) + " failed");
  if (back != value)
    throw DeviceError("IMU", bus_.describe(), 0,
                      "register " + register_hex(reg) + " reads back " + register_hex(back) + " after writing " + register_hex(value) + " (not an MPU-9250?)");
}

bool Mpu9250::read(ImuSample& out) noexcept {
  std::uint8_t b[15];
  if (!bus_.read_regs(mpu_reg::kIntStatus, b, sizeof b)) return false;
  const std::uint8_t* d = b + 1;
  const Eigen::Vector3d a(be16(d + 0), be16(d + 2), be16(d + 4));
  const Eigen::Vector3d g(be16(d + 8), be16(d + 10), be16(d + 12));
  const Eigen::Vector3d ab = rotation_ * (a * accel_scale_);
  const Eigen::Vector3d gb = rotation_ * (g * gyro_scale_);
  for (int i = 0; i < 3; ++i) {
    out.accel_mps2[static_cast<std::size_t>(i)] = ab(i);
    out.gyro_radps[static_cast<std::size_t>(i)] = gb(i);
  }
  out.temp_c = be16(d + 6) / mpu_reg::kTempSensitivity + mpu_reg::kTempOffsetC;
  out.fresh = (b[0] & mpu_reg::kRawDataRdy) != 0;
  return true;
}

std::string Mpu9250::describe() const {
  const char* chip = who_am_i_ == mpu_reg::kWhoAmI9250 ? "MPU-9250" : who_am_i_ == mpu_reg::kWhoAmI9255 ? "MPU-9255" : "MPU-6500";
  return std::string(chip) + " on " + bus_.describe();
}

void Mpu9250::power_off() noexcept {
  (void)bus_.write_reg(mpu_reg::kPwrMgmt1, mpu_reg::kSleep);
}

}  // namespace bb
