/// Processor in the loop: the world decodes what the real drivers write, the
/// real drivers read what the world simulates, and the runtime balances the
/// simulated robot through them.
#include "balancebot/pil/pil_world.hpp"

#include "balancebot/config/config.hpp"
#include "balancebot/control/control_step.hpp"
#include "balancebot/robot/dsm_receiver.hpp"
#include "balancebot/robot/encoder.hpp"
#include "balancebot/robot/robot_backend.hpp"
#include "balancebot/robot/test_tree.hpp"
#include "balancebot/runtime/runtime.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

namespace bb {
namespace {

constexpr double kDt = 0.01;

/// A board, its fake tree and devices, a simulator and the world over them.
struct PilRig {
  Board b;
  testing::TempTree tree;
  Config cfg;
  Simulator sim;
  std::unique_ptr<FakeGpio> gpio;
  FakeMpu* mpu = nullptr;
  std::unique_ptr<PilWorld> world;
  PilDataReady* ready = nullptr;
  std::unique_ptr<RobotBackend> robot;

  explicit PilRig(const std::string& board = "bbblue-5x", PilWorldOptions wo = {}, RcSource* rc = nullptr)
      : PilRig(load_board(board), std::move(wo), rc) {}
  PilRig(Board board, PilWorldOptions wo, RcSource* rc)
      : b(std::move(board)), tree(b), cfg(load_config("")), sim(plant_config(cfg), [] {
          SimOptions o;
          o.seed = 7;
          o.control_dt_s = kDt;
          return o;
        }()) {
    sim.reset(PlantState{});
    gpio = make_fake_gpio(b);
    auto chip = make_fake_mpu(b);
    mpu = chip.get();
    wo.dt_s = kDt;
    world = std::make_unique<PilWorld>(b, tree.root(), sim, *gpio, *mpu, std::move(wo));
    RobotDevices d = open_robot_devices(b, tree.root(), *gpio, std::move(chip), 1.0 / kDt);
    auto r = std::make_unique<PilDataReady>(*world, std::move(d.data_ready));
    ready = r.get();
    d.data_ready = std::move(r);
    robot = std::make_unique<RobotBackend>(std::move(d), rc, kDt);
  }
};

PilWorldOptions fast() {
  PilWorldOptions o;
  o.realtime = false;
  return o;
}

TEST(PilWorld, SensorSampleMatchesTheSimulatorThroughTheDrivers) {
  // Two identical simulators: one read directly, one through the world and the
  // drivers, with the IMU mounted turned (the world rotates into the chip
  // frame, the driver back into the body frame).
  Board board = load_board("bbblue-5x");
  board.imu.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  PilRig r(board, fast(), nullptr);
  Simulator ref(plant_config(r.cfg), [] {
    SimOptions o;
    o.seed = 7;
    o.control_dt_s = kDt;
    return o;
  }());
  PlantState st;
  st.theta_rad = 0.15;
  st.theta_dot_radps = 0.5;
  st.phi_left_dot_radps = 4.0;
  st.phi_right_dot_radps = 2.5;
  r.sim.reset(st);
  ref.reset(st);
  PilBackend be(*r.robot, *r.world, r.ready, false);
  const double gyro_lsb = 2000.0 / 32768.0 * M_PI / 180.0;
  const double accel_lsb = 8.0 * 9.80665 / 32768.0;
  const double adc_lsb = r.b.adc.battery.scale_v;
  for (int k = 0; k < 50; ++k) {
    if (k > 0) ref.advance(kDt);
    const SensorSample want = ref.sample();
    const SensorSample got = be.read();
    ASSERT_TRUE(got.imu_valid);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(got.gyro_radps[i], want.gyro_radps[i], gyro_lsb) << "tick " << k << " gyro " << i;
      EXPECT_NEAR(got.accel_mps2[i], want.accel_mps2[i], accel_lsb) << "tick " << k << " accel " << i;
    }
    EXPECT_EQ(got.enc_left, want.enc_left) << "tick " << k;
    EXPECT_EQ(got.enc_right, want.enc_right) << "tick " << k;
    EXPECT_NEAR(got.battery_v, want.battery_v, adc_lsb);
    be.write(ActuatorCommand{0.0, 0.0, false});
  }
  EXPECT_NE(r.robot->stats().ticks, 0);
}

TEST(PilWorld, CountsCrossTheThirtyTwoBitWrapOnBothInterfaces) {
  for (const char* board : {"bbblue-5x", "bbblue-4x-ti"}) {
    PilRig r(board, fast());
    PilBackend be(*r.robot, *r.world, r.ready, false);
    // Drive the wheels backwards: the counts go negative, so the 32-bit channel wraps below 0.
    std::int64_t last = 0;
    for (int k = 0; k < 40; ++k) {
      const SensorSample s = be.read();
      last = s.enc_left;
      be.write(ActuatorCommand{-0.8, -0.8, true});
    }
    EXPECT_LT(last, -10) << board;
    EXPECT_EQ(last, r.sim.sample().enc_left) << board;
  }
}

TEST(PilWorld, DecodesDutyDirectionAndStandbyFromTheDeviceFiles) {
  PilRig r("bbblue-5x", fast());
  PilBackend be(*r.robot, *r.world, r.ready, false);
  (void)be.read();
  be.write(ActuatorCommand{0.5, -0.25, true});
  (void)be.read();  // tick 1 reads what tick 0 wrote
  const PilMotorState& m = r.world->motors();
  EXPECT_TRUE(m.standby_on);
  EXPECT_TRUE(m.command.motors_enabled);
  // The period is 40000 ns: 0.5 and 0.25 are exact.
  EXPECT_DOUBLE_EQ(m.duty[0], 0.5);
  EXPECT_DOUBLE_EQ(m.duty[1], -0.25);
  be.write(ActuatorCommand{0.0, 0.0, false});
  (void)be.read();
  EXPECT_FALSE(r.world->motors().standby_on);
  EXPECT_FALSE(r.world->motors().command.motors_enabled);
  EXPECT_EQ(r.world->motors().duty[0], 0.0);
}

// The counter counts only while enabled (ti-eqep's PHEN; the legacy eQEP's
// `enabled`): disabled, its count holds while the wheel turns, and enabled
// again it goes on from there.
TEST(PilWorld, ACounterCountsOnlyWhileEnabled) {
  for (const char* board : {"bbblue-5x", "bbblue-4x-ti"}) {
    PilRig r(board, fast());
    PilBackend be(*r.robot, *r.world, r.ready, false);
    const auto dir = resolve_encoder_dir(r.tree.root(), r.b.encoder_left);
    ASSERT_TRUE(dir) << board;
    const bool eqep = r.b.encoder_left.interface == EncoderInterface::eqep;
    const std::string enable = *dir + (eqep ? "/enabled" : "/count0/enable");
    const std::string count = *dir + (eqep ? "/position" : "/count0/count");
    const auto drive = [&](int ticks) {
      for (int k = 0; k < ticks; ++k) {
        (void)be.read();
        be.write(ActuatorCommand{0.8, 0.8, true});
      }
    };
    drive(20);
    ASSERT_EQ(write_text_file(enable, "0"), 0) << board;
    const auto held = read_text_file(count);
    ASSERT_TRUE(held) << board;
    EXPECT_NE(*held, "0") << board;
    drive(20);
    EXPECT_EQ(read_text_file(count), held) << board << ": a disabled counter counted";
    ASSERT_EQ(write_text_file(enable, "1"), 0) << board;
    drive(2);
    const auto resumed = read_text_file(count);
    ASSERT_TRUE(resumed) << board;
    // Two ticks of the wheel beyond where it held, not a jump to the plant's count.
    const long long step = std::llabs(std::stoll(*resumed) - std::stoll(*held));
    EXPECT_GT(step, 0) << board;
    EXPECT_LT(step, std::llabs(std::stoll(*held)) / 4) << board;
  }
}

// A disabled ehrpwm output is forced low: with a direction line high the
// TB6612 short-brakes the wheel (driven at duty 0); it does not coast.
TEST(PilWorld, ADisabledPwmWithADirectionLineHighIsAShortBrake) {
  PilRig r("bbblue-5x", fast());
  PilBackend be(*r.robot, *r.world, r.ready, false);
  (void)be.read();
  be.write(ActuatorCommand{0.5, 0.5, true});
  (void)be.read();
  ASSERT_TRUE(r.world->motors().command.motors_enabled);
  for (int ch = 0; ch < 2; ++ch)
    ASSERT_EQ(write_text_file(r.tree.path("/sys/class/pwm/pwmchip0/pwm" + std::to_string(ch) + "/enable"), "0"), 0);
  (void)be.read();
  const PilMotorState& m = r.world->motors();
  EXPECT_FALSE(m.pwm_enabled[0]);
  EXPECT_TRUE(m.command.motors_enabled);  // braked, not coasting
  EXPECT_EQ(m.duty[0], 0.0);
  EXPECT_EQ(m.duty[1], 0.0);
}

TEST(PilWorld, ADroppedSampleIsStaleToTheDriver) {
  PilRig r("bbblue-5x", fast());
  r.sim.schedule(FaultEvent{FaultKind::imu_dropout, 0.02, 0.03, 0.0});
  PilBackend be(*r.robot, *r.world, r.ready, false);
  std::vector<bool> valid;
  for (int k = 0; k < 8; ++k) {
    valid.push_back(be.read().imu_valid);
    be.write(ActuatorCommand{0.0, 0.0, false});
  }
  EXPECT_TRUE(valid[0]);
  EXPECT_TRUE(valid[1]);
  EXPECT_FALSE(valid[2]);
  EXPECT_FALSE(valid[4]);
  EXPECT_TRUE(valid[7]);
  EXPECT_GT(r.robot->stats().imu_stale, 0);
}

TEST(PilWorld, TheDataReadyEdgeIsTheImuIntPin) {
  // Each tick's sample asserts the FakeMpu's INT (latched, active low); the
  // driver's read releases it; the line's falling edge paces the driver.
  PilRig r("bbblue-5x", fast());
  PilBackend be(*r.robot, *r.world, r.ready, false);
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(be.read().imu_valid) << "tick " << k;
    EXPECT_FALSE(r.mpu->int_asserted()) << "tick " << k;
  }
  EXPECT_EQ(r.mpu->int_assertions(), 10);
  EXPECT_EQ(r.robot->stats().ready_timeouts, 0);
  // The wire cut: no edge; the chip is still read after the timeout.
  r.world->faults().no_data_ready = true;
  EXPECT_TRUE(be.read().imu_valid);
  EXPECT_FALSE(be.read().imu_valid);
  EXPECT_EQ(r.robot->stats().ready_timeouts, 2);
  r.world->faults().no_data_ready = false;
  EXPECT_TRUE(be.read().imu_valid);
  EXPECT_EQ(r.robot->stats().ready_timeouts, 2);
}

TEST(PilWorld, OneFailedImuReadDoesNotStallTheRun) {
  // The failed read leaves INT latched, so the next sample makes no edge: the
  // tick after times out, and its read of the chip clears the latch.
  PilRig r("bbblue-5x", fast());
  PilBackend be(*r.robot, *r.world, r.ready, false);
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(be.read().imu_valid);
  r.world->faults().imu_bus_fails = true;
  EXPECT_FALSE(be.read().imu_valid);
  r.world->faults().imu_bus_fails = false;
  std::vector<bool> valid;
  for (int k = 0; k < 20; ++k) valid.push_back(be.read().imu_valid);
  EXPECT_EQ(std::count(valid.begin(), valid.end(), true), 20) << "the IMU stayed invalid after one failed read";
  EXPECT_EQ(r.robot->stats().ready_timeouts, 1);
}

TEST(PilWorld, AMissingDeviceFileEndsTheRunNamingIt) {
  // The world opens its files at its first tick (after the drivers exported the PWM channels).
  PilRig fresh("bbblue-5x", fast());
  std::filesystem::remove_all(fresh.tree.root() + "/sys/bus/iio");
  PilBackend be2(*fresh.robot, *fresh.world, fresh.ready, false);
  try {
    (void)be2.read();
    FAIL() << "no error";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("PIL battery"), std::string::npos) << e.what();
  }
}

TEST(PilWorld, RuntimeBalancesTheSimulatedRobotThroughTheDrivers) {
  PilRig r("bbblue-5x", fast());
  PilBackend be(*r.robot, *r.world, r.ready, false);
  HoldMission mission;
  RuntimeOptions ro;
  ro.dt_s = kDt;
  ro.duration_s = 10.0;
  ro.params = r.cfg.runtime;
  ro.startup.pulse_until_armed = true;
  std::vector<TelemetryRow> rows;
  ro.observe = [&rows](const TelemetryRow& row) { rows.push_back(row); };
  const RunResult res = run_mission(be, mission, make_control_constants(r.cfg), ro);
  EXPECT_FALSE(res.fell);
  EXPECT_EQ(res.ticks, 1001);
  ASSERT_TRUE(res.final_truth);
  EXPECT_LT(std::abs(res.final_truth->theta_rad), 0.05);
  EXPECT_LT(std::hypot(res.final_truth->x_m, res.final_truth->y_m), 0.1);
  EXPECT_TRUE(is_armed(res.final_state.safety.mode));
}

TEST(PilWorld, RadioSticksArriveAsDsmFramesOverThePseudoTerminal) {
  PilWorldOptions wo;
  wo.realtime = true;  // the receiver times frames on the wall clock
  wo.rc = [](double t, std::array<double, kRcChannels>& ch) {
    ch = {0.5, -0.25, 1.0, 0.0, 0.0, 0.0};
    return t < 0.5;  // link lost after 0.5 s
  };
  // The receiver opens the pty the world made: build the world first.
  Board b = load_board("bbblue-5x");
  testing::TempTree tree(b);
  Config cfg = load_config("");
  SimOptions so;
  so.control_dt_s = kDt;
  Simulator sim(plant_config(cfg), so);
  sim.reset(PlantState{});
  auto gpio = make_fake_gpio(b);
  auto chip = make_fake_mpu(b);
  FakeMpu* mpu = chip.get();
  wo.dt_s = kDt;
  PilWorld world(b, tree.root(), sim, *gpio, *mpu, wo);
  DsmReceiverConfig rc;
  rc.device = world.dsm_device();
  DsmReceiver radio(rc);
  RobotDevices d = open_robot_devices(b, tree.root(), *gpio, std::move(chip), 1.0 / kDt);
  auto ready = std::make_unique<PilDataReady>(world, std::move(d.data_ready));
  PilDataReady* rp = ready.get();
  d.data_ready = std::move(ready);
  RobotBackend robot(std::move(d), &radio, kDt);
  PilBackend be(robot, world, rp, true);
  bool seen = false;
  SensorSample up{};
  for (int k = 0; k < 40; ++k) {
    const SensorSample s = be.read();
    if (s.rc_valid && !seen) {
      seen = true;
    }
    if (s.rc_valid) up = s;
  }
  ASSERT_TRUE(seen) << "no valid link within 0.4 s";
  // One count of 2048-mode resolution is 1/686 of the half travel.
  EXPECT_NEAR(up.rc[0], 0.5, 2.0 / 686.0);
  EXPECT_NEAR(up.rc[1], -0.25, 2.0 / 686.0);
  EXPECT_NEAR(up.rc[2], 1.0, 2.0 / 686.0);
  // 0.3 s without frames: the link is down.
  SensorSample last{};
  for (int k = 0; k < 50; ++k) last = be.read();
  EXPECT_FALSE(last.rc_valid);
  EXPECT_GT(world.dsm_frames_sent(), 30);
}

}  // namespace
}  // namespace bb

namespace bb {
namespace {

/// A mission that balances, then puts a device failure on the world at `at_s`.
class InjectAt final : public Mission {
 public:
  InjectAt(PilWorld& w, double at_s, std::function<void(PilDeviceFaults&)> f) : w_(w), at_s_(at_s), f_(std::move(f)) {}
  MissionOutput update(const MissionInput& in) override {
    if (!done_ && in.t_s >= at_s_ - 1e-9) {
      f_(w_.faults());
      done_ = true;
      tick_ = in.tick;
    }
    return {};
  }
  std::int64_t tick_ = -1;

 private:
  PilWorld& w_;
  double at_s_;
  std::function<void(PilDeviceFaults&)> f_;
  bool done_ = false;
};

struct Reaction {
  std::int64_t armed_ticks = 0;     ///< ticks armed before the injection
  std::int64_t latency = -1;        ///< ticks from the injection to the first disarmed row
  double reason = -1;               ///< the reason code in that row
  bool driven_after = false;        ///< any duty after the disarm
};

Reaction run_with(const char* board, bool realtime, std::function<void(PilDeviceFaults&)> inject, double duration_s = 4.0,
                  std::vector<TelemetryRow>* rows_out = nullptr, std::int64_t* inject_tick = nullptr) {
  PilWorldOptions wo;
  wo.realtime = realtime;
  PilRig r(board, wo);
  PilBackend be(*r.robot, *r.world, r.ready, realtime);
  InjectAt mission(*r.world, 3.0, std::move(inject));
  RuntimeOptions ro;
  ro.dt_s = kDt;
  ro.duration_s = duration_s;
  ro.params = r.cfg.runtime;
  ro.startup.pulse_until_armed = true;
  std::vector<TelemetryRow> rows;
  ro.observe = [&rows](const TelemetryRow& row) { rows.push_back(row); };
  (void)run_mission(be, mission, make_control_constants(r.cfg), ro);
  Reaction out;
  for (const TelemetryRow& row : rows) {
    const auto k = static_cast<std::int64_t>(std::llround(row.t / kDt));
    if (k < mission.tick_) {
      if (row.armed > 0.5) ++out.armed_ticks;
      continue;
    }
    if (out.latency < 0 && row.armed < 0.5) {
      out.latency = k - mission.tick_;
      out.reason = row.reason;
    } else if (out.latency >= 0 && (row.u_left != 0.0 || row.u_right != 0.0)) {
      out.driven_after = true;
    }
  }
  if (rows_out) *rows_out = std::move(rows);
  if (inject_tick) *inject_tick = mission.tick_;
  return out;
}

void expect_reaction(const Reaction& r, SafetyReason reason, std::int64_t max_ticks, const char* what) {
  EXPECT_GT(r.armed_ticks, 100) << what << ": never balanced before the fault";
  ASSERT_GE(r.latency, 0) << what << ": never disarmed";
  EXPECT_LE(r.latency, max_ticks) << what;
  EXPECT_EQ(r.reason, static_cast<double>(reason)) << what << ": reason " << r.reason;
  EXPECT_FALSE(r.driven_after) << what << ": motors driven after the disarm";
}

// The sensor timeout is safety.sensor_timeout_s = 0.05 s: 5 ticks, plus the
// tick in which the failure first shows.
TEST(PilDeviceFaults, ImuBusFailureDisarmsAsStale) {
  expect_reaction(run_with("bbblue-5x", false, [](PilDeviceFaults& f) { f.imu_bus_fails = true; }), SafetyReason::imu_stale, 6, "I2C");
}

TEST(PilDeviceFaults, MissingDataReadyEdgeDisarmsAsStale) {
  expect_reaction(run_with("bbblue-5x", false, [](PilDeviceFaults& f) { f.no_data_ready = true; }), SafetyReason::imu_stale, 6,
                  "data-ready");
}

// One encoder unreadable (its count file garbled) leaves pitch control: the
// same reaction as the simulator's stuck encoder, in the tick of the first
// failed read: hold (stop in place) balancing on the other encoder, never a
// disarm. Both unreadable: disarmed in that tick.
TEST(PilDeviceFaults, UnreadableEncoderHoldsBalancingOnTheOtherOnBothInterfaces) {
  for (const char* board : {"bbblue-5x", "bbblue-4x-ti"}) {
    std::vector<TelemetryRow> rows;
    std::int64_t at = -1;
    const Reaction r = run_with(board, false, [](PilDeviceFaults& f) { f.encoder_unreadable[1] = true; }, 4.0, &rows, &at);
    EXPECT_GT(r.armed_ticks, 100) << board << ": never balanced before the fault";
    EXPECT_LT(r.latency, 0) << board << ": disarmed (reason " << r.reason << ") by one encoder lost";
    std::int64_t hold_tick = -1;
    double worst_theta = 0.0;
    for (const TelemetryRow& row : rows) {
      const auto k = static_cast<std::int64_t>(std::llround(row.t / kDt));
      if (k < at) continue;
      if (hold_tick < 0 && row.mode == static_cast<double>(SafetyMode::fault_hold)) {
        hold_tick = k;
        EXPECT_EQ(row.reason, static_cast<double>(SafetyReason::encoder_right_stuck)) << board;
      }
      ASSERT_TRUE(std::isfinite(row.true_theta)) << board << ": no ground truth in the row";
      worst_theta = std::max(worst_theta, std::abs(row.true_theta));
    }
    ASSERT_GE(hold_tick, 0) << board << ": never held";
    // The world writes the garbled file for the tick after the injection's.
    EXPECT_LE(hold_tick - at, 2) << board;
    EXPECT_EQ(rows.back().mode, static_cast<double>(SafetyMode::fault_hold)) << board;
    EXPECT_LT(worst_theta, 0.2) << board << ": the body fell";
  }
}

TEST(PilDeviceFaults, BothEncodersUnreadableDisarm) {
  expect_reaction(run_with("bbblue-5x", false, [](PilDeviceFaults& f) { f.encoder_unreadable = {true, true}; }),
                  SafetyReason::encoders_lost, 2, "both encoders");
}

TEST(PilDeviceFaults, BatteryOutOfRangeDisarmsInTheSameTick) {
  // The ADC's read error gives NaN volts, which no plausible range holds.
  const Reaction r = run_with("bbblue-5x", false, [](PilDeviceFaults& f) { f.battery_out_of_range = true; });
  EXPECT_LE(r.latency, 1);
  EXPECT_TRUE(r.reason == static_cast<double>(SafetyReason::sensor_nonfinite) ||
              r.reason == static_cast<double>(SafetyReason::battery_implausible))
      << r.reason;
  EXPECT_FALSE(r.driven_after);
}

TEST(PilDeviceFaults, SlowMotorWritesDisarmAsDeadlineOverrun) {
  // Real time: each write takes 15 ms of a 10 ms period; after
  // runtime.max_consecutive_overruns (5) in a row the step disarms.
  expect_reaction(run_with("bbblue-5x", true, [](PilDeviceFaults& f) { f.write_delay_s = 0.015; }, 3.3), SafetyReason::deadline_overrun,
                  7, "overrun");
}

}  // namespace
}  // namespace bb
