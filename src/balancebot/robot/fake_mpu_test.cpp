/// FakeMpu as strict as the MPU-9250: the INT pin (latched or pulsed, its
/// polarity, no new edge while held), RAW_DATA_RDY at most once per sample
/// period for a held sample, and no answer for the start-up time after H_RESET.
#include "balancebot/robot/fake_mpu.hpp"

#include "balancebot/robot/mpu.hpp"

#include <gtest/gtest.h>

#include <cerrno>

namespace bb {
namespace {

using namespace std::chrono_literals;

constexpr const char* kMpuChip = "481ae000.gpio";

struct MpuRig {
  FakeGpio gpio;
  FakeMpu mpu;
  GpioRef int_line;
  FakeMpu::Clock::time_point now = FakeMpu::Clock::time_point{} + 1h;

  MpuRig() {
    gpio.add_chip(kMpuChip);
    int_line.chip = kMpuChip;
    int_line.line = 21;
    mpu.set_clock([this] { return now; });
    mpu.connect_int(gpio, int_line);
  }
  /// INT_PIN_CFG and RAW_RDY_EN as given.
  void configure(std::uint8_t pin_cfg) {
    ASSERT_TRUE(mpu.write_reg(mpu_reg::kIntPinCfg, pin_cfg));
    ASSERT_TRUE(mpu.write_reg(mpu_reg::kIntEnable, mpu_reg::kRawRdyEn));
  }
  void sample() { mpu.set_sample({0, 0, 9.8}, {0, 0, 0}, 25); }
  bool level() { return gpio.line(kMpuChip, 21).level; }
  std::uint8_t read(std::uint8_t reg) {
    std::uint8_t v = 0;
    EXPECT_TRUE(mpu.read_regs(reg, &v, 1));
    return v;
  }
};

TEST(FakeMpu, LatchedIntGivesNoNewEdgeUntilIntStatusRead) {
  MpuRig r;
  auto edge = r.gpio.edge(r.int_line, Edge::falling, "test");
  r.configure(mpu_reg::kActlLow | mpu_reg::kLatchInt);  // latched, cleared only by reading INT_STATUS
  EXPECT_TRUE(r.level()) << "active low: idle high";
  r.sample();
  EXPECT_TRUE(r.mpu.int_asserted());
  EXPECT_FALSE(r.level());
  EXPECT_EQ(edge->wait(0.05), 1);
  // Held: later samples make no new edge, and other reads do not release it.
  r.sample();
  r.sample();
  EXPECT_EQ(r.read(mpu_reg::kWhoAmI), 0x71);
  r.sample();
  EXPECT_EQ(edge->wait(0.05), 0);
  EXPECT_FALSE(r.level());
  EXPECT_EQ(r.mpu.int_assertions(), 1);
  // Reading INT_STATUS clears it and releases the pin; the next sample is an edge again.
  EXPECT_EQ(r.read(mpu_reg::kIntStatus) & mpu_reg::kRawDataRdy, mpu_reg::kRawDataRdy);
  EXPECT_FALSE(r.mpu.int_asserted());
  EXPECT_TRUE(r.level());
  EXPECT_EQ(edge->wait(0.05), 0);
  r.sample();
  EXPECT_EQ(edge->wait(0.05), 1);
}

TEST(FakeMpu, AnyReadClearsALatchWithAnyRead2Clear) {
  MpuRig r;
  auto edge = r.gpio.edge(r.int_line, Edge::falling, "test");
  r.configure(mpu_reg::kActlLow | mpu_reg::kLatchInt | mpu_reg::kAnyReadClear);
  r.sample();
  EXPECT_EQ(edge->wait(0.05), 1);
  (void)r.read(mpu_reg::kWhoAmI);
  EXPECT_FALSE(r.mpu.int_asserted());
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), 0) << "the status went with the first read";
  r.sample();
  EXPECT_EQ(edge->wait(0.05), 1);
}

TEST(FakeMpu, UnlatchedIntPulsesAnEdgePerSample) {
  MpuRig r;
  auto edge = r.gpio.edge(r.int_line, Edge::falling, "test");
  r.configure(mpu_reg::kActlLow);  // 50 us pulses
  r.sample();
  r.sample();
  r.sample();
  EXPECT_FALSE(r.mpu.int_asserted());
  EXPECT_TRUE(r.level());
  int edges = 0;
  while (edge->wait(0.0) == 1) ++edges;
  EXPECT_EQ(edges, 3);
}

TEST(FakeMpu, IntPolarityFollowsActl) {
  MpuRig r;
  auto edge = r.gpio.edge(r.int_line, Edge::rising, "test");
  r.configure(mpu_reg::kLatchInt | mpu_reg::kAnyReadClear);  // active high
  EXPECT_FALSE(r.level());
  r.sample();
  EXPECT_TRUE(r.level());
  EXPECT_EQ(edge->wait(0.05), 1);
}

TEST(FakeMpu, NoInterruptWithoutRawRdyEn) {
  MpuRig r;
  auto edge = r.gpio.edge(r.int_line, Edge::falling, "test");
  ASSERT_TRUE(r.mpu.write_reg(mpu_reg::kIntPinCfg, mpu_reg::kActlLow | mpu_reg::kLatchInt));
  r.sample();
  EXPECT_FALSE(r.mpu.int_asserted());
  EXPECT_EQ(edge->wait(0.05), 0);
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), mpu_reg::kRawDataRdy) << "the status is set all the same";
}

TEST(FakeMpu, DisconnectedIntLeavesTheLineToItsPull) {
  MpuRig r;
  r.gpio.set_pull(kMpuChip, 21, true);
  auto edge = r.gpio.edge(r.int_line, Edge::falling, "test");
  r.configure(mpu_reg::kActlLow | mpu_reg::kLatchInt);
  r.mpu.disconnect_int();
  r.sample();
  EXPECT_TRUE(r.mpu.int_asserted());
  EXPECT_TRUE(r.level());
  EXPECT_EQ(edge->wait(0.05), 0);
  r.mpu.connect_int(r.gpio, r.int_line);  // wired again: the held INT pulls the line low
  EXPECT_EQ(edge->wait(0.05), 1);
}

TEST(FakeMpu, NoAnswerRightAfterReset) {
  MpuRig r;
  ASSERT_TRUE(r.mpu.write_reg(mpu_reg::kSmplrtDiv, 9));
  ASSERT_TRUE(r.mpu.write_reg(mpu_reg::kPwrMgmt1, mpu_reg::kHReset));  // acknowledged, then the reset
  EXPECT_EQ(r.mpu.resets(), 1);
  std::uint8_t who = 0;
  EXPECT_FALSE(r.mpu.read_regs(mpu_reg::kWhoAmI, &who, 1));
  EXPECT_EQ(r.mpu.last_error(), EREMOTEIO) << "no ACK: i2c-omap's error for a NACK";
  EXPECT_FALSE(r.mpu.write_reg(mpu_reg::kPwrMgmt1, mpu_reg::kClkPll));
  r.now += FakeMpu::kStartUp - 1ms;
  EXPECT_FALSE(r.mpu.read_regs(mpu_reg::kWhoAmI, &who, 1));
  r.now += 1ms;
  ASSERT_TRUE(r.mpu.read_regs(mpu_reg::kWhoAmI, &who, 1));
  EXPECT_EQ(who, 0x71);
  // Registers at their reset values.
  EXPECT_EQ(r.read(mpu_reg::kSmplrtDiv), 0);
  EXPECT_EQ(r.read(mpu_reg::kPwrMgmt1), 0x01);
  EXPECT_EQ(r.read(mpu_reg::kIntPinCfg), 0);
}

TEST(FakeMpu, HeldSampleIsNewOncePerSamplePeriod) {
  MpuRig r;
  ASSERT_TRUE(r.mpu.write_reg(mpu_reg::kSmplrtDiv, 9));  // 1 kHz / 10 = 100 Hz
  r.mpu.hold_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), mpu_reg::kRawDataRdy);
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), 0) << "read again at once: nothing new";
  r.now += 9ms;
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), 0);
  r.now += 1ms;
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), mpu_reg::kRawDataRdy);
  r.now += 35ms;  // 3.5 periods: one new sample (the latest) for the reader
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), mpu_reg::kRawDataRdy);
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), 0);
  r.mpu.clear_hold();
  r.now += 100ms;
  EXPECT_EQ(r.read(mpu_reg::kIntStatus), 0);
}

TEST(FakeMpu, HeldSampleRaisesIntAtTheSampleRateWhileAnEdgeWaits) {
  // The real clock: a wait sleeps until the next sample, which asserts INT.
  FakeGpio gpio;
  gpio.add_chip(kMpuChip);
  GpioRef line;
  line.chip = kMpuChip;
  line.line = 21;
  FakeMpu mpu;
  mpu.connect_int(gpio, line);
  auto edge = gpio.edge(line, Edge::falling, "test");
  ASSERT_TRUE(mpu.write_reg(mpu_reg::kSmplrtDiv, 9));
  ASSERT_TRUE(mpu.write_reg(mpu_reg::kIntPinCfg, mpu_reg::kActlLow | mpu_reg::kLatchInt | mpu_reg::kAnyReadClear));
  ASSERT_TRUE(mpu.write_reg(mpu_reg::kIntEnable, mpu_reg::kRawRdyEn));
  mpu.hold_sample({0, 0, 9.8}, {0, 0, 0}, 25);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint8_t status = 0;
  int fresh = 0;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(edge->wait(0.05), 1) << "wait " << k;
    ASSERT_TRUE(mpu.read_regs(mpu_reg::kIntStatus, &status, 1));
    fresh += status & mpu_reg::kRawDataRdy;
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(fresh, 5);
  EXPECT_GE(elapsed, 0.035) << "5 samples at 100 Hz, the first at once";
}

}  // namespace
}  // namespace bb
