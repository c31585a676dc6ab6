/// Per-tick cost of the robot's driver reads, against the fakes: the IMU over
/// the register-level fake MPU, one encoder and the ADC over a fake sysfs tree
/// in the temporary directory, and a whole RobotBackend::read() + write().
/// (On the robot, sysfs reads and i2c-dev transactions cost more: these
/// numbers are the drivers' own share.)
#include "balancebot/robot/robot_backend.hpp"
#include "balancebot/robot/test_tree.hpp"

#include <benchmark/benchmark.h>

namespace bb {
namespace {

/// The benchmark's loop over one driver's read(value).
template <class Device, class Value>
void time_reads(benchmark::State& state, Device& device, Value& value) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(device.read(value));
    benchmark::DoNotOptimize(value);
  }
}

void BM_MpuRead(benchmark::State& state) {
  const Board b = load_board("bbblue-5x");
  auto chip = make_fake_mpu(b);
  Mpu9250::Options o;
  o.reset_wait_s = 0.02;  // the fake, like the chip, does not answer for 11 ms after H_RESET
  Mpu9250 mpu(*chip, b.imu, o);
  ImuSample s;
  time_reads(state, mpu, s);
}
BENCHMARK(BM_MpuRead);

void BM_EncoderRead(benchmark::State& state) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  SysfsEncoder e(tree.root(), b.encoder_left, "left encoder");
  std::int64_t c = 0;
  time_reads(state, e, c);
}
BENCHMARK(BM_EncoderRead);

void BM_BatteryRead(benchmark::State& state) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  IioVoltage v(tree.root(), b.adc, b.adc.battery, "battery");
  double volts = 0.0;
  time_reads(state, v, volts);
}
BENCHMARK(BM_BatteryRead);

void BM_RobotBackendTick(benchmark::State& state) {
  const Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  auto gpio = make_fake_gpio(b);
  auto chip = make_fake_mpu(b, gpio.get());
  FakeMpu* mpu = chip.get();
  RobotDevices d = open_robot_devices(b, tree.root(), *gpio, std::move(chip), 100.0);
  NoRc rc;
  RobotBackend be(std::move(d), &rc, 0.01);
  ActuatorCommand cmd{0.1, -0.1, true};
  for (auto _ : state) {
    // A new sample (its INT edge) each tick: not the held one's 100 Hz pace.
    mpu->set_sample({0.0, 0.0, 9.80665}, {0.0, 0.0, 0.0}, 25.0);
    SensorSample s = be.read();
    benchmark::DoNotOptimize(s);
    cmd.duty_left = -cmd.duty_left;  // a direction change every tick: the worst case
    be.write(cmd);
  }
}
BENCHMARK(BM_RobotBackendTick);

}  // namespace
}  // namespace bb
