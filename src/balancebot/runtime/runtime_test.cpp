// The tick loop against a small fake backend whose clock the test controls.
#include "balancebot/runtime/runtime.hpp"

#include "balancebot/hal/scripted_backend.hpp"
#include "balancebot/runtime/replay.hpp"
#include "balancebot/runtime/telemetry_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace bb {
namespace {

/// Upright at rest; each write() advances the clock by `write_cost_s` (a slow tick).
class FakeBackend final : public Backend {
 public:
  explicit FakeBackend(double dt) : dt_(dt) {}
  SensorSample read() override {
    if (throw_at_ >= 0 && k_ == throw_at_) throw BackendError("device gone");
    now_ = static_cast<double>(k_) * dt_;
    sample_t_ = now_;
    SensorSample s;
    s.t_s = now_;
    now_ += read_cost_s;
    s.accel_mps2 = {0.0, 0.0, 9.81};
    s.battery_v = 12.0;
    s.gyro_radps = {1e-4 * static_cast<double>(k_ % 3), 0.0, 0.0};  // never bit-identical twice in a row
    ++k_;
    return s;
  }
  void write(const ActuatorCommand& c) override {
    last = c;
    ++writes;
    now_ += write_cost_s;
  }
  void halt() noexcept override { ++halts; }
  [[nodiscard]] double now_s() const override { return now_; }
  [[nodiscard]] double sample_time_s() const override { return sample_t_; }
  [[nodiscard]] std::optional<GroundTruth> truth() const override {
    if (!with_truth) return std::nullopt;
    GroundTruth g;
    g.fallen = fallen_from >= 0 && k_ - 1 >= fallen_from;
    g.diverged = diverged_from >= 0 && k_ - 1 >= diverged_from;
    return g;
  }

  double write_cost_s = 0.0;
  double read_cost_s = 0.0;  ///< the devices' read after the sample was taken (I2C, encoders, ADC)
  int throw_at_ = -1;
  bool with_truth = false;
  long fallen_from = -1;
  long diverged_from = -1;
  ActuatorCommand last;
  int writes = 0;
  int halts = 0;

 private:
  double dt_;
  long k_ = 0;
  double now_ = 0.0;
  double sample_t_ = 0.0;
};

RuntimeOptions options(double duration_s, std::vector<TelemetryRow>* rows = nullptr) {
  RuntimeOptions o;
  o.dt_s = 0.01;
  o.duration_s = duration_s;
  if (rows) o.observe = [rows](const TelemetryRow& r) { rows->push_back(r); };
  o.startup.arm_at_s = 1.2;  // after the 1 s gyro-bias calibration of the seed configuration
  return o;
}

/// A hold where the robot is, by the seed controller, on `b`.
RunResult run_hold(Backend& b, const RuntimeOptions& o) {
  HoldMission m;
  return run_mission(b, m, make_control_constants(ControllerConfig{}), o);
}

TEST(Runtime, RunsOneTickPerPeriodUpToAndIncludingTheDuration) {
  FakeBackend b(0.01);
  std::vector<TelemetryRow> rows;
  const RunResult r = run_hold(b, options(2.0, &rows));
  // t = 0, 0.01, ..., 2.00: 201 ticks, each one write and one row.
  EXPECT_EQ(r.ticks, 201);
  EXPECT_EQ(b.writes, 201);
  ASSERT_EQ(rows.size(), 201u);
  EXPECT_DOUBLE_EQ(r.end_time_s, 2.0);
  EXPECT_EQ(b.halts, 1);  // halted on the way out
  // Armed at 1.2 s by the start-up plan: disarmed before, soft start or armed after.
  EXPECT_EQ(rows[119].armed, 0.0);
  EXPECT_EQ(rows[121].armed, 1.0);
  EXPECT_TRUE(b.last.motors_enabled);
}

// 1e17 s is 1e19 periods: the cast to the tick counter wrapped and the run
// had no tick, reported as a success.
TEST(Runtime, ATruthThatDivergedEndsTheRunThereAndSaysSo) {
  FakeBackend b(0.01);
  b.with_truth = true;
  b.diverged_from = 50;
  const RunResult r = run_hold(b, options(2.0));
  EXPECT_TRUE(r.diverged);
  EXPECT_EQ(r.ticks, 51);
  EXPECT_EQ(b.halts, 1);
}

TEST(Runtime, ADurationPastTheTickCounterIsRefused) {
  FakeBackend b(0.01);
  try {
    (void)run_hold(b, options(1e17));
    FAIL() << "a run of 1e19 ticks started";
  } catch (const std::out_of_range& e) {
    EXPECT_NE(std::string(e.what()).find("run duration"), std::string::npos) << e.what();
  }
  EXPECT_EQ(b.writes, 0);
}

/// A 0.5 s hold on a backend whose read and write take `read_cost_s` and
/// `write_cost_s`; the telemetry rows in `rows`. `overrun_check_off`: overruns
/// are counted, never a fault.
RunResult run_costed(double read_cost_s, double write_cost_s, std::vector<TelemetryRow>& rows,
                     bool overrun_check_off = false) {
  FakeBackend b(0.01);
  b.read_cost_s = read_cost_s;
  b.write_cost_s = write_cost_s;
  rows.clear();
  RuntimeOptions o = options(0.5, &rows);
  if (overrun_check_off) o.params.max_consecutive_overruns = 0;
  return run_hold(b, o);
}

/// Within the period: no overrun, and tick 10 starts at 0.10 s and lasts `tick_s`.
void expect_timed_within_the_period(double read_cost_s, double write_cost_s, double tick_s) {
  std::vector<TelemetryRow> rows;
  const RunResult r = run_costed(read_cost_s, write_cost_s, rows);
  EXPECT_EQ(r.overruns, 0);
  EXPECT_NEAR(rows[10].tick_start, 0.10, 1e-12);
  EXPECT_NEAR(rows[10].tick_duration, tick_s, 1e-12);
  EXPECT_NEAR(r.max_tick_duration_s, tick_s, 1e-12);
}

TEST(Runtime, TickTimingIsMeasuredOnTheBackendClockAndOverrunsCounted) {
  expect_timed_within_the_period(0.0, 0.004, 0.004);
  std::vector<TelemetryRow> rows;
  const RunResult r = run_costed(0.0, 0.015, rows, true);  // every tick overruns
  EXPECT_EQ(r.overruns, r.ticks);
  EXPECT_EQ(rows.back().overruns, static_cast<double>(r.ticks));
}

TEST(Runtime, TickDurationIncludesTheSensorRead) {
  // The tick starts when the sample is taken, not when read() returns: a slow
  // I2C read is part of the tick, and of its overruns.
  expect_timed_within_the_period(0.003, 0.004, 0.007);
  std::vector<TelemetryRow> rows;
  // With the write, every tick overruns; the write alone would not.
  const RunResult r = run_costed(0.008, 0.004, rows, true);
  EXPECT_EQ(r.overruns, r.ticks);
}

/// Counts beats and rests, and what the backend had seen at the rest.
class CountingHeartbeat final : public LoopHeartbeat {
 public:
  explicit CountingHeartbeat(const FakeBackend& b) : b_(b) {}
  void beat() noexcept override {
    ++beats;
    writes_at_beat = b_.writes;
  }
  void rest() noexcept override {
    ++rests;
    halts_at_rest = b_.halts;
  }
  int beats = 0, rests = 0, writes_at_beat = -1, halts_at_rest = -1;

 private:
  const FakeBackend& b_;
};

TEST(Runtime, HeartbeatBeatsAfterEachWriteAndRestsOnceTheBackendIsHalted) {
  FakeBackend b(0.01);
  CountingHeartbeat hb(b);
  RuntimeOptions o = options(0.5);
  o.heartbeat = &hb;
  const RunResult r = run_hold(b, o);
  EXPECT_EQ(hb.beats, r.ticks);
  EXPECT_EQ(hb.writes_at_beat, b.writes) << "the last beat follows the last write";
  EXPECT_EQ(hb.rests, 1);
  EXPECT_EQ(hb.halts_at_rest, 1) << "rested after the halt";
  EXPECT_EQ(b.halts, 1);

  // A failing backend: halted and rested all the same.
  FakeBackend bad(0.01);
  bad.throw_at_ = 5;
  CountingHeartbeat hb2(bad);
  o.heartbeat = &hb2;
  EXPECT_THROW(run_hold(bad, o), BackendError);
  EXPECT_EQ(hb2.beats, 5);
  EXPECT_EQ(hb2.rests, 1);
  EXPECT_EQ(hb2.halts_at_rest, 1);
}

TEST(Runtime, ConsecutiveOverrunsDisarmAtTheLimitNotBefore) {
  // Armed and balancing, then every tick overruns: with a limit of N the
  // controller is told at the tick after the N-th consecutive overrun, and
  // disarms in that tick (reason deadline_overrun).
  for (int limit : {1, 5, 12}) {
    const ControlConstants c = make_control_constants(ControllerConfig{});
    FakeBackend b(0.01);
    std::vector<TelemetryRow> rows;
    RuntimeOptions o = options(3.0, &rows);
    o.params.max_consecutive_overruns = limit;
    // Slow from 2.0 s on (k = 200): ticks 200 .. 200 + limit - 1 overrun, tick 200 + limit disarms.
    class SlowFrom final : public Mission {
     public:
      SlowFrom(FakeBackend& be) : be_(be) {}
      MissionOutput update(const MissionInput& in) override {
        if (in.tick == 200) be_.write_cost_s = 0.02;
        return {};
      }

     private:
      FakeBackend& be_;
    } slow_from(b);
    const RunResult r = run_mission(b, slow_from, c, o);
    ASSERT_GE(rows.size(), static_cast<std::size_t>(200 + limit + 1));
    EXPECT_EQ(rows[static_cast<std::size_t>(200 + limit - 1)].armed, 1.0) << "limit " << limit;
    EXPECT_EQ(rows[static_cast<std::size_t>(200 + limit)].armed, 0.0) << "limit " << limit;
    EXPECT_EQ(rows[static_cast<std::size_t>(200 + limit)].reason, static_cast<double>(SafetyReason::deadline_overrun));
    EXPECT_EQ(rows[static_cast<std::size_t>(200 + limit)].u_left, 0.0);
    EXPECT_EQ(r.final_state.safety.reason, SafetyReason::deadline_overrun);
  }
}

TEST(Runtime, HaltsWhenTheBackendFailsAndPassesTheErrorOn) {
  FakeBackend b(0.01);
  b.throw_at_ = 50;
  EXPECT_THROW(run_hold(b, options(2.0)), BackendError);
  EXPECT_EQ(b.halts, 1);
  EXPECT_EQ(b.writes, 50);
}

TEST(Runtime, StopsOneTickAfterTheTruthSaysFallen) {
  FakeBackend b(0.01);
  b.with_truth = true;
  b.fallen_from = 30;
  RunResult r = run_hold(b, options(2.0));
  EXPECT_EQ(r.ticks, 31);  // ticks 0..30: the one that saw it fallen is the last
  EXPECT_TRUE(r.fell);
  RuntimeOptions keep = options(1.0);
  keep.stop_on_fall = false;
  FakeBackend b2(0.01);
  b2.with_truth = true;
  b2.fallen_from = 30;
  r = run_hold(b2, keep);
  EXPECT_EQ(r.ticks, 101);
}

TEST(Runtime, ANonFiniteOpenLoopCommandTurnsTheMotorsOff) {
  const ControlConstants c = make_control_constants(ControllerConfig{});
  FakeBackend b(0.01);
  OpenLoopMission m(ActuatorCommand{std::nan(""), 0.2, true});
  std::vector<TelemetryRow> rows;
  run_mission(b, m, c, options(0.1, &rows));
  EXPECT_FALSE(b.last.motors_enabled);
  EXPECT_EQ(b.last.duty_left, 0.0);
  EXPECT_EQ(rows.back().u_right, 0.0);
  EXPECT_TRUE(std::isnan(rows.back().theta));  // no controller ran
}

TEST(Runtime, ArmRequestsFromOutsideTheLoopArmAndDisarm) {
  const ControlConstants c = make_control_constants(ControllerConfig{});
  FakeBackend b(0.01);
  ArmRequests req;
  class Requests final : public Mission {
   public:
    explicit Requests(ArmRequests& r) : r_(r) {}
    MissionOutput update(const MissionInput& in) override {
      if (in.tick == 150) r_.request_arm();
      if (in.tick == 250) r_.request_disarm();
      return {};
    }

   private:
    ArmRequests& r_;
  } m(req);
  std::vector<TelemetryRow> rows;
  RuntimeOptions o = options(3.0, &rows);
  o.startup.arm_at_s = std::numeric_limits<double>::infinity();
  o.requests = &req;
  run_mission(b, m, c, o);
  EXPECT_EQ(rows[149].armed, 0.0);
  EXPECT_EQ(rows[150].armed, 1.0);
  EXPECT_EQ(rows[249].armed, 1.0);
  EXPECT_EQ(rows[250].armed, 0.0);
  EXPECT_EQ(rows[250].reason, static_cast<double>(SafetyReason::disarm_command));
}

TEST(ScriptedBackend, PlaysTheSamplesInOrderAndCapturesCommands) {
  std::vector<SensorSample> s(3);
  for (int i = 0; i < 3; ++i) s[static_cast<std::size_t>(i)].t_s = 0.01 * i;
  ScriptedBackend b(s);
  EXPECT_EQ(b.read().t_s, 0.0);
  b.write({0.1, -0.1, true});
  EXPECT_EQ(b.read().t_s, 0.01);
  EXPECT_EQ(b.now_s(), 0.01);
  EXPECT_EQ(b.read().t_s, 0.02);
  EXPECT_THROW(b.read(), BackendError);
  ASSERT_EQ(b.commands().size(), 1u);
  EXPECT_EQ(b.commands()[0].duty_right, -0.1);
  b.halt();
  b.halt();
  EXPECT_EQ(b.halts(), 2);
}

TEST(Replay, SamplesNeedTheSensorColumns) {
  std::vector<TelemetryRow> rows(2);
  for (auto& r : rows) {
    r.t = 0.0;
    r.enc_left = 1;
    r.enc_right = 2;
    r.gyro_x = r.gyro_y = r.gyro_z = 0.0;
    r.accel_x = r.accel_y = 0.0;
    r.accel_z = 9.81;
    r.battery_v = 12.0;
    r.rc_valid = 1.0;
    r.rc_throttle = 0.5;
  }
  const std::vector<SensorSample> s = samples_from_telemetry(rows);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].enc_right, 2);
  EXPECT_TRUE(s[1].rc_valid);
  EXPECT_EQ(s[1].rc[kRcThrottle], 0.5);
  rows[1].enc_left = TelemetryRow::kNaN;
  try {
    samples_from_telemetry(rows);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 2: column enc_left"), std::string::npos) << e.what();
  }
}

TEST(Replay, EncoderValidityComesBackFromItsColumn) {
  // A robot log records which encoders were read (enc_valid, bit 0 left, bit 1
  // right): a replay reproduces a read error; logs without the column read both valid.
  std::vector<TelemetryRow> rows(4);
  for (auto& r : rows) {
    r.t = 0.0;
    r.enc_left = r.enc_right = 0;
    r.gyro_x = r.gyro_y = r.gyro_z = 0.0;
    r.accel_x = r.accel_y = 0.0;
    r.accel_z = 9.81;
    r.battery_v = 12.0;
  }
  rows[1].enc_valid = 3.0;
  rows[2].enc_valid = 2.0;
  rows[3].enc_valid = 0.0;
  const std::vector<SensorSample> s = samples_from_telemetry(rows);
  EXPECT_EQ(s[0].enc_valid, (std::array<bool, 2>{true, true}));
  EXPECT_EQ(s[1].enc_valid, (std::array<bool, 2>{true, true}));
  EXPECT_EQ(s[2].enc_valid, (std::array<bool, 2>{false, true}));
  EXPECT_EQ(s[3].enc_valid, (std::array<bool, 2>{false, false}));
  // The logged value round-trips through the telemetry row of a sample.
  SensorSample in;
  in.enc_valid = {true, false};
  TelemetryRow row;
  map_sample(in, row);
  EXPECT_EQ(row.enc_valid, 1.0);
  rows[2].enc_valid = 4.0;
  try {
    samples_from_telemetry(rows);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("row 3: column enc_valid"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bb

namespace bb {
namespace {

TEST(TickTime, IsTheTickIndexOverTheRateExactly) {
  EXPECT_EQ(tick_time(0, 0.01), 0.0);
  EXPECT_EQ(tick_time(999, 0.01), 9.99);  // accumulating 0.01 gives 9.989999999999831
  EXPECT_EQ(tick_time(3, 0.1), 0.3);      // 3 x 0.1 is 0.30000000000000004
  EXPECT_NE(3 * 0.1, 0.3);
  EXPECT_EQ(tick_time(12345, 0.005), 61.725);
  // A period that is not 1/rate for a whole rate: k dt.
  EXPECT_EQ(tick_time(7, 0.003), 7 * 0.003);
}

}  // namespace
}  // namespace bb
