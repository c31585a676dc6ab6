/// RobotBackend over the fakes: a good tick, then each run-time device
/// failure showing in the sample; start-up refusals with motors never enabled.
#include "balancebot/robot/robot_backend.hpp"

#include "balancebot/robot/test_tree.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>

// Allocation counter for this test binary, counting only while
// g_count_mallocs is set: malloc interposed (operator new calls malloc); under
// AddressSanitizer, which owns malloc (an interposed one runs before ASan is
// initialised: "CHECK failed: asan_posix.cpp ... tsd_key_inited", and the test
// binary did not start), through the sanitizer's allocation hook instead.
static std::atomic<bool> g_count_mallocs{false};
static std::atomic<long> g_mallocs{0};
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BB_TEST_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define BB_TEST_ASAN 1
#endif
#ifdef BB_TEST_ASAN
// (declared here: GCC ships no sanitizer/allocator_interface.h; both runtimes have it)
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
[[maybe_unused]] static const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(
    [](const volatile void*, std::size_t) {
      if (g_count_mallocs.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
    },
    [](const volatile void*) {});
#else
extern "C" void* __libc_malloc(std::size_t n);
extern "C" void* malloc(std::size_t n) {
  if (g_count_mallocs.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
#endif

namespace bb {
namespace {

class ScriptedRc : public RcSource {
 public:
  bool up = true;
  bool poll(std::array<double, kRcChannels>& out, double) override {
    if (!up) return false;
    out = {0.5, -0.25, 1.0, 0.0, 0.0, 0.0};
    return true;
  }
};

struct BackendRig {
  Board b = load_board("bbblue-5x");
  testing::TempTree tree{b};
  std::unique_ptr<FakeGpio> gpio = make_fake_gpio(b);
  FakeMpu* mpu = nullptr;
  ScriptedRc rc;

  /// `streaming`: the chip streams the robot standing still at 100 Hz; else
  /// it has only the samples the test gives it (set_sample).
  std::unique_ptr<RobotBackend> open(bool streaming = true) {
    auto chip = make_fake_mpu(b, gpio.get());  // INT wired to the data-ready line
    if (!streaming) chip->clear_hold();
    mpu = chip.get();
    RobotDevices d = open_robot_devices(b, tree.root(), *gpio, std::move(chip), 100.0);
    return std::make_unique<RobotBackend>(std::move(d), &rc, 0.01);
  }
  FakeGpio::Line& ready_line() { return gpio->line(b.imu.data_ready.gpio.chip, b.imu.data_ready.gpio.line); }
  std::string enc_file(int i) const { return "/sys/bus/counter/devices/counter" + std::to_string(i) + "/count0/count"; }
  /// What the left (counter0) and right (counter1) count files hold, each line's text.
  void write_encoders(const std::string& left, const std::string& right) {
    tree.write(enc_file(0), left + "\n");
    tree.write(enc_file(1), right + "\n");
  }
};

TEST(RobotBackend, GoodTickReadsEveryDevice) {
  BackendRig r;
  r.tree.write(r.enc_file(0), "100\n");  // origin
  auto be = r.open();
  r.write_encoders("130", "4294967290");  // right turned back 6 counts through the wrap
  const SensorSample s = be->read();
  EXPECT_TRUE(s.imu_valid);
  EXPECT_NEAR(s.accel_mps2[2], 9.80665, 8 * 9.80665 / 32768.0 * 2);
  EXPECT_NEAR(s.gyro_radps[1], 0.0, 1e-12);
  EXPECT_EQ(s.enc_left, 30);
  EXPECT_EQ(s.enc_right, -6);
  EXPECT_NEAR(s.battery_v, 7.4, 0.005);  // the tree holds raw = round((7.4 + 0.10) / scale)
  EXPECT_TRUE(s.rc_valid);
  EXPECT_DOUBLE_EQ(s.rc[0], 0.5);
  EXPECT_GE(s.t_s, 0.0);
  EXPECT_LT(s.t_s, be->now_s() + 1e-9);
  EXPECT_NEAR(be->stats().temp_c, 25.0, 0.01);
}

TEST(RobotBackend, I2cErrorMarksTheImuInvalid) {
  BackendRig r;
  auto be = r.open();
  r.mpu->fail_next(1, EIO);
  const SensorSample s = be->read();
  EXPECT_FALSE(s.imu_valid);
  EXPECT_TRUE(std::isnan(s.gyro_radps[0]) && std::isnan(s.accel_mps2[2]));
  EXPECT_EQ(be->stats().imu_errors, 1);
  EXPECT_TRUE(be->read().imu_valid);  // recovers on the next tick
}

TEST(RobotBackend, StaleImuMarksTheSampleInvalid) {
  BackendRig r;
  auto be = r.open(/*streaming=*/false);
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);  // one sample, then nothing new
  EXPECT_TRUE(be->read().imu_valid);
  const SensorSample s = be->read();
  EXPECT_FALSE(s.imu_valid);
  EXPECT_TRUE(std::isnan(s.gyro_radps[1]));
  EXPECT_EQ(be->stats().imu_stale, 1);
}

TEST(RobotBackend, MissingDataReadyEdgesInARowMarkTheSampleInvalid) {
  BackendRig r;
  auto be = r.open(/*streaming=*/false);
  r.mpu->disconnect_int();  // the INT wire cut: every wait times out
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  // One timeout: the chip is read anyway and its new sample used.
  EXPECT_TRUE(be->read().imu_valid);
  EXPECT_EQ(be->stats().ready_timeouts, 1);
  // A second in a row: the line does not pace the loop; the new sample is not used.
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  const SensorSample s = be->read();
  EXPECT_FALSE(s.imu_valid);
  EXPECT_TRUE(std::isnan(s.gyro_radps[0]));
  EXPECT_EQ(be->stats().ready_timeouts, 2);
  EXPECT_EQ(be->stats().imu_unpaced, 1);
  // The wire back: edge-paced again.
  r.mpu->connect_int(*r.gpio, r.b.imu.data_ready.gpio);
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  EXPECT_TRUE(be->read().imu_valid);
  EXPECT_EQ(be->stats().ready_timeouts, 2);
}

TEST(RobotBackend, EncoderReadErrorMarksThatEncoderOnlyAndKeepsTheCount) {
  BackendRig r;
  auto be = r.open();
  r.write_encoders("7", "25");
  const SensorSample good = be->read();
  EXPECT_EQ(good.enc_right, 25);
  EXPECT_TRUE(good.enc_valid[0] && good.enc_valid[1]);
  r.write_encoders("9", "not a number");
  const SensorSample s = be->read();
  EXPECT_TRUE(s.imu_valid);  // the IMU's reading is good: only the right encoder is lost
  EXPECT_TRUE(std::isfinite(s.gyro_radps[1]));
  EXPECT_TRUE(s.enc_valid[0]);
  EXPECT_FALSE(s.enc_valid[1]);
  EXPECT_EQ(s.enc_left, 9);
  EXPECT_EQ(s.enc_right, 25);
  EXPECT_EQ(be->stats().encoder_errors[1], 1);
  EXPECT_EQ(be->stats().encoder_errors[0], 0);
  r.tree.write(r.enc_file(1), "31\n");  // readable again
  const SensorSample back = be->read();
  EXPECT_TRUE(back.enc_valid[1]);
  EXPECT_EQ(back.enc_right, 31);
}

TEST(RobotBackend, BothEncodersUnreadableAreBothMarked) {
  BackendRig r;
  auto be = r.open();
  r.write_encoders("x", "");
  const SensorSample s = be->read();
  EXPECT_TRUE(s.imu_valid);
  EXPECT_FALSE(s.enc_valid[0]);
  EXPECT_FALSE(s.enc_valid[1]);
  EXPECT_EQ(be->stats().encoder_errors[0], 1);
  EXPECT_EQ(be->stats().encoder_errors[1], 1);
}

TEST(RobotBackend, BatteryErrorGivesNaN) {
  BackendRig r;
  auto be = r.open();
  r.tree.write("/sys/bus/iio/devices/iio:device0/in_voltage6_raw", "5000\n");  // above raw_max 4095
  const SensorSample s = be->read();
  EXPECT_TRUE(std::isnan(s.battery_v));
  EXPECT_TRUE(s.imu_valid);
}

TEST(RobotBackend, RcLinkDownIsNotValid) {
  BackendRig r;
  auto be = r.open();
  r.rc.up = false;
  const SensorSample s = be->read();
  EXPECT_FALSE(s.rc_valid);
  EXPECT_DOUBLE_EQ(s.rc[0], 0.0);
}

TEST(RobotBackend, WriteDrivesAndHaltLatchesOff) {
  BackendRig r;
  auto be = r.open();
  const GpioRef& stby = r.b.motors.standby;
  EXPECT_FALSE(r.gpio->active(stby.chip, stby.line));
  be->write({0.5, 0.25, true});
  EXPECT_TRUE(r.gpio->active(stby.chip, stby.line));
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm0/duty_cycle"), "20000");
  be->write({0.5, 0.25, false});  // disarmed: drivers off
  EXPECT_FALSE(r.gpio->active(stby.chip, stby.line));
  be->write({0.5, 0.25, true});
  be->halt();
  be->halt();
  EXPECT_FALSE(r.gpio->active(stby.chip, stby.line));
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm0/enable"), "0");
  be->write({0.9, 0.9, true});  // ignored after halt
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm0/duty_cycle"), "0");
}

TEST(RobotBackend, MotorWriteFailureHaltsAndThrows) {
  BackendRig r;
  auto be = r.open();
  r.gpio->line(r.b.motors.left.dir_a.chip, r.b.motors.left.dir_a.line).fail = true;
  EXPECT_THROW(be->write({0.5, 0.0, true}), BackendError);
  EXPECT_FALSE(r.gpio->active(r.b.motors.standby.chip, r.b.motors.standby.line));
}

TEST(RobotBackend, StartUpFailureNamesTheDeviceAndLeavesMotorsOff) {
  BackendRig r;
  std::filesystem::remove_all(r.tree.path("/sys/bus/iio/devices/iio:device0"));
  try {
    (void)r.open();
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("battery voltage"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(r.gpio->active(r.b.motors.standby.chip, r.b.motors.standby.line));
  EXPECT_EQ(r.tree.read("/sys/class/pwm/pwmchip0/pwm0/enable"), "0");
}

TEST(RobotBackend, ADataReadyLineThatCannotBeRequestedNamesTheBoardKey) {
  BackendRig r;
  r.b.imu.data_ready.gpio.line = 99;  // past the chip's 32 lines
  try {
    (void)r.open();
    FAIL() << "a data-ready line that does not exist was taken";
  } catch (const DeviceError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("IMU data-ready line (imu.data_ready.gpio: "), std::string::npos) << w;
    EXPECT_NE(w.find("imu.data_ready.mode: timer"), std::string::npos) << w;
  }
  EXPECT_FALSE(r.gpio->active(r.b.motors.standby.chip, r.b.motors.standby.line));
}

TEST(RobotBackend, ReadAndWriteDoNotAllocate) {
  BackendRig r;
  auto be = r.open(/*streaming=*/false);
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  (void)be->read();
  be->write({0.1, 0.1, true});
  // The drivers' own allocations: a real sysfs consults no rules (the fake
  // kernel's checks read files and keep a log).
  DeviceWriteRules* rules = install_device_write_rules(nullptr);
  long before = g_mallocs.load();
  g_count_mallocs = true;
  for (int k = 0; k < 200; ++k) {
    r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);  // an edge now, not the held sample's every 10 ms
    const SensorSample s = be->read();
    be->write({k % 2 ? 0.3 : -0.3, s.imu_valid ? 0.2 : 0.0, true});
  }
  g_count_mallocs = false;
  install_device_write_rules(rules);
  EXPECT_EQ(g_mallocs.load() - before, 0);
  // The counter does count: one allocation is seen.
  g_count_mallocs = true;
  auto* p = new std::array<double, 64>();
  g_count_mallocs = false;
  delete p;
  EXPECT_GE(g_mallocs.load() - before, 1);
}

TEST(RobotBackend, TimerModeIsPacedByAbsoluteDeadlines) {
  BackendRig r;
  r.b.imu.data_ready.mode = DataReadyMode::timer;
  auto be = r.open();
  const double t0 = be->read().t_s;
  double t = t0;
  for (int k = 0; k < 5; ++k) t = be->read().t_s;
  EXPECT_NEAR(t - t0, 0.05, 0.02);  // 5 periods of 10 ms
  EXPECT_EQ(r.mpu->reg(mpu_reg::kIntEnable), 0);
}

/// The FakeGpio, with a sample landing on the IMU just before the data-ready
/// line is requested (between the chip's set-up and the request, in the order
/// that requested the line last).
class SampleAtLineRequest final : public GpioProvider {
 public:
  SampleAtLineRequest(FakeGpio& g, FakeMpu*& mpu) : g_(g), mpu_(mpu) {}
  std::unique_ptr<GpioOut> output(const GpioRef& ref, bool initial_active, const std::string& consumer) override {
    return g_.output(ref, initial_active, consumer);
  }
  std::unique_ptr<GpioIn> input(const GpioRef& ref, const std::string& consumer) override { return g_.input(ref, consumer); }
  std::unique_ptr<GpioEdge> edge(const GpioRef& ref, Edge e, const std::string& consumer) override {
    mpu_->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
    return g_.edge(ref, e, consumer);
  }

 private:
  FakeGpio& g_;
  FakeMpu*& mpu_;
};

TEST(ImuDataReady, SampleBeforeLineRequestDoesNotStallTheRun) {
  // Requested after the chip enabled RAW_RDY, the line would come up with INT
  // already latched low: no edge then, and none for the samples after (INT
  // held), so without a read of the chip every tick would time out.
  BackendRig r;
  auto chip = make_fake_mpu(r.b, r.gpio.get());
  chip->clear_hold();  // only the test's samples
  r.mpu = chip.get();
  SampleAtLineRequest gpio(*r.gpio, r.mpu);
  RobotDevices d = open_robot_devices(r.b, r.tree.root(), gpio, std::move(chip), 100.0);
  RobotBackend be(std::move(d), &r.rc, 0.01);
  EXPECT_FALSE(r.mpu->int_asserted()) << "the set-up left INT latched";
  for (int k = 0; k < 20; ++k) {
    r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
    const SensorSample s = be.read();
    EXPECT_TRUE(s.imu_valid) << "tick " << k;
  }
  EXPECT_EQ(be.stats().ready_timeouts, 0);
  EXPECT_EQ(be.stats().imu_stale, 0);
}

TEST(ImuDataReady, TimeoutReadsTheChipAndClearsTheLatch) {
  // A read that fails leaves INT latched: the next sample makes no edge and
  // the wait times out. Reading the chip then clears the latch and gives the
  // new sample; the tick after is edge-paced again.
  BackendRig r;
  auto be = r.open(/*streaming=*/false);
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  r.mpu->fail_next(1, EIO);
  EXPECT_FALSE(be->read().imu_valid);
  EXPECT_EQ(be->stats().imu_errors, 1);
  EXPECT_TRUE(r.mpu->int_asserted()) << "the failed read released INT";
  r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  const SensorSample s = be->read();
  EXPECT_EQ(be->stats().ready_timeouts, 1);
  EXPECT_TRUE(s.imu_valid) << "the sample read after the timeout is new";
  EXPECT_FALSE(r.mpu->int_asserted()) << "the timeout's read did not clear the latch";
  for (int k = 0; k < 10; ++k) {
    r.mpu->set_sample({0, 0, 9.8}, {0, 0, 0}, 25);
    EXPECT_TRUE(be->read().imu_valid) << "tick " << k;
  }
  EXPECT_EQ(be->stats().ready_timeouts, 1) << "not edge-paced again";
  // A timeout with nothing new: read, counted stale.
  const SensorSample stale = be->read();
  EXPECT_FALSE(stale.imu_valid);
  EXPECT_EQ(be->stats().ready_timeouts, 2);
  EXPECT_EQ(be->stats().imu_stale, 1);
}

}  // namespace
}  // namespace bb
