#pragma once
/// @file fake_mpu.hpp
/// A register-level MPU-9250 behind the RegisterBus interface, for tests and
/// for rehearsing without hardware, as strict as the chip (MPU-9250 Register
/// Map RM-MPU-9250A-00 rev 1.4, Product Specification PS-MPU-9250A-01 rev 1.0):
///   - 128 registers at their reset values (0, PWR_MGMT_1 0x01, WHO_AM_I);
///     writing PWR_MGMT_1 H_RESET resets them, and the chip then does not
///     answer for kStartUp (the transaction fails as i2c-omap fails a NACK:
///     EREMOTEIO);
///   - INT_STATUS RAW_DATA_RDY set by each new sample; reading INT_STATUS
///     clears it (with INT_PIN_CFG INT_ANYRD_2CLEAR, any read does);
///   - the INT pin: a new sample asserts it when INT_ENABLE has RAW_RDY_EN.
///     With INT_PIN_CFG LATCH_INT_EN it stays asserted until the status is
///     cleared, and a sample while it is asserted makes no new edge; without,
///     it is a 50 us pulse per sample (PS 3.4.2 t_INT), one edge each. ACTL
///     makes it active low; OPEN makes it open drain (not driven when high).
///     connect_int() wires it to a FakeGpio line, whose level then follows it;
///   - physical values stored as the raw counts the configured full-scale
///     ranges give (so a driver that sets or reads the ranges wrongly gets
///     wrong numbers);
///   - a held sample (hold_sample) is sampled on the steady clock at the
///     configured rate, 1 kHz / (1 + SMPLRT_DIV): RAW_DATA_RDY (and INT) at
///     most once per sample period, not on every read. A GpioEdge waiting on
///     the connected line sleeps until the next such sample when it is due
///     within the wait's timeout.
/// Bus failures can be injected.

#include "balancebot/robot/gpio.hpp"
#include "balancebot/robot/register_bus.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

namespace bb {

class FakeMpu : public RegisterBus {
 public:
  using Clock = std::chrono::steady_clock;
  /// After H_RESET the chip answers again once its start-up time for register
  /// read/write has passed: PS-MPU-9250A-01 rev 1.0, 3.4.2 A.C. Electrical
  /// Characteristics, "Start-up time for register read/write, from power-up:
  /// 11 ms typ, 100 ms max" (the typical figure; the driver waits the maximum).
  static constexpr std::chrono::milliseconds kStartUp{11};

  explicit FakeMpu(std::uint8_t who_am_i = 0x71);
  ~FakeMpu() override;
  FakeMpu(const FakeMpu&) = delete;
  FakeMpu& operator=(const FakeMpu&) = delete;

  bool write_reg(std::uint8_t reg, std::uint8_t value) noexcept override;
  bool read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return err_; }
  [[nodiscard]] std::string describe() const override { return "fake MPU-9250"; }

  /// A new sample in the chip frame, converted with the ranges now in
  /// GYRO_CONFIG / ACCEL_CONFIG (saturating at the int16 limits); sets
  /// RAW_DATA_RDY and raises INT as configured. Ends a hold_sample.
  void set_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c);
  /// Holds a sample: the chip streams it at its configured rate (one new
  /// sample per period on the steady clock, seen at the next transaction or
  /// GpioEdge wait), converted with the ranges configured at that time, until
  /// set_sample/set_raw/clear_hold (a chip measuring a constant signal).
  void hold_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c);
  /// Ends a hold: no new samples until set_sample/set_raw.
  void clear_hold() { holding_ = false; }
  /// A new sample of raw counts; sets RAW_DATA_RDY and raises INT as configured.
  void set_raw(const std::array<std::int16_t, 3>& accel, std::int16_t temp, const std::array<std::int16_t, 3>& gyro);

  /// Wires the INT pin to `ref` of `gpio`: the line's level follows the pin
  /// from now on (a connection that already exists is replaced).
  void connect_int(FakeGpio& gpio, const GpioRef& ref);
  /// Cuts the wire: the line's level follows its pull.
  void disconnect_int();
  [[nodiscard]] bool int_connected() const { return !line_.expired(); }
  /// The INT pin is asserted (its active level, ACTL), whether or not wired.
  [[nodiscard]] bool int_asserted() const { return int_asserted_; }
  /// Edges the INT pin made towards its asserted level.
  [[nodiscard]] int int_assertions() const { return int_assertions_; }

  /// The time source (default the steady clock). With another clock a
  /// GpioEdge wait does not sleep; it sees the samples due at that clock's now.
  void set_clock(std::function<Clock::time_point()> clock) {
    clock_ = std::move(clock);
    real_clock_ = false;
  }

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
  /// A new sample is in the data registers: RAW_DATA_RDY, and INT as configured.
  void new_sample() noexcept;
  /// The status was cleared: a latched INT is released.
  void clear_status() noexcept;
  /// The pin's level onto the wired line.
  void update_pin() noexcept;
  /// Streams the held sample up to the clock's now.
  void run_clock() noexcept;
  /// A GpioEdge on the wired line waits up to `timeout_s`.
  void on_wait(double timeout_s) noexcept;
  [[nodiscard]] Clock::duration sample_period() const noexcept;
  void reset() noexcept;

  bool holding_ = false;
  std::array<double, 3> held_accel_{}, held_gyro_{};
  double held_temp_ = 0.0;
  Clock::time_point next_sample_{};   ///< when the held sample is next sampled
  Clock::time_point answer_from_{};   ///< no answer before (start-up after H_RESET)
  std::function<Clock::time_point()> clock_ = [] { return Clock::now(); };
  bool real_clock_ = true;
  bool int_asserted_ = false;
  int int_assertions_ = 0;
  std::weak_ptr<FakeGpio::Line> line_;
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
