#include "balancebot/robot/fake_mpu.hpp"

#include "balancebot/robot/mpu.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bb {

namespace {
std::int16_t saturate(double counts) {
  return static_cast<std::int16_t>(std::clamp(std::round(counts), -32768.0, 32767.0));
}
}  // namespace

FakeMpu::FakeMpu(std::uint8_t who_am_i) : who_am_i_(who_am_i) {
  reset();
  resets_ = 0;
}

void FakeMpu::reset() noexcept {
  // Reset values: every register 0 except PWR_MGMT_1 (0x01) and WHO_AM_I.
  regs_.fill(0);
  regs_[mpu_reg::kPwrMgmt1] = 0x01;
  regs_[mpu_reg::kWhoAmI] = who_am_i_;
  ++resets_;
}

bool FakeMpu::failing() noexcept {
  if (fail_always_ || fail_count_ > 0) {
    if (fail_count_ > 0) --fail_count_;
    err_ = fail_err_;
    return true;
  }
  return false;
}

bool FakeMpu::write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
  if (failing()) return false;
  if (reg >= regs_.size()) {
    err_ = 6;  // ENXIO
    return false;
  }
  if (reg == mpu_reg::kPwrMgmt1 && (value & mpu_reg::kHReset)) {
    reset();
    return true;
  }
  if (reg == mpu_reg::kWhoAmI || read_only_[reg]) return true;
  regs_[reg] = value;
  return true;
}

bool FakeMpu::read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept {
  if (failing()) return false;
  if (reg + n > regs_.size()) {
    err_ = 6;  // ENXIO
    return false;
  }
  ++reads_;
  if (holding_) convert(held_accel_, held_gyro_, held_temp_);
  std::copy_n(regs_.begin() + reg, n, out);
  // Reading INT_STATUS (or, with INT_ANYRD_2CLEAR, any register) clears it.
  if ((reg <= mpu_reg::kIntStatus && reg + n > mpu_reg::kIntStatus) || (regs_[mpu_reg::kIntPinCfg] & mpu_reg::kAnyReadClear))
    regs_[mpu_reg::kIntStatus] = 0;
  return true;
}

void FakeMpu::set_raw(const std::array<std::int16_t, 3>& accel, std::int16_t temp, const std::array<std::int16_t, 3>& gyro) {
  holding_ = false;
  put_raw(accel, temp, gyro);
}

void FakeMpu::put_raw(const std::array<std::int16_t, 3>& accel, std::int16_t temp, const std::array<std::int16_t, 3>& gyro) noexcept {
  auto put = [&](std::uint8_t at, std::int16_t v) {
    const auto u = static_cast<std::uint16_t>(v);
    regs_[at] = static_cast<std::uint8_t>(u >> 8);
    regs_[at + 1] = static_cast<std::uint8_t>(u & 0xFF);
  };
  for (std::uint8_t i = 0; i < 3; ++i) put(static_cast<std::uint8_t>(mpu_reg::kAccelXoutH + 2 * i), accel[i]);
  put(mpu_reg::kAccelXoutH + 6, temp);
  for (std::uint8_t i = 0; i < 3; ++i) put(static_cast<std::uint8_t>(mpu_reg::kAccelXoutH + 8 + 2 * i), gyro[i]);
  regs_[mpu_reg::kIntStatus] |= mpu_reg::kRawDataRdy;
}

void FakeMpu::set_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c) {
  holding_ = false;
  convert(accel_mps2, gyro_radps, temp_c);
}

void FakeMpu::hold_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c) {
  holding_ = true;
  held_accel_ = accel_mps2;
  held_gyro_ = gyro_radps;
  held_temp_ = temp_c;
}

void FakeMpu::convert(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c) noexcept {
  const int gyro_dps = 250 << ((regs_[mpu_reg::kGyroConfig] >> 3) & 3);
  const int accel_g = 2 << ((regs_[mpu_reg::kAccelConfig] >> 3) & 3);
  const double a_lsb = 32768.0 / (accel_g * mpu_reg::kStandardGravity);
  const double g_lsb = 32768.0 / (gyro_dps * std::numbers::pi / 180.0);
  std::array<std::int16_t, 3> a{}, g{};
  for (std::size_t i = 0; i < 3; ++i) {
    a[i] = saturate(accel_mps2[i] * a_lsb);
    g[i] = saturate(gyro_radps[i] * g_lsb);
  }
  put_raw(a, saturate((temp_c - mpu_reg::kTempOffsetC) * mpu_reg::kTempSensitivity), g);
}

}  // namespace bb
