// A recorded run replayed through the runtime on the scripted backend, with
// the same mission, reproduces the actuator commands of the recording bit
// for bit: the runtime holds no state a backend could hide.
#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/hal/scripted_backend.hpp"
#include "balancebot/planning/rtr.hpp"
#include "balancebot/runtime/replay.hpp"
#include "balancebot/runtime/runtime.hpp"
#include "balancebot/scenarios/balance_scenarios.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace bb {
namespace {

std::string replay_temp_dir(const char* name) {
  const auto d = std::filesystem::path(test_temp_dir()) / (std::string("bb_replay_") + name);
  std::filesystem::remove_all(d);
  return d.string();
}

/// Replays `dir`/telemetry.csv with `mission` and compares the commands with the logged duties.
void expect_replay_reproduces(const std::string& dir, Mission& mission, const StartupPlan& startup, const Config& cfg) {
  const TelemetryLog log = read_telemetry_csv(dir + "/telemetry.csv");
  ASSERT_FALSE(log.stopped_early) << log.problem;
  ScriptedBackend backend(samples_from_telemetry(log.rows));
  RuntimeOptions ro;
  ro.dt_s = cfg.control.dt_s;
  ro.duration_s = 1e9;  // until the mission is done or the samples end
  ro.startup = startup;
  ro.params = cfg.runtime;
  try {
    run_mission(backend, mission, make_control_constants(cfg), ro);
  } catch (const BackendError&) {
    // the recording ended: every tick was replayed
  }
  ASSERT_EQ(backend.commands().size(), log.rows.size());
  std::size_t enabled = 0;
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    const ActuatorCommand& c = backend.commands()[k];
    const double ul = c.motors_enabled ? c.duty_left : 0.0;
    const double ur = c.motors_enabled ? c.duty_right : 0.0;
    ASSERT_EQ(ul, log.rows[k].u_left) << "tick " << k;
    ASSERT_EQ(ur, log.rows[k].u_right) << "tick " << k;
    enabled += c.motors_enabled ? 1 : 0;
  }
  EXPECT_GT(enabled, log.rows.size() / 2);  // the recording did drive the motors
  EXPECT_EQ(backend.halts(), 1);
}

TEST(Replay, ABalanceRunReplaysToTheSameCommands) {
  for (const char* controller : {"pid", "lqr"}) {
    ScenarioOptions o;
    o.scenario = "balance";
    o.controller = std::string(controller) == "pid" ? ControllerKind::pid : ControllerKind::lqr;
    o.duration_s = 8.0;
    o.seed = 11;
    o.out_dir = replay_temp_dir(controller);
    (void)run_scenario(o);
    Config cfg = load_config("");
    cfg.control.controller = *o.controller;
    HoldMission mission;
    StartupPlan plan;
    plan.arm_at_s = balance_timeline(cfg).arm_s;
    expect_replay_reproduces(o.out_dir, mission, plan, cfg);
    std::filesystem::remove_all(o.out_dir);
  }
}

TEST(Replay, ASquareRunReplaysToTheSameCommands) {
  ScenarioOptions o;
  o.scenario = "square";
  o.controller = ControllerKind::lqr;
  o.seed = 5;
  o.out_dir = replay_temp_dir("square");
  const nlohmann::json s = run_scenario(o);
  ASSERT_TRUE(s["square"]["completed"].get<bool>());
  Config cfg = load_config("");
  cfg.control.controller = ControllerKind::lqr;
  WaypointMission mission(cfg.planning, square_waypoints(1.0, 1, true));
  StartupPlan plan;
  plan.pulse_until_armed = true;
  expect_replay_reproduces(o.out_dir, mission, plan, cfg);
  EXPECT_TRUE(mission.completed());
  std::filesystem::remove_all(o.out_dir);
}

TEST(Replay, ADifferentMissionGivesDifferentCommands) {
  // The check above can fail: replaying the balance run with a position step
  // in place of the hold changes the commands after the step.
  ScenarioOptions o;
  o.scenario = "balance";
  o.duration_s = 6.0;
  o.out_dir = replay_temp_dir("other");
  (void)run_scenario(o);
  const Config cfg = load_config("");
  const TelemetryLog log = read_telemetry_csv(o.out_dir + "/telemetry.csv");
  ScriptedBackend backend(samples_from_telemetry(log.rows));
  StepMission mission(StepKind::position, 0.3, 4.0);
  RuntimeOptions ro;
  ro.dt_s = cfg.control.dt_s;
  ro.duration_s = 1e9;
  ro.startup.arm_at_s = balance_timeline(cfg).arm_s;
  EXPECT_THROW(run_mission(backend, mission, make_control_constants(cfg), ro), BackendError);
  std::size_t differ = 0;
  for (std::size_t k = 0; k < log.rows.size(); ++k) differ += backend.commands()[k].duty_left != log.rows[k].u_left ? 1 : 0;
  EXPECT_GT(differ, 100u);
  std::filesystem::remove_all(o.out_dir);
}

}  // namespace
}  // namespace bb
