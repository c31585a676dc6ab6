#include "balancebot/robot/motor.hpp"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

namespace bb {

namespace fs = std::filesystem;

std::string pwm_channel_dir(const std::string& chip_dir, int channel) {
  const std::string plain = chip_dir + "/pwm" + std::to_string(channel);
  if (path_exists(plain)) return plain;
  // 4.11+ BeagleBoard/TI vendor kernels name the channel pwm-N:M (N = chip number).
  const std::string chip = fs::path(chip_dir).filename().string();
  if (chip.rfind("pwmchip", 0) == 0) {
    const std::string vendor = chip_dir + "/pwm-" + chip.substr(7) + ":" + std::to_string(channel);
    if (path_exists(vendor)) return vendor;
  }
  return {};
}

std::string export_pwm_channel(const std::string& root, const MotorBoardParams& p, const std::string& name) {
  const auto chip = resolve_class_device(root, "/sys/class/pwm", "pwmchip", p.pwm_chip);
  if (!chip)
    throw DeviceError(name, rooted(root, "/sys/class/pwm") + " (chip " + p.pwm_chip + ")", ENOENT,
                      "no PWM chip for it: is the PWM driver loaded (pwm_tiehrpwm) and this ehrpwm enabled in the device tree?");
  std::string dir = pwm_channel_dir(*chip, p.pwm_channel);
  if (!dir.empty()) return dir;
  SysfsFile exp;
  exp.open_or_throw(*chip + "/export", O_WRONLY, name, "run as root or add the user to the pwm group");
  if (!exp.write_int64(p.pwm_channel) && exp.last_error() != EBUSY)
    throw DeviceError(name, exp.path(), exp.last_error(), "cannot export channel " + std::to_string(p.pwm_channel));
  // udev may take a moment to create (and chown) the channel directory.
  for (int i = 0; i < 20 && dir.empty(); ++i) {
    dir = pwm_channel_dir(*chip, p.pwm_channel);
    if (dir.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (dir.empty())
    throw DeviceError(name, *chip + "/pwm" + std::to_string(p.pwm_channel), ENOENT, "exported, but the channel directory did not appear");
  return dir;
}

PwmChannel::PwmChannel(const std::string& root, const MotorBoardParams& p, const std::string& name)
    : dir_(export_pwm_channel(root, p, name)), period_ns_(p.period_ns) {
  const char* hint = "run as root or add the user to the pwm group";
  duty_.open_or_throw(dir_ + "/duty_cycle", O_WRONLY, name, hint);
  enable_.open_or_throw(dir_ + "/enable", O_WRONLY, name, hint);
  // Off first: duty 0, then the period (the kernel refuses a period below the duty).
  if (!duty_.write_int64(0)) throw DeviceError(name, duty_.path(), duty_.last_error(), "cannot write duty 0");
  last_duty_ns_ = 0;
  SysfsFile period;
  period.open_or_throw(dir_ + "/period", O_WRONLY, name, hint);
  if (!period.write_int64(period_ns_))
    throw DeviceError(name, period.path(), period.last_error(), "cannot set the period (motors.*.period_ns)");
  if (!enable(true)) throw DeviceError(name, enable_.path(), err_, "cannot enable the PWM");
}

bool PwmChannel::set_duty(double fraction) noexcept {
  const std::int64_t ns = std::llround(std::clamp(fraction, 0.0, 1.0) * static_cast<double>(period_ns_));
  if (ns == last_duty_ns_) return true;
  if (!duty_.write_int64(ns)) {
    err_ = duty_.last_error();
    last_duty_ns_ = -1;
    return false;
  }
  last_duty_ns_ = ns;
  return true;
}

bool PwmChannel::enable(bool on) noexcept {
  if (enabled_ == (on ? 1 : 0)) return true;
  if (!enable_.write_text(on ? "1" : "0")) {
    err_ = enable_.last_error();
    enabled_ = -1;
    return false;
  }
  enabled_ = on ? 1 : 0;
  return true;
}

void PwmChannel::force_off() noexcept {
  last_duty_ns_ = -1;
  enabled_ = -1;
  (void)set_duty(0.0);
  (void)enable(false);
}

SysfsMotorDriver::SysfsMotorDriver(const std::string& root, const MotorsBoardParams& p, GpioProvider& gpio) {
  // Standby first, so nothing below can move a wheel.
  standby_ = gpio.output(p.standby, false, "balancebot motor standby");
  standby_on_ = 0;
  const MotorBoardParams* m[2] = {&p.left, &p.right};
  const char* side[2] = {"left", "right"};
  for (std::size_t i = 0; i < 2; ++i) {
    Channel& c = ch_[i];
    const std::string name = std::string(side[i]) + " motor (" + m[i]->connector + ")";
    c.polarity = m[i]->polarity;
    c.a = gpio.output(m[i]->dir_a, false, "balancebot " + name + " A");
    c.b = gpio.output(m[i]->dir_b, false, "balancebot " + name + " B");
    c.dir = 0;
    c.pwm = std::make_unique<PwmChannel>(root, *m[i], name);
  }
}

bool SysfsMotorDriver::set_dir(Channel& c, int dir) noexcept {
  if (c.dir == dir) return true;
  const bool a = dir == 1 || dir == 2;
  const bool b = dir == -1 || dir == 2;
  // Lower a line before raising the other: never both high on the way.
  bool ok = true;
  if (!a) ok = c.a->set(false) && ok;
  if (!b) ok = c.b->set(false) && ok;
  if (a) ok = c.a->set(true) && ok;
  if (b) ok = c.b->set(true) && ok;
  c.dir = ok ? dir : 3;  // unknown after a failure: write again next time
  if (!ok) err_ = EIO;
  return ok;
}

bool SysfsMotorDriver::drive(Channel& c, double duty) noexcept {
  if (!std::isfinite(duty)) duty = 0.0;
  const double s = std::clamp(duty, -1.0, 1.0) * c.polarity;
  bool ok = c.pwm->enable(true);
  if (s == 0.0) {
    ok = c.pwm->set_duty(0.0) && ok;
    ok = set_dir(c, 0) && ok;
  } else {
    // Duty down before a direction change, so the bridge never reverses at full duty.
    const int dir = s > 0.0 ? 1 : -1;
    if (c.dir != dir) ok = c.pwm->set_duty(0.0) && ok;
    ok = set_dir(c, dir) && ok;
    ok = c.pwm->set_duty(std::abs(s)) && ok;
  }
  if (!ok && err_ == 0) err_ = c.pwm->last_error();
  return ok;
}

bool SysfsMotorDriver::standby(bool drivers_on) noexcept {
  if (standby_on_ == (drivers_on ? 1 : 0)) return true;
  if (!standby_->set(drivers_on)) {
    standby_on_ = -1;
    err_ = EIO;
    return false;
  }
  standby_on_ = drivers_on ? 1 : 0;
  return true;
}

bool SysfsMotorDriver::set(double duty_left, double duty_right) noexcept {
  bool ok = drive(ch_[0], duty_left);
  ok = drive(ch_[1], duty_right) && ok;
  ok = standby(true) && ok;
  return ok;
}

bool SysfsMotorDriver::free_spin() noexcept { return set(0.0, 0.0); }

bool SysfsMotorDriver::brake() noexcept {
  bool ok = true;
  for (Channel& c : ch_) {
    ok = c.pwm->set_duty(0.0) && ok;
    ok = set_dir(c, 2) && ok;
  }
  return standby(true) && ok;
}

void SysfsMotorDriver::disable() noexcept {
  // Every step runs whatever failed before it.
  if (standby_) {
    standby_on_ = -1;
    (void)standby(false);
  }
  for (Channel& c : ch_) {
    if (c.pwm) c.pwm->force_off();
    if (c.a && c.b) {
      c.dir = 3;
      (void)set_dir(c, 0);
    }
  }
}

}  // namespace bb
