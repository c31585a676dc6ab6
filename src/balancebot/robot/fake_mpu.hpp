#pragma once
/// @file fake_mpu.hpp
/// A register-level MPU-9250 behind the RegisterBus interface, for tests and
/// for rehearsing without hardware: 128 registers, WHO_AM_I, reset by
/// PWR_MGMT_1 H_RESET, INT_STATUS RAW_DATA_RDY set by each new sample and
/// cleared by reading it, and physical values stored as the raw counts the
/// configured full-scale ranges give (so a driver that sets or reads the ranges
/// wrongly gets wrong numbers). Bus failures can be injected.

#include "balancebot/robot/register_bus.hpp"

#include <array>
#include <cstdint>

namespace bb {

class FakeMpu : public RegisterBus {
 public:
  explicit FakeMpu(std::uint8_t who_am_i = 0x71);

  bool write_reg(std::uint8_t reg, std::uint8_t value) noexcept override;
  bool read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return err_; }
  [[nodiscard]] std::string describe() const override { return "fake MPU-9250"; }

  /// A new sample in the chip frame, converted with the ranges now in
  /// GYRO_CONFIG / ACCEL_CONFIG (saturating at the int16 limits); sets RAW_DATA_RDY.
  void set_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c);
  /// Holds a sample: every read sees it as new (RAW_DATA_RDY set), converted
  /// with the ranges configured at that time, until hold_sample is cleared by
  /// set_sample/set_raw (a chip streaming a constant signal).
  void hold_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c);
  /// A new sample of raw counts; sets RAW_DATA_RDY.
  void set_raw(const std::array<std::int16_t, 3>& accel, std::int16_t temp, const std::array<std::int16_t, 3>& gyro);

  [[nodiscard]] std::uint8_t reg(std::uint8_t r) const { return regs_[r & 0x7F]; }
  void set_reg(std::uint8_t r, std::uint8_t v) { regs_[r & 0x7F] = v; }
  /// The next `n` transactions fail with `err`.
  void fail_next(int n, int err = 5 /* EIO */) {
    fail_count_ = n;
    fail_err_ = err;
  }
  /// Every transaction fails (the chip is gone) until called with false.
  void fail_always(bool on, int err = 5 /* EIO */) {
    fail_always_ = on;
    fail_err_ = err;
  }
  /// Registers that ignore writes (a chip that does not take a setting).
  void make_read_only(std::uint8_t r) { read_only_[r & 0x7F] = true; }
  [[nodiscard]] int resets() const { return resets_; }
  [[nodiscard]] int reads() const { return reads_; }

 private:
  bool failing() noexcept;
  void convert(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c) noexcept;
  void put_raw(const std::array<std::int16_t, 3>& accel, std::int16_t temp, const std::array<std::int16_t, 3>& gyro) noexcept;
  bool holding_ = false;
  std::array<double, 3> held_accel_{}, held_gyro_{};
  double held_temp_ = 0.0;
  void reset() noexcept;
  std::array<std::uint8_t, 128> regs_{};
  std::array<bool, 128> read_only_{};
  std::uint8_t who_am_i_;
  int err_ = 0;
  int fail_count_ = 0;
  int fail_err_ = 5;
  bool fail_always_ = false;
  int resets_ = 0;
  int reads_ = 0;
};

}  // namespace bb
