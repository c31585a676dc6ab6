#include "balancebot/robot/fake_mpu.hpp"

#include "balancebot/robot/mpu.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <numbers>
#include <thread>

namespace bb {

namespace {
std::int16_t saturate(double counts) {
  return static_cast<std::int16_t>(std::clamp(std::round(counts), -32768.0, 32767.0));
}
}  // namespace

FakeMpu::FakeMpu(std::uint8_t who_am_i) : who_am_i_(who_am_i) {
  reset();
  resets_ = 0;
  answer_from_ = Clock::time_point::min();  // powered up long ago
}

FakeMpu::~FakeMpu() { disconnect_int(); }

void FakeMpu::reset() noexcept {
  // Reset values (register map 3): every register 0 except PWR_MGMT_1 (0x01) and WHO_AM_I.
  regs_.fill(0);
  regs_[mpu_reg::kPwrMgmt1] = 0x01;
  regs_[mpu_reg::kWhoAmI] = who_am_i_;
  int_asserted_ = false;
  update_pin();  // INT_PIN_CFG 0: push-pull, active high, so low
  answer_from_ = clock_() + kStartUp;
  ++resets_;
}

bool FakeMpu::failing() noexcept {
  if (fail_always_ || fail_count_ > 0) {
    if (fail_count_ > 0) --fail_count_;
    err_ = fail_err_;
    return true;
  }
  if (clock_() < answer_from_) {
    // Starting up after H_RESET: no ACK, which i2c-omap reports as -EREMOTEIO.
    err_ = EREMOTEIO;
    return true;
  }
  return false;
}

FakeMpu::Clock::duration FakeMpu::sample_period() const noexcept {
  return std::chrono::microseconds(1000 * (1 + regs_[mpu_reg::kSmplrtDiv]));
}

void FakeMpu::run_clock() noexcept {
  if (!holding_ || (regs_[mpu_reg::kPwrMgmt1] & mpu_reg::kSleep)) return;
  const Clock::time_point now = clock_();
  if (now < answer_from_) return;
  if (next_sample_ < answer_from_) next_sample_ = answer_from_;
  if (now < next_sample_) return;
  const Clock::duration period = sample_period();
  const auto n = (now - next_sample_) / period + 1;  // samples since the last look
  next_sample_ += n * period;
  convert(held_accel_, held_gyro_, held_temp_);
  // Each sample is an interrupt (a pulse each without the latch); the event
  // queue of a GPIO line holds 16, so more would change nothing.
  for (std::int64_t i = 0; i < std::min<std::int64_t>(n, 16); ++i) new_sample();
}

void FakeMpu::on_wait(double timeout_s) noexcept {
  run_clock();
  const auto l = line_.lock();
  if (!l || l->edges_pending > 0 || !holding_ || !real_clock_ || (regs_[mpu_reg::kPwrMgmt1] & mpu_reg::kSleep)) return;
  const Clock::time_point due = std::max(next_sample_, answer_from_);
  if (due - Clock::now() > std::chrono::duration<double>(timeout_s)) return;  // the wait times out first
  std::this_thread::sleep_until(due);
  run_clock();
}

bool FakeMpu::write_reg(std::uint8_t reg, std::uint8_t value) noexcept {
  run_clock();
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
  if (reg == mpu_reg::kIntPinCfg) update_pin();  // polarity or drive changed
  return true;
}

bool FakeMpu::read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept {
  run_clock();
  if (failing()) return false;
  if (reg + n > regs_.size()) {
    err_ = 6;  // ENXIO
    return false;
  }
  ++reads_;
  std::copy_n(regs_.begin() + reg, n, out);
  // Reading INT_STATUS (or, with INT_ANYRD_2CLEAR, any register) clears it.
  if ((reg <= mpu_reg::kIntStatus && reg + n > mpu_reg::kIntStatus) || (regs_[mpu_reg::kIntPinCfg] & mpu_reg::kAnyReadClear))
    clear_status();
  return true;
}

void FakeMpu::new_sample() noexcept {
  regs_[mpu_reg::kIntStatus] |= mpu_reg::kRawDataRdy;
  if (!(regs_[mpu_reg::kIntEnable] & mpu_reg::kRawRdyEn)) return;
  if (regs_[mpu_reg::kIntPinCfg] & mpu_reg::kLatchInt) {
    if (int_asserted_) return;  // held until the status is cleared: no new edge
    int_asserted_ = true;
    ++int_assertions_;
    update_pin();
  } else {
    // A 50 us pulse (t_INT with LATCH_INT_EN = 0): both transitions at once.
    int_asserted_ = true;
    ++int_assertions_;
    update_pin();
    int_asserted_ = false;
    update_pin();
  }
}

void FakeMpu::clear_status() noexcept {
  regs_[mpu_reg::kIntStatus] = 0;
  if (int_asserted_) {
    int_asserted_ = false;
    update_pin();
  }
}

void FakeMpu::update_pin() noexcept {
  const auto l = line_.lock();
  if (!l) return;
  const std::uint8_t cfg = regs_[mpu_reg::kIntPinCfg];
  const bool high = (cfg & mpu_reg::kActlLow) ? !int_asserted_ : int_asserted_;
  if ((cfg & mpu_reg::kIntOpenDrain) && high) {
    l->driven = false;  // open drain: only pulls low
  } else {
    l->driven = true;
    l->driven_level = high;
  }
  l->settle();
}

void FakeMpu::connect_int(FakeGpio& gpio, const GpioRef& ref) {
  disconnect_int();
  std::shared_ptr<FakeGpio::Line> l = gpio.line_ptr(ref.chip, ref.line);
  l->on_wait = [this](double timeout_s) { on_wait(timeout_s); };
  line_ = l;
  update_pin();
}

void FakeMpu::disconnect_int() {
  if (const auto l = line_.lock()) {
    l->driven = false;
    l->on_wait = nullptr;
    l->settle();
  }
  line_.reset();
}

void FakeMpu::set_raw(const std::array<std::int16_t, 3>& accel, std::int16_t temp, const std::array<std::int16_t, 3>& gyro) {
  holding_ = false;
  put_raw(accel, temp, gyro);
  new_sample();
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
}

void FakeMpu::set_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c) {
  holding_ = false;
  convert(accel_mps2, gyro_radps, temp_c);
  new_sample();
}

void FakeMpu::hold_sample(const std::array<double, 3>& accel_mps2, const std::array<double, 3>& gyro_radps, double temp_c) {
  holding_ = true;
  held_accel_ = accel_mps2;
  held_gyro_ = gyro_radps;
  held_temp_ = temp_c;
  next_sample_ = clock_();  // the first sample is due now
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
