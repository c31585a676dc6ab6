#include "balancebot/pil/pil_world.hpp"

#include "balancebot/robot/encoder.hpp"
#include "balancebot/robot/fake_kernel.hpp"
#include "balancebot/robot/motor.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace bb {

namespace {

constexpr double kDsmFramePeriodS = 0.011;  // DSMX 2048 mode, 11 ms (system byte 0xB2)

/// Counts for a normalised stick value v in [-1, 1]: the inverse of normalise_dsm().
std::uint16_t dsm_counts(const DsmChannelCalibration& cal, double v) {
  if (!std::isfinite(v)) v = 0.0;
  v = std::clamp(v, -1.0, 1.0);
  if (cal.reverse) v = -v;
  const double c = v >= 0.0 ? cal.center + v * (cal.max - cal.center) : cal.center + v * (cal.center - cal.min);
  return static_cast<std::uint16_t>(std::clamp(std::lround(c), 0L, static_cast<long>(kDsmCountsMax)));
}

}  // namespace

PilWorld::PilWorld(const Board& board, std::string devices_dir, Simulator& sim, FakeGpio& gpio, FakeMpu& mpu, PilWorldOptions options)
    : board_(board), dir_(std::move(devices_dir)), sim_(sim), gpio_(gpio), mpu_(mpu), o_(std::move(options)) {
  // The chip's samples are the world's, one per tick (none before tick 0,
  // while the drivers set it up), and its INT pin drives the data-ready line.
  mpu_.clear_hold();
  mpu_.connect_int(gpio_, board_.imu.data_ready.gpio);
  if (o_.rc) {
    pty_master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (pty_master_ < 0) throw DeviceError("PIL radio", "/dev/ptmx", errno, "cannot open a pseudo-terminal for the DSM frames");
    char name[128] = {};
    if (::grantpt(pty_master_) != 0 || ::unlockpt(pty_master_) != 0 || ::ptsname_r(pty_master_, name, sizeof name) != 0) {
      const int err = errno;
      ::close(pty_master_);
      pty_master_ = -1;
      throw DeviceError("PIL radio", "/dev/ptmx", err, "cannot unlock the pseudo-terminal");
    }
    pty_name_ = name;
  }
}

PilWorld::~PilWorld() {
  if (pty_master_ >= 0) ::close(pty_master_);
}

void PilWorld::open_files() {
  const MotorBoardParams* m[2] = {&board_.motors.left, &board_.motors.right};
  const char* side[2] = {"left", "right"};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string name = std::string("PIL ") + side[i] + " motor";
    const auto chip = resolve_class_device(dir_, "/sys/class/pwm", "pwmchip", m[i]->pwm_chip);
    const std::string ch = chip ? pwm_channel_dir(*chip, m[i]->pwm_channel) : std::string();
    if (ch.empty()) throw DeviceError(name, rooted(dir_, "/sys/class/pwm"), ENOENT, "the fake tree has no such PWM channel");
    Wheel& w = wheels_[i];
    w.enable.open_or_throw(ch + "/enable", O_RDONLY, name, "");
    w.period.open_or_throw(ch + "/period", O_RDONLY, name, "");
    w.duty.open_or_throw(ch + "/duty_cycle", O_RDONLY, name, "");
    w.a = m[i]->dir_a;
    w.b = m[i]->dir_b;
    w.polarity = m[i]->polarity;
  }
  const EncoderBoardParams* e[2] = {&board_.encoder_left, &board_.encoder_right};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string name = std::string("PIL ") + side[i] + " encoder";
    const auto d = resolve_encoder_dir(dir_, *e[i]);
    if (!d) throw DeviceError(name, rooted(dir_, e[i]->path), ENOENT, "the fake tree has no such encoder");
    EncoderOut& out = encoders_[i];
    out.eqep = e[i]->interface == EncoderInterface::eqep;
    out.sign = e[i]->sign;
    out.count.open_or_throw(*d + (out.eqep ? "/position" : "/count0/count"), O_WRONLY, name, "");
    out.count.mark_device_side();  // the counter counting, not a user writing the count
    out.enable.open_or_throw(*d + (out.eqep ? "/enabled" : "/count0/enable"), O_RDONLY, name, "");
    if (!out.eqep) out.ceiling.open_or_throw(*d + "/count0/ceiling", O_RDONLY, name, "");
  }
  const auto iio = find_iio_device(dir_, board_.adc.iio_name);
  if (!iio) throw DeviceError("PIL battery", rooted(dir_, "/sys/bus/iio/devices"), ENOENT, "the fake tree has no ADC");
  battery_.open_or_throw(*iio + "/in_voltage" + std::to_string(board_.adc.battery.channel) + "_raw", O_WRONLY, "PIL battery", "");
  battery_.mark_device_side();
  opened_ = true;
}

ActuatorCommand PilWorld::read_motors() {
  const GpioRef& sb = board_.motors.standby;
  motors_.standby_on = gpio_.active(sb.chip, sb.line);
  bool any_driven = false;
  for (std::size_t i = 0; i < 2; ++i) {
    Wheel& w = wheels_[i];
    std::int64_t enable = 0, period = 0, duty = 0;
    if (!w.enable.read_int64(enable) || !w.period.read_int64(period) || !w.duty.read_int64(duty))
      throw DeviceError("PIL motor", w.duty.path(), EIO, "cannot read what the driver wrote");
    const bool a = gpio_.active(w.a.chip, w.a.line);
    const bool b = gpio_.active(w.b.chip, w.b.line);
    motors_.pwm_enabled[i] = enable == 1;
    // The bridge drives only out of standby with a direction line high. A
    // disabled ehrpwm output is forced low: with A != B that is the TB6612's
    // short brake (duty 0, driven), not a coasting wheel.
    double s = 0.0;
    const bool driven = motors_.standby_on && (a || b);
    if (driven && a != b && enable == 1 && period > 0)
      s = std::clamp(static_cast<double>(duty) / static_cast<double>(period), 0.0, 1.0) * (a ? 1.0 : -1.0);
    // a == b == 1: short brake, duty 0 with the bridge driven.
    motors_.duty[i] = driven ? s * w.polarity : 0.0;
    any_driven = any_driven || driven;
  }
  ActuatorCommand c{motors_.duty[0], motors_.duty[1], any_driven};
  motors_.command = c;
  return c;
}

void PilWorld::write_sensors(const SensorSample& s) {
  const bool imu_finite = std::all_of(s.gyro_radps.begin(), s.gyro_radps.end(), [](double v) { return std::isfinite(v); }) &&
                          std::all_of(s.accel_mps2.begin(), s.accel_mps2.end(), [](double v) { return std::isfinite(v); });
  if (s.imu_valid && imu_finite) {
    const Eigen::Matrix3d rt = board_.imu.rotation.transpose();
    const Eigen::Vector3d g = rt * Eigen::Vector3d(s.gyro_radps[0], s.gyro_radps[1], s.gyro_radps[2]);
    const Eigen::Vector3d a = rt * Eigen::Vector3d(s.accel_mps2[0], s.accel_mps2[1], s.accel_mps2[2]);
    mpu_.set_sample({a(0), a(1), a(2)}, {g(0), g(1), g(2)}, o_.imu_temp_c);
  }
  const std::int64_t counts[2] = {s.enc_left, s.enc_right};
  for (std::size_t i = 0; i < 2; ++i) {
    EncoderOut& e = encoders_[i];
    if (faults_.encoder_unreadable[i]) {
      if (!e.count.write_text("garbled\n")) throw DeviceError("PIL encoder", e.count.path(), e.count.last_error(), "cannot write");
      continue;
    }
    // The channel's own count (reported = sign x channel) advances the
    // counter by the edges since the last tick, only while it is enabled,
    // wrapping at its ceiling (0 after reset: an unconfigured counter stays 0);
    // the legacy eQEP's position is a 32-bit register.
    const std::int64_t channel = e.sign * counts[i];
    const std::int64_t delta = e.started ? channel - e.last_channel : 0;
    e.last_channel = channel;
    e.started = true;
    std::int64_t enabled = 0;
    if (!e.enable.read_int64(enabled)) throw DeviceError("PIL encoder", e.enable.path(), e.enable.last_error(), "cannot read the enable");
    std::uint64_t ceiling = 0xFFFFFFFFULL;
    if (!e.eqep && !e.ceiling.read_uint64(ceiling)) throw DeviceError("PIL encoder", e.ceiling.path(), e.ceiling.last_error(), "cannot read the ceiling");
    if (enabled == 1) e.value = counter_after(e.value, delta, ceiling);
    const bool ok = e.eqep ? e.count.write_int64(static_cast<std::int32_t>(static_cast<std::uint32_t>(e.value)))
                           : e.count.write_int64(static_cast<std::int64_t>(e.value));
    if (!ok) throw DeviceError("PIL encoder", e.count.path(), e.count.last_error(), "cannot write the simulated count");
  }
  const AdcInputParams& in = board_.adc.battery;
  double raw = std::isfinite(s.battery_v) ? std::round((s.battery_v - in.offset_v) / in.scale_v) : 0.0;
  raw = std::clamp(raw, 0.0, static_cast<double>(board_.adc.raw_max));
  if (faults_.battery_out_of_range) raw = static_cast<double>(board_.adc.raw_max) + 1.0;
  if (!battery_.write_int64(static_cast<std::int64_t>(raw)))
    throw DeviceError("PIL battery", battery_.path(), battery_.last_error(), "cannot write the simulated voltage");
}

void PilWorld::send_rc(double t_s) {
  if (pty_master_ < 0 || !o_.rc) return;
  if (t_s + 1e-9 < next_frame_s_) return;
  next_frame_s_ = (std::floor(t_s / kDsmFramePeriodS + 1e-9) + 1.0) * kDsmFramePeriodS;
  std::array<double, kRcChannels> ch{};
  if (!o_.rc(t_s, ch) || faults_.radio_silent) return;  // link down: no frames
  std::array<DsmChannelValue, kRcChannels> values{};
  std::size_t n = 0;
  for (std::size_t slot = 0; slot < kRcChannels; ++slot) {
    const int id = o_.rc_calibration.map[slot];
    if (id < 0 || id >= kDsmMaxChannels) continue;
    values[n++] = {id, dsm_counts(o_.rc_calibration.channels[static_cast<std::size_t>(id)], ch[slot])};
  }
  const auto frame = encode_dsm_frame(std::span<const DsmChannelValue>(values.data(), n), DsmResolution::k2048);
  // A full pty buffer (nobody reading) drops the frame, as a UART would.
  if (::write(pty_master_, frame.data(), frame.size()) == static_cast<ssize_t>(frame.size())) ++dsm_frames_;
}

void PilWorld::tick() {
  if (!opened_) open_files();
  mpu_.fail_always(faults_.imu_bus_fails);
  if (k_ > 0) {
    sim_.command(read_motors());
    sim_.advance(o_.dt_s);
  }
  const double t = tick_time(k_, o_.dt_s);
  if (o_.realtime) {
    if (k_ == 0) wall0_ = std::chrono::steady_clock::now();
    std::this_thread::sleep_until(wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t)));
  }
  // No data-ready: the INT pin's wire is cut (the line follows its pull).
  if (faults_.no_data_ready && mpu_.int_connected()) mpu_.disconnect_int();
  if (!faults_.no_data_ready && !mpu_.int_connected()) mpu_.connect_int(gpio_, board_.imu.data_ready.gpio);
  if (o_.hook) o_.hook(sim_, t);
  write_sensors(sim_.sample());
  truth_ = sim_.truth();
  send_rc(t);
  ++k_;
}

DataReady::Result PilDataReady::wait() noexcept {
  try {
    world_.tick();
  } catch (const std::exception& e) {
    err_ = EIO;
    try {
      failure_ = e.what();
    } catch (...) {
      failure_.clear();
    }
    if (failure_.empty()) failure_ = "tick failed";
    return Result::error;
  }
  err_ = 0;
  return inner_->wait();
}

void PilBackend::write(const ActuatorCommand& cmd) {
  const double delay = world_.faults().write_delay_s;
  if (delay > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(delay));
  robot_.write(cmd);
}

SensorSample PilBackend::read() {
  SensorSample s = robot_.read();
  if (ready_ && !ready_->failure().empty()) throw BackendError("simulated devices: " + ready_->failure());
  s.t_s = world_.time_s();
  return s;
}

}  // namespace bb
