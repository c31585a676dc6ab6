#include "balancebot/robot/robot_backend.hpp"

#include "balancebot/robot/sysfs.hpp"

#include <cmath>
#include <limits>

namespace bb {

RobotDevices open_robot_devices(const Board& board, const std::string& root, GpioProvider& gpio,
                                std::unique_ptr<RegisterBus> imu_bus, double rate_hz) {
  RobotDevices d;
  // Motors first, forced off: if anything after fails, their destructor keeps them off.
  d.motors = std::make_unique<SysfsMotorDriver>(root, board.motors, gpio);
  d.encoders[0] = std::make_unique<SysfsEncoder>(root, board.encoder_left, "left encoder (" + board.encoder_left.connector + ")");
  d.encoders[1] = std::make_unique<SysfsEncoder>(root, board.encoder_right, "right encoder (" + board.encoder_right.connector + ")");
  d.battery = std::make_unique<IioVoltage>(root, board.adc, board.adc.battery, "battery voltage");
  d.imu_bus = imu_bus ? std::move(imu_bus) : open_i2c_register_bus(root, board.imu);
  const bool gpio_ready = board.imu.data_ready.mode == DataReadyMode::gpio;
  // The data-ready line before the chip's set-up enables RAW_RDY (librobotcontrol's
  // order): the set-up ends by clearing the latch, and every INT edge after it is seen.
  std::unique_ptr<GpioEdge> edge;
  if (gpio_ready) {
    try {
      edge = gpio.edge(board.imu.data_ready.gpio, board.imu.data_ready.edge, "balancebot IMU data-ready");
    } catch (const DeviceError& e) {
      throw DeviceError("IMU data-ready line (imu.data_ready.gpio: " + e.device() + ")", e.path(), e.error_number(),
                        e.hint() + "; check imu.data_ready.gpio in the board file, or run without the INT line: imu.data_ready.mode: timer");
    }
  }
  Mpu9250::Options o;
  o.rate_hz = rate_hz;
  o.data_ready_interrupt = gpio_ready;
  d.imu = std::make_unique<Mpu9250>(*d.imu_bus, board.imu, o);
  if (gpio_ready) {
    d.data_ready = std::make_unique<GpioDataReady>(std::move(edge), board.imu.data_ready.timeout_s);
  } else {
    d.data_ready = std::make_unique<TimerDataReady>(1.0 / rate_hz);
  }
  return d;
}

RobotBackend::RobotBackend(RobotDevices devices, RcSource* rc, double period_s)
    : d_(std::move(devices)), rc_(rc), fallback_(period_s) {
  clock_gettime(CLOCK_MONOTONIC, &t0_);
  if (d_.motors) d_.motors->disable();
}

RobotBackend::~RobotBackend() { halt(); }

double RobotBackend::now_s() const {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec - t0_.tv_sec) + static_cast<double>(t.tv_nsec - t0_.tv_nsec) * 1e-9;
}

SensorSample RobotBackend::read() {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  SensorSample s;
  // The chip is read at every tick: after a data-ready timeout too, since the
  // read clears a latched INT (which, held, would make no edge for the rest of the run).
  bool paced = true;  // the sample's tick was paced by the data-ready or the timer
  switch (d_.data_ready->wait()) {
    case DataReady::Result::ready: timeouts_in_row_ = 0; break;
    case DataReady::Result::timeout:
      ++stats_.ready_timeouts;
      // One timeout: a latch recovered, the sample is used. Timeouts in a row: the
      // line does not pace the loop (the control step assumes its period).
      paced = ++timeouts_in_row_ <= 1;
      break;
    case DataReady::Result::error:
      ++stats_.ready_errors;
      timeouts_in_row_ = 0;
      (void)fallback_.wait();
      break;
  }
  s.t_s = now_s();
  sample_t_s_ = s.t_s;
  ++stats_.ticks;
  bool imu_ok = false;
  ImuSample imu;
  if (!d_.imu->read(imu)) {
    ++stats_.imu_errors;
  } else if (!imu.fresh) {
    ++stats_.imu_stale;
  } else if (!paced) {
    ++stats_.imu_unpaced;
  } else {
    imu_ok = true;
    s.gyro_radps = imu.gyro_radps;
    s.accel_mps2 = imu.accel_mps2;
    stats_.temp_c = imu.temp_c;
  }
  if (!imu_ok) {
    s.gyro_radps = {kNaN, kNaN, kNaN};
    s.accel_mps2 = {kNaN, kNaN, kNaN};
  }
  for (std::size_t i = 0; i < 2; ++i) {
    std::int64_t c = 0;
    if (d_.encoders[i]->read(c)) {
      last_counts_[i] = c;
    } else {
      ++stats_.encoder_errors[i];
      s.enc_valid[i] = false;
    }
  }
  s.enc_left = last_counts_[0];
  s.enc_right = last_counts_[1];
  s.imu_valid = imu_ok;
  double v = 0.0;
  if (d_.battery && d_.battery->read(v)) {
    s.battery_v = v;
  } else {
    ++stats_.battery_errors;
    s.battery_v = kNaN;
  }
  s.rc_valid = rc_ != nullptr && rc_->poll(s.rc, s.t_s);
  if (!s.rc_valid) s.rc.fill(0.0);
  return s;
}

void RobotBackend::write(const ActuatorCommand& cmd) {
  if (halted_) return;
  if (!cmd.motors_enabled) {
    if (enabled_) d_.motors->disable();
    enabled_ = false;
    return;
  }
  if (!d_.motors->set(cmd.duty_left, cmd.duty_right)) {
    const int err = d_.motors->last_error();
    halt();
    throw BackendError("motor write failed: " + errno_text(err) + ": motors halted");
  }
  enabled_ = true;
}

void RobotBackend::halt() noexcept {
  halted_ = true;
  enabled_ = false;
  if (d_.motors) d_.motors->disable();
}

}  // namespace bb
