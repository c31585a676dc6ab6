#pragma once
/// @file robot_backend.hpp
/// The robot: bb::Backend over the board's drivers.
///
/// read(): waits for the IMU's data-ready (or the fallback timer), then reads
/// the IMU, both encoders and the battery, and polls the RC source. The IMU is
/// read after a data-ready timeout too: the read clears a latched INT, whose
/// edge the line missed (held, it makes no new edge). A device that fails this
/// tick shows in the sample instead of throwing:
///   - IMU bus error, or no new sample (RAW_DATA_RDY clear; after a timeout
///     too): imu_valid = false, gyro/accel NaN;
///   - no data-ready edge within imu.data_ready.timeout_s: the new sample read
///     then is used after one timeout, not after the second and later in a row
///     (the line is not pacing the loop, whose control step assumes its
///     period): imu_valid = false;
///   - encoder read error: enc_valid[i] = false for that encoder only, its
///     count keeps its last good value; stats() counts the errors per encoder.
///     The control step holds on the other encoder (one lost) or disarms (both);
///   - battery read error: battery_v = NaN.
/// A data-ready line that errors (rather than timing out) is replaced by the
/// absolute-deadline timer for that tick, so the loop stays paced.
///
/// write(): motors_enabled false -> drivers disabled (standby, PWM off);
/// true -> duties through the board's polarity. A failed motor write halts
/// and throws BackendError. After halt() the motors stay off: write() does
/// not enable them again.

#include "balancebot/hal/backend.hpp"
#include "balancebot/robot/adc.hpp"
#include "balancebot/robot/board.hpp"
#include "balancebot/robot/data_ready.hpp"
#include "balancebot/robot/encoder.hpp"
#include "balancebot/robot/gpio.hpp"
#include "balancebot/robot/motor.hpp"
#include "balancebot/robot/mpu.hpp"
#include "balancebot/robot/rc_source.hpp"
#include "balancebot/robot/register_bus.hpp"

#include <array>
#include <cstdint>
#include <ctime>
#include <memory>

namespace bb {

/// The drivers a RobotBackend is made of (any of them may be a fake).
struct RobotDevices {
  std::unique_ptr<RegisterBus> imu_bus;  ///< owned bus under `imu` (may be empty when `imu` needs none)
  std::unique_ptr<Imu> imu;
  std::unique_ptr<DataReady> data_ready;
  std::array<std::unique_ptr<Encoder>, 2> encoders;  ///< left, right
  std::unique_ptr<MotorDriver> motors;
  std::unique_ptr<VoltageSensor> battery;
};

/// Opens every driver of `board` under `root`, motors first (forced off); the
/// IMU's data-ready line is requested before the IMU is reset and configured
/// (mpu.hpp: an INT latched before the request would make no edge).
/// `imu_bus`: the bus to use instead of opening i2c-dev (a FakeMpu), or null.
/// `rate_hz`: the IMU sample rate (the control rate).
/// @throws DeviceError naming the device, path and errno text; the motors are
///         never enabled (drivers opened before the failure are closed off).
/// @throws std::invalid_argument for a rate the IMU cannot do.
RobotDevices open_robot_devices(const Board& board, const std::string& root, GpioProvider& gpio,
                                std::unique_ptr<RegisterBus> imu_bus, double rate_hz);

struct RobotBackendStats {
  std::int64_t ticks = 0;
  std::int64_t imu_errors = 0;         ///< I2C transaction failed
  std::int64_t imu_stale = 0;          ///< no new sample (RAW_DATA_RDY clear)
  std::int64_t imu_unpaced = 0;        ///< a new sample not used: the second or later data-ready timeout in a row
  std::int64_t ready_timeouts = 0;     ///< no data-ready edge in time (the chip is read anyway)
  std::int64_t ready_errors = 0;       ///< the data-ready line failed (timer used)
  std::array<std::int64_t, 2> encoder_errors{};
  std::int64_t battery_errors = 0;
  double temp_c = 0.0;                 ///< IMU temperature at the last good read
};

class RobotBackend : public Backend {
 public:
  /// `rc` may be null (no radio); it must outlive the backend. `period_s`: the
  /// control period (the fallback timer's).
  RobotBackend(RobotDevices devices, RcSource* rc, double period_s);
  ~RobotBackend() override;

  SensorSample read() override;
  void write(const ActuatorCommand& cmd) override;
  void halt() noexcept override;
  [[nodiscard]] double now_s() const override;
  /// The last sample's t_s: when its data-ready came, before the IMU, encoders and ADC were read.
  [[nodiscard]] double sample_time_s() const override { return sample_t_s_; }

  [[nodiscard]] const RobotBackendStats& stats() const { return stats_; }

 private:
  RobotDevices d_;
  RcSource* rc_;
  TimerDataReady fallback_;
  RobotBackendStats stats_;
  std::array<std::int64_t, 2> last_counts_{};
  int timeouts_in_row_ = 0;
  timespec t0_{};
  double sample_t_s_ = 0.0;
  bool halted_ = false;
  bool enabled_ = false;
};

}  // namespace bb
