#pragma once
/// @file pil_world.hpp
/// Processor in the loop: the simulator's plant and sensors behind the robot's
/// own device interfaces, so the real robot code path — drivers, runtime,
/// control step, supervisor — runs unchanged on a simulated robot
/// (`balancebot run --board pil`, docs/robot.md).
///
/// The devices are where the drivers look for them: a fake sysfs tree
/// (robot/fake_tree.hpp) under `devices_dir`, a register-level FakeMpu for the
/// IMU's I2C bus, FakeGpio lines for the direction, standby, button and
/// data-ready lines, the FakeMpu's INT pin wired to the data-ready line, and a
/// pseudo-terminal carrying DSM frames in place of the radio's UART. The
/// FakeMpu has no samples but the world's (none before tick 0, while the
/// drivers set the chip up). The IMU's data-ready wait drives the world
/// (PilDataReady): every wait is one tick k of the world, which
///   1. reads what the drivers wrote during the tick before: each channel's
///      PWM `enable`, `period` and `duty_cycle` files and its two direction
///      lines, and the standby line, decoded with the inverse of motor.hpp's
///      mapping (s = duty_cycle / period, + with A high, - with B high; the
///      wheel's duty is s times the board's polarity). Standby inactive or
///      both direction lines low is a coasting wheel; both high, or a PWM
///      disabled (its output forced low) with one line high, is a short brake
///      (duty 0);
///   2. advances the plant one control period (not before tick 0);
///   3. with `realtime`, sleeps until k dt has passed on the wall clock since
///      tick 0 (the robot's pace);
///   4. runs the set-up's hook (a hand holding the robot), then writes the sensors: the IMU sample rotated into the chip frame
///      (chip = R^T body, R the board's imu.rotation) into the FakeMpu, which
///      sets RAW_DATA_RDY and asserts its INT pin: the data-ready line's edge,
///      as on the robot (a sample the simulator drops is not written: no edge,
///      the driver's wait times out and it finds RAW_DATA_RDY clear, stale);
///      each encoder's count times the board's sign, as the counter shows it:
///      it advances by the edges since the last tick only while its `enable`
///      (`enabled`) is 1 and wraps at its `ceiling` (robot/fake_kernel.hpp,
///      counter_after; the legacy eQEP's `position` at 32 bits); the battery
///      voltage as the ADC's raw count;
///   5. sends the RC source's channels as a DSM frame (2048 mode, 11 ms) when
///      one is due, nothing while its link is down.
/// The time of the world is k dt (sim time); truth() is the plant's state.

#include "balancebot/hal/backend.hpp"
#include "balancebot/robot/board.hpp"
#include "balancebot/robot/data_ready.hpp"
#include "balancebot/robot/dsm.hpp"
#include "balancebot/robot/fake_mpu.hpp"
#include "balancebot/robot/gpio.hpp"
#include "balancebot/robot/sysfs.hpp"
#include "balancebot/sim/simulator.hpp"

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

namespace bb {

/// The radio's sticks at sim time t: fills the channels (RcChannel order, in
/// [-1, 1]) and returns whether the link is up.
using PilRcFn = std::function<bool(double t_s, std::array<double, kRcChannels>& channels)>;

struct PilWorldOptions {
  double dt_s = 0.01;     ///< the control period: one tick of the world
  bool realtime = true;   ///< pace the ticks to the wall clock
  PilRcFn rc;             ///< the radio (empty: no DSM frames are sent)
  DsmCalibration rc_calibration;  ///< how the receiver maps counts; frames are encoded with its inverse
  double imu_temp_c = 25.0;
  /// Called every tick before the sensors are written, with the tick's time
  /// (a hand holding the robot until its release, as SimBackend's hook).
  std::function<void(Simulator&, double t_s)> hook;
};

/// What the world decoded from the motor devices at the last tick.
struct PilMotorState {
  bool standby_on = false;           ///< standby line active (drivers on)
  std::array<bool, 2> pwm_enabled{};  ///< left, right
  std::array<double, 2> duty{};      ///< wheel duty applied to the plant
  ActuatorCommand command;           ///< what the plant got
};

/// Device failures the world can put on the drivers (tests of the run-time
/// reactions; each holds until cleared).
struct PilDeviceFaults {
  bool imu_bus_fails = false;                 ///< every I2C transaction fails (EIO): the chip is gone
  bool no_data_ready = false;                 ///< the INT pin's wire cut: no edge, the driver's wait times out
  std::array<bool, 2> encoder_unreadable{};   ///< the count file holds text that is not a number
  bool battery_out_of_range = false;          ///< the ADC reads above its raw_max
  bool radio_silent = false;                  ///< no DSM frames
  double write_delay_s = 0.0;                 ///< each motor write takes this much longer (a slow device)
};

class PilWorld {
 public:
  /// `sim`, `gpio` and `mpu` must outlive the world. The fake tree must have
  /// been written under `devices_dir` (write_fake_tree) and the drivers opened
  /// (open_robot_devices exports the PWM channels) before the first tick.
  PilWorld(const Board& board, std::string devices_dir, Simulator& sim, FakeGpio& gpio, FakeMpu& mpu, PilWorldOptions options);
  ~PilWorld();
  PilWorld(const PilWorld&) = delete;
  PilWorld& operator=(const PilWorld&) = delete;

  /// One tick of the world (see the file comment).
  /// @throws DeviceError when a device file cannot be read or written.
  void tick();

  /// The pseudo-terminal's device name, for the DSM receiver (/dev/pts/N).
  [[nodiscard]] const std::string& dsm_device() const { return pty_name_; }
  [[nodiscard]] double time_s() const { return tick_time(k_ > 0 ? k_ - 1 : 0, o_.dt_s); }
  [[nodiscard]] std::int64_t ticks() const { return k_; }
  [[nodiscard]] const GroundTruth& truth() const { return truth_; }
  [[nodiscard]] const PilMotorState& motors() const { return motors_; }
  [[nodiscard]] std::int64_t dsm_frames_sent() const { return dsm_frames_; }
  [[nodiscard]] Simulator& simulator() { return sim_; }
  /// Device failures from the next tick on.
  [[nodiscard]] PilDeviceFaults& faults() { return faults_; }
  [[nodiscard]] const PilDeviceFaults& faults() const { return faults_; }

 private:
  void open_files();
  ActuatorCommand read_motors();
  void write_sensors(const SensorSample& s);
  void send_rc(double t_s);

  struct Wheel {
    SysfsFile enable, period, duty;
    GpioRef a, b;
    int polarity = 1;
  };
  struct EncoderOut {
    SysfsFile count, enable, ceiling;
    bool eqep = false;
    int sign = 1;
    bool started = false;
    std::int64_t last_channel = 0;  ///< the plant's count at the last tick
    std::uint64_t value = 0;        ///< what the counter holds
  };

  Board board_;
  std::string dir_;
  Simulator& sim_;
  FakeGpio& gpio_;
  FakeMpu& mpu_;
  PilWorldOptions o_;
  std::array<Wheel, 2> wheels_;
  std::array<EncoderOut, 2> encoders_;
  SysfsFile battery_;
  bool opened_ = false;
  std::int64_t k_ = 0;
  std::chrono::steady_clock::time_point wall0_{};
  GroundTruth truth_;
  PilMotorState motors_;
  int pty_master_ = -1;
  std::string pty_name_;
  double next_frame_s_ = 0.0;
  std::int64_t dsm_frames_ = 0;
  PilDeviceFaults faults_;
};

/// The IMU's data-ready as the world sees it: each wait() is one tick of the
/// world, then the real GpioDataReady (or timer) wait over the fake line.
class PilDataReady final : public DataReady {
 public:
  PilDataReady(PilWorld& world, std::unique_ptr<DataReady> inner) : world_(world), inner_(std::move(inner)) {}
  Result wait() noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return err_ ? err_ : inner_->last_error(); }
  /// The message of a world tick that failed (the tick's sample is then stale).
  [[nodiscard]] const std::string& failure() const { return failure_; }

 private:
  PilWorld& world_;
  std::unique_ptr<DataReady> inner_;
  int err_ = 0;
  std::string failure_;
};

/// The robot backend over the world's devices, with the world's time and truth:
/// read() is the robot backend's read (drivers, data-ready) stamped with the
/// world's time k dt; now_s() is the wall clock with `realtime`, else the
/// world's time; truth() is the plant's state.
/// @throws BackendError from read() when the world could not tick.
class PilBackend final : public Backend {
 public:
  /// `ready`: the robot's data-ready (may be null); a world tick that failed
  /// there ends the run with BackendError naming the device.
  PilBackend(Backend& robot, PilWorld& world, const PilDataReady* ready, bool realtime)
      : robot_(robot), world_(world), ready_(ready), realtime_(realtime) {}
  SensorSample read() override;
  /// The robot backend's write (after PilDeviceFaults::write_delay_s).
  void write(const ActuatorCommand& cmd) override;
  void halt() noexcept override { robot_.halt(); }
  [[nodiscard]] double now_s() const override { return realtime_ ? robot_.now_s() : world_.time_s(); }
  [[nodiscard]] double sample_time_s() const override { return realtime_ ? robot_.sample_time_s() : world_.time_s(); }
  [[nodiscard]] std::optional<GroundTruth> truth() const override { return world_.truth(); }

 private:
  Backend& robot_;
  PilWorld& world_;
  const PilDataReady* ready_;
  bool realtime_;
};

}  // namespace bb
