#pragma once
/// @file motor.hpp
/// The two wheel motors: an H-bridge per wheel (TB6612FNG on the BBBlue) driven
/// by a sysfs PWM channel (period, duty_cycle, enable) and two direction GPIOs,
/// and a standby line shared by both.
///
/// Duty d in [-1, 1] (clamped; NaN counts as 0) with the board's polarity p:
///   s = p d;  s >= 0: A = 1, B = 0;  s < 0: A = 0, B = 1;  duty_cycle = |s| period.
/// free_spin(): A = B = 0, duty 0 (coast).  brake(): A = B = 1, duty 0 (short brake).
/// disable(): duty 0, A = B = 0, PWM enable 0, standby active (drivers off).
///
/// At open the motors are forced off before anything else: standby active,
/// both direction lines low; then each PWM channel is set up as the kernel
/// takes it (robot/fake_kernel.hpp has the rules): on a freshly exported
/// channel, whose period reads 0 and which refuses any duty or enable until it
/// has one, the period first, then duty 0; on a channel left configured,
/// duty 0 first (the kernel refuses a period below the duty), then the period;
/// polarity normal (changed only while disabled); then enable 1 at duty 0.

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/gpio.hpp"
#include "balancebot/robot/supervisor.hpp"
#include "balancebot/robot/sysfs.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace bb {

class MotorDriver {
 public:
  virtual ~MotorDriver() = default;
  /// Drives both wheels (leaves standby); false if a device write failed.
  virtual bool set(double duty_left, double duty_right) noexcept = 0;
  virtual bool free_spin() noexcept = 0;
  virtual bool brake() noexcept = 0;
  /// Everything off; idempotent.
  virtual void disable() noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
};

/// One sysfs PWM channel.
class PwmChannel {
 public:
  /// Finds the chip, exports the channel if needed, writes the period and duty 0
  /// in the order the kernel takes them (file comment), polarity normal, enable 1.
  /// @throws DeviceError naming `name`, the path and errno text.
  PwmChannel(const std::string& root, const MotorBoardParams& params, const std::string& name);
  bool set_duty(double fraction) noexcept;  ///< |fraction| of the period, fraction in [0, 1]
  bool enable(bool on) noexcept;
  /// Duty 0 and enable 0, written whatever was written before.
  void force_off() noexcept;
  [[nodiscard]] int last_error() const noexcept { return err_; }
  [[nodiscard]] const std::string& directory() const { return dir_; }

 private:
  std::string dir_;
  std::int64_t period_ns_;
  SysfsFile duty_, enable_;
  std::int64_t last_duty_ns_ = -1;
  int enabled_ = -1;
  int err_ = 0;
};

/// Why the kernel refused writing `value` to the channel's attribute `attr`
/// with `err`, from what the channel's files read now ("period is 0: write
/// period first", "period 20000 ns conflicts with pwm1, which has 40000 ns: ...").
std::string pwm_refusal_reason(const std::string& channel_dir, const std::string& attr, std::int64_t value, int err);

/// The PWM channel directory: chip/pwmM or chip/pwm-N:M; empty when not exported.
std::string pwm_channel_dir(const std::string& chip_dir, int channel);

/// The channel directory of `params` under `root`, exporting the channel first
/// when it is not (and waiting for udev to create it).
/// @throws DeviceError naming `name`, the path and errno text.
std::string export_pwm_channel(const std::string& root, const MotorBoardParams& params, const std::string& name);

/// Registers the motors' part of the supervisor's cut-off (supervisor.hpp):
/// for each wheel's PWM channel (exported here if it is not yet, so its files
/// can be opened before the control process starts), duty_cycle 0, then
/// enable 0: the duty alone would leave the channel enabled, the enable alone
/// the last duty in place for the next program that enables it.
/// @throws DeviceError when a channel cannot be found or exported.
void add_motor_cutoff(MotorCutoff& cutoff, const std::string& root, const MotorsBoardParams& motors);

class SysfsMotorDriver : public MotorDriver {
 public:
  /// @throws DeviceError; on a throw every line and channel opened so far is left off.
  SysfsMotorDriver(const std::string& root, const MotorsBoardParams& params, GpioProvider& gpio);
  ~SysfsMotorDriver() override { disable(); }
  bool set(double duty_left, double duty_right) noexcept override;
  bool free_spin() noexcept override;
  bool brake() noexcept override;
  void disable() noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return err_; }

 private:
  struct Channel {
    std::unique_ptr<GpioOut> a, b;
    std::unique_ptr<PwmChannel> pwm;
    int polarity = 1;
    int dir = 0;  // last direction written: +1 (A), -1 (B), 0 (A = B = 0), 2 (A = B = 1)
  };
  bool drive(Channel& c, double duty) noexcept;
  bool set_dir(Channel& c, int dir) noexcept;
  bool standby(bool drivers_on) noexcept;
  std::array<Channel, 2> ch_;
  std::unique_ptr<GpioOut> standby_;
  int standby_on_ = -1;
  int err_ = 0;
};

}  // namespace bb
