#include "balancebot/robot/motor.hpp"

#include <fcntl.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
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

std::string pwm_refusal_reason(const std::string& dir, const std::string& attr, std::int64_t value, int err) {
  const auto num = [&dir](const char* a) -> std::optional<std::int64_t> {
    SysfsFile f;
    std::int64_t v = 0;
    if (f.open(dir + "/" + a, O_RDONLY) != 0 || !f.read_int64(v)) return std::nullopt;
    return v;
  };
  const auto period = num("period");
  const auto duty = num("duty_cycle");
  const std::string v = std::to_string(value);
  if (err == ERANGE && attr == "period") return "period " + v + " ns is out of range (at most 1 s)";
  if (err == EBUSY && attr == "polarity") return "the polarity cannot change while the channel is enabled: write enable 0 first";
  if (err != EINVAL) return "the kernel refused " + attr + " " + v;
  if (attr != "period" && period && *period == 0) return "period is 0: write period first";
  if (attr == "duty_cycle" && period && value > *period) return "duty " + v + " ns is above the period " + std::to_string(*period) + " ns";
  if (attr == "period" && duty && *duty > value)
    return "period " + v + " ns is below the duty " + std::to_string(*duty) + " ns: lower the duty first";
  if (attr == "period") {
    // The other channel of the same chip: both share one time base.
    const fs::path chip = fs::path(dir).parent_path();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(chip, ec)) {
      if (!e.is_directory(ec) || e.path() == fs::path(dir)) continue;
      SysfsFile f;
      std::int64_t other = 0;
      if (f.open(e.path().string() + "/period", O_RDONLY) == 0 && f.read_int64(other) && other != 0 && other != value)
        return "period " + v + " ns conflicts with " + e.path().filename().string() + ", which has " + std::to_string(other) +
               " ns: the two channels of one PWM chip share one period (give both motors the same motors.*.period_ns)";
    }
  }
  return "the kernel refused " + attr + " " + v;
}

PwmChannel::PwmChannel(const std::string& root, const MotorBoardParams& p, const std::string& name)
    : dir_(export_pwm_channel(root, p, name)), period_ns_(p.period_ns) {
  const char* hint = "run as root or add the user to the pwm group";
  duty_.open_or_throw(dir_ + "/duty_cycle", O_WRONLY, name, hint);
  enable_.open_or_throw(dir_ + "/enable", O_WRONLY, name, hint);
  SysfsFile period;
  period.open_or_throw(dir_ + "/period", O_RDWR, name, hint);
  const auto refused = [&](const SysfsFile& f, const char* attr, std::int64_t value) {
    return DeviceError(name, f.path(), f.last_error(),
                       std::string("cannot write ") + attr + " " + std::to_string(value) + ": " +
                           pwm_refusal_reason(dir_, attr, value, f.last_error()));
  };
  // A freshly exported channel reads period 0, and the kernel then refuses
  // every duty, enable and polarity (a state with period 0 is invalid): the
  // period comes first. A channel already configured (left by another
  // program) gets duty 0 first, so a new, shorter period is never below it.
  std::int64_t now = 0;
  if (!period.read_int64(now)) now = -1;
  if (now != 0) {
    if (!duty_.write_int64(0)) throw refused(duty_, "duty_cycle", 0);
    last_duty_ns_ = 0;
  }
  if (now != period_ns_ && !period.write_int64(period_ns_)) throw refused(period, "period", period_ns_);
  if (last_duty_ns_ != 0) {
    if (!duty_.write_int64(0)) throw refused(duty_, "duty_cycle", 0);
    last_duty_ns_ = 0;
  }
  // Normal polarity (high = drive), as another program may have left it
  // inversed; the kernel changes it only while the channel is disabled.
  if (const auto pol = read_text_file(dir_ + "/polarity"); pol && *pol != "normal") {
    if (!enable(false)) throw refused(enable_, "enable", 0);
    SysfsFile polarity;
    polarity.open_or_throw(dir_ + "/polarity", O_WRONLY, name, hint);
    if (!polarity.write_text("normal")) {
      throw DeviceError(name, polarity.path(), polarity.last_error(),
                        "cannot set the polarity to normal: " + pwm_refusal_reason(dir_, "polarity", 0, polarity.last_error()));
    }
  }
  if (!enable(true)) throw refused(enable_, "enable", 1);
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

void add_motor_cutoff(MotorCutoff& cutoff, const std::string& root, const MotorsBoardParams& motors) {
  const MotorBoardParams* m[2] = {&motors.left, &motors.right};
  const char* side[2] = {"left motor", "right motor"};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string ch = export_pwm_channel(root, *m[i], side[i]);
    cutoff.add_write(ch + "/duty_cycle", "0");
    cutoff.add_write(ch + "/enable", "0");
  }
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
    try {
      c.pwm = std::make_unique<PwmChannel>(root, *m[i], name);
    } catch (...) {
      disable();  // the channel opened before this one goes off too, not only standby
      throw;
    }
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
