// The tick loop with a ground station's LiveControl (runtime/live_control.hpp)
// on the simulated robot: constants swapped between two ticks, driving with a
// deadman, the mission waiting for start. The station's actions are made from
// the telemetry sink, which runs on the loop thread after each tick, so every
// action lands at a known tick.
#include "balancebot/runtime/live_control.hpp"
#include "balancebot/scenarios/balance_scenarios.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>

namespace bb {
namespace {

struct ActionSink final : TelemetrySink {
  std::function<void(std::int64_t, const TelemetryRow&)> action;
  std::vector<TelemetryRow> rows;
  void write(const TelemetryRow& r) override {
    rows.push_back(r);
    if (action) action(static_cast<std::int64_t>(rows.size()) - 1, r);
  }
  void flush() override {}
  void close() override {}
};

std::vector<TelemetryRow> run_live(const std::string& scenario, double duration, LiveControl* live, ArmRequests* req,
                              std::function<void(std::int64_t, const TelemetryRow&)> action, ScenarioOutcome* out = nullptr,
                              std::vector<std::string> sets = {}) {
  ScenarioOptions o;
  o.scenario = scenario;
  o.sets = std::move(sets);
  o.duration_s = duration;
  ScenarioContext ctx = make_context(o);
  ActionSink sink;
  sink.action = std::move(action);
  ctx.sink = &sink;
  ctx.live = live;
  ctx.requests = req;
  ScenarioOutcome r = find_scenario(scenario)->run(ctx);
  if (out) *out = r;
  return sink.rows;
}

std::unique_ptr<TunedController> tuned(const std::vector<std::string>& sets) {
  auto t = std::make_unique<TunedController>();
  t->constants = make_control_constants(load_config("", sets));
  t->prototype = make_control_state(t->constants);
  return t;
}

TEST(LiveRuntime, GainSwapTakesEffectOnTheNextTickAndIsCounted) {
  const std::vector<std::string> pid = {"control.controller=pid"};  // D1's gain is swapped: the cascade balances
  const auto base = run_live("balance", 4.0, nullptr, nullptr, {}, nullptr, pid);
  LiveControl live;
  const auto t = tuned({"control.controller=pid", "control.pid.theta.kp=6"});
  const std::int64_t at = 300;  // balancing, released
  ScenarioOutcome out;
  const auto rows = run_live("balance", 4.0, &live, nullptr, [&](std::int64_t k, const TelemetryRow&) {
    if (k == at) {
      EXPECT_TRUE(live.offer_constants(t.get()));
      EXPECT_FALSE(live.offer_constants(t.get()));  // one offer at a time
    }
  }, &out, pid);
  ASSERT_EQ(rows.size(), base.size());
  for (std::size_t k = 0; k <= static_cast<std::size_t>(at); ++k) {
    ASSERT_EQ(rows[k].u_balance, base[k].u_balance) << "tick " << k;
    EXPECT_EQ(rows[k].tune, 0.0);
  }
  EXPECT_EQ(rows[at + 1].tune, 1.0);
  EXPECT_NE(rows[at + 1].u_balance, base[at + 1].u_balance);  // the new gain acts at once
  EXPECT_FALSE(live.offer_pending());
  EXPECT_EQ(live.switches(), 1u);
  EXPECT_EQ(out.run.final_state.d1.gains().kp, 6.0);
  // The integrator was carried over: no jump in the command at the swap
  // beyond what the proportional change explains.
  const double dkp = 6.0 - 3.0;
  const double e = rows[at + 1].ref_theta - rows[at + 1].theta;
  const double expect_jump = std::abs(dkp * e) + 0.05;
  EXPECT_LT(std::abs(rows[at + 1].u_balance - rows[at].u_balance), expect_jump + 0.05);
  EXPECT_FALSE(out.run.fell);
  EXPECT_TRUE(std::isnan(base[at + 1].tune));  // without a station the column is empty
}

TEST(LiveRuntime, LqrSwitchKeepsBalancing) {
  LiveControl live;
  const auto t = tuned({"control.controller=lqr"});
  ScenarioOutcome out;
  const auto rows = run_live("balance", 6.0, &live, nullptr, [&](std::int64_t k, const TelemetryRow&) {
    if (k == 300) live.offer_constants(t.get());
  }, &out);
  EXPECT_FALSE(out.run.fell);
  EXPECT_EQ(rows.back().mode, 2.0);  // still armed
  EXPECT_LT(std::abs(rows.back().theta), 0.05);
}

TEST(LiveRuntime, DrivingMovesTheRobotAndTheDeadmanHolds) {
  LiveControl live(0.5);
  const std::int64_t from = 300, until = 500;  // drive commands after these ticks
  const auto rows = run_live("balance", 14.0, &live, nullptr, [&](std::int64_t k, const TelemetryRow&) {
    if (k >= from && k <= until) live.drive(1.0, 0.0);
  });
  // The command after tick k is read at tick k + 1.
  EXPECT_EQ(rows[from].ref_v, 0.0);
  EXPECT_GT(rows[from + 2].ref_v, 0.0);
  EXPECT_GT(rows[until].ref_v, 0.4);
  // Last command read at tick until + 1; it drives for 0.5 s = 50 ticks.
  EXPECT_GT(rows[until + 50].ref_v, 0.4);
  EXPECT_GT(rows[until + 51].true_x - rows[from].true_x, 0.5);  // it drove forward
  // The last command moved the robot: silence is a lost link, and the reaction
  // is the radio's: a controlled stop at safety.stop_decel_mps2 (0.5 m/s^2:
  // from 0.5 m/s in 1 s = 100 ticks, over v^2 / 2a = 0.25 m), then holding.
  EXPECT_LT(rows[until + 51].ref_v, rows[until + 50].ref_v);
  EXPECT_GT(rows[until + 51].ref_v, 0.4);
  EXPECT_EQ(rows[until + 51 + 102].ref_v, 0.0);
  EXPECT_NEAR(rows.back().true_x - rows[until + 51].true_x, 0.25, 0.1);
  EXPECT_LT(std::abs(rows.back().true_x - rows[rows.size() - 101].true_x), 0.03);  // at rest in the last second
  // rc_hold from the tick the deadman ran out, rc_timeout after safety.rc_timeout_s.
  EXPECT_EQ(rows[until + 50].mode, 2.0);
  EXPECT_EQ(rows[until + 51].mode, 3.0);
  EXPECT_EQ(rows[until + 51].reason, 10.0);  // rc_link_lost
  EXPECT_EQ(rows.back().mode, 3.0);
  EXPECT_EQ(rows.back().reason, 11.0);       // rc_timeout: still holding, balancing
}

TEST(LiveRuntime, ReleasingTheKeysEndsTheDriveWithoutALinkLoss) {
  LiveControl live(0.5);
  const std::int64_t from = 300, until = 400, again = 800;
  const auto rows = run_live("balance", 10.0, &live, nullptr, [&](std::int64_t k, const TelemetryRow&) {
    if (k >= from && k < until) live.drive(0.5, 0.0);
    if (k == until) live.drive(0.0, 0.0);  // the page's one zero command on release
  });
  for (std::size_t k = static_cast<std::size_t>(from); k < rows.size(); ++k) ASSERT_EQ(rows[k].mode, 2.0) << "tick " << k;
  // Silent mid-drive, then a new command: the link is back.
  LiveControl live2(0.5);
  const auto rows2 = run_live("balance", 10.0, &live2, nullptr, [&](std::int64_t k, const TelemetryRow&) {
    if (k >= from && k < until) live2.drive(0.5, 0.0);
    if (k == again) live2.drive(0.0, 0.0);
  });
  EXPECT_EQ(rows2[again].mode, 3.0);
  EXPECT_EQ(rows2[again + 1].mode, 2.0);
  EXPECT_EQ(rows2[again + 1].reason, 12.0);  // rc_link_restored
  EXPECT_EQ(rows2.back().mode, 2.0);
}

TEST(LiveRuntime, MissionWaitsForStartAndStopHolds) {
  LiveControl live;
  const std::int64_t start = 400;
  ScenarioOutcome out;
  const auto rows = run_live("square", 30.0, &live, nullptr, [&](std::int64_t k, const TelemetryRow&) {
    if (k == start) live.request_mission_start();
  }, &out);
  for (std::size_t k = 0; k <= static_cast<std::size_t>(start); ++k) ASSERT_TRUE(std::isnan(rows[k].ref_x)) << "tick " << k;
  EXPECT_TRUE(live.mission_running());
  // After Start the waypoint mission runs its own phases (settle 1 s), then the path.
  std::size_t first = 0;
  for (std::size_t k = start; k < rows.size() && first == 0; ++k)
    if (!std::isnan(rows[k].ref_x)) first = k;
  EXPECT_GT(first, static_cast<std::size_t>(start));
  EXPECT_LT(first, static_cast<std::size_t>(start) + 300);
  // It went along the first side.
  double max_x = 0.0;
  for (const auto& r : rows) max_x = std::max(max_x, r.true_x);
  EXPECT_GT(max_x, 0.8);
}

TEST(LiveRuntime, RetuneKeepsIntegratorsAndHistories) {
  const ControlConstants a = make_control_constants(load_config(""));
  ControlState s = make_control_state(a);
  for (int i = 0; i < 20; ++i) {
    s.d1.march(0.1);
    s.est.theta_dot_lp.march(1.0);
  }
  const double integral = s.d1.integral();
  const double lp = s.est.theta_dot_lp.last_output();
  const auto t = tuned({"control.pid.theta.ki=30", "estimation.theta_dot_cutoff_hz=2"});
  retune_control_state(t->prototype, s);
  EXPECT_EQ(s.d1.integral(), integral);
  EXPECT_EQ(s.d1.gains().ki, 30.0);
  EXPECT_EQ(s.est.theta_dot_lp.last_output(), lp);
  // The new cut-off: the low-pass now moves more slowly toward its input.
  ControlState fresh = make_control_state(a);
  fresh.est.theta_dot_lp = s.est.theta_dot_lp;
  const double slow = s.est.theta_dot_lp.march(0.0);
  ControlState old = make_control_state(a);
  for (int i = 0; i < 20; ++i) old.est.theta_dot_lp.march(1.0);
  const double fast = old.est.theta_dot_lp.march(0.0);
  EXPECT_GT(slow, fast);
}

}  // namespace
}  // namespace bb
