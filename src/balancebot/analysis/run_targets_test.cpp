// The verdict on a run (analysis/run_targets.hpp) from hand-made summaries:
// each target on both sides of its limit, the reasons of every run (fell, not
// armed, not recovered, not completed), keys the summary lacks, values that
// are not numbers, and the scenario taken from the summary.
#include "balancebot/analysis/run_targets.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace bb {
namespace {

using Keys = std::vector<std::string>;

/// A square run that completed, stayed up and armed, within every target.
nlohmann::json good_square() {
  return {{"scenario", "square"},
          {"fell", false},
          {"safety", {{"armed_at_end", true}}},
          {"square", {{"completed", true}}},
          {"path", {{"rms_cross_track_m", 0.01}, {"max_cross_track_m", 0.03}}},
          {"end_error", {{"distance_m", 0.02}}}};
}

nlohmann::json good_step() {
  return {{"scenario", "step-position"},
          {"fell", false},
          {"safety", {{"armed_at_end", true}}},
          {"stepinfo", {{"settling_time_s", 1.8}, {"overshoot_pct", 3.7}, {"steady_state_error", -0.004}}}};
}

TEST(RunVerdict, EveryTargetMetPasses) {
  const RunVerdict v = run_verdict(good_square());
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.scenario, "square");
  EXPECT_TRUE(v.failed_targets().empty());
  Keys keys;
  for (const auto& c : v.checks) keys.emplace_back(c.target.key);
  EXPECT_EQ(keys, (Keys{"fell", "safety.armed_at_end", "square.completed", "path.max_cross_track_m", "end_error.distance_m"}));
  EXPECT_TRUE(run_verdict(good_step()).pass);
}

TEST(RunVerdict, ASquareOverTheCrossTrackTargetFailsThoughItCompleted) {
  nlohmann::json s = good_square();
  s["path"]["max_cross_track_m"] = 0.0501;
  const RunVerdict v = run_verdict(s);
  EXPECT_FALSE(v.pass);
  EXPECT_EQ(v.failed_targets(), Keys{"path.max_cross_track_m"});
  s["path"]["max_cross_track_m"] = 0.05;  // the limit itself is met
  EXPECT_TRUE(run_verdict(s).pass);
  s["end_error"]["distance_m"] = 0.07;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"end_error.distance_m"});
}

TEST(RunVerdict, AStepOverTheOvershootTargetFails) {
  nlohmann::json s = good_step();
  s["stepinfo"]["overshoot_pct"] = 25.0;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"stepinfo.overshoot_pct"});
  s["stepinfo"]["overshoot_pct"] = 20.0;
  EXPECT_TRUE(run_verdict(s).pass);
  // The steady-state error counts either way.
  s["stepinfo"]["steady_state_error"] = -0.011;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"stepinfo.steady_state_error"});
  s["stepinfo"]["steady_state_error"] = 0.01;
  EXPECT_TRUE(run_verdict(s).pass);
  // A step that never settled (null) misses the settling target.
  s["stepinfo"]["settling_time_s"] = nullptr;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"stepinfo.settling_time_s"});
  // NaN (run_scenario's value before it is written) is no number within a limit.
  s["stepinfo"]["settling_time_s"] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(run_verdict(s).pass);
}

TEST(RunVerdict, TheReasonsOfEveryRun) {
  nlohmann::json s = good_square();
  s["fell"] = true;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"fell"});
  s = good_square();
  s["safety"]["armed_at_end"] = false;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"safety.armed_at_end"});
  s = good_square();
  s["square"]["completed"] = false;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"square.completed"});
  // recovered and square.completed count wherever the summary has them.
  EXPECT_EQ(run_verdict({{"scenario", "balance"}, {"fell", false}, {"recovered", false}}).failed_targets(), Keys{"recovered"});
  EXPECT_EQ(run_verdict({{"fell", false}, {"square", {{"completed", false}}}}).failed_targets(), Keys{"square.completed"});
  // Several at once, in the order of the targets.
  s = good_square();
  s["fell"] = true;
  s["path"]["max_cross_track_m"] = 0.2;
  EXPECT_EQ(run_verdict(s).failed_targets(), (Keys{"fell", "path.max_cross_track_m"}));
}

TEST(RunVerdict, PhysicsThatBrokeDownFailsEveryScenario) {
  nlohmann::json s = {{"scenario", "push"}, {"fell", false}, {"recovered", true}, {"max_displacement_m", 0.1}};
  EXPECT_TRUE(run_verdict(s).pass);
  s["physics_diverged"] = true;
  EXPECT_EQ(run_verdict(s).failed_targets(), Keys{"physics_diverged"});
}

TEST(RunVerdict, ScenarioTargets) {
  const nlohmann::json balance = {{"scenario", "balance"}, {"fell", false}, {"max_displacement_m", 0.04}, {"max_abs_theta_rad", 0.051}};
  EXPECT_EQ(run_verdict(balance).failed_targets(), Keys{"max_abs_theta_rad"});
  const nlohmann::json push = {{"scenario", "push"}, {"fell", false}, {"recovered", true}, {"max_displacement_m", 0.6}};
  EXPECT_EQ(run_verdict(push).failed_targets(), Keys{"max_displacement_m"});
  // The same key, another scenario's limit: 0.6 m is no target of a tilt-recovery.
  nlohmann::json tilt = push;
  tilt["scenario"] = "tilt-recovery";
  EXPECT_TRUE(run_verdict(tilt).pass);
  const nlohmann::json heading = {{"scenario", "step-heading"}, {"fell", false}, {"stepinfo", {{"settling_time_s", 5.5}, {"overshoot_pct", 1.0}}}};
  EXPECT_EQ(run_verdict(heading).failed_targets(), Keys{"stepinfo.settling_time_s"});
  // A robot run names its mission.
  const nlohmann::json run = {{"mission", "waypoints"}, {"waypoints", {{"completed", true}}}, {"end_error", {{"distance_m", 0.06}}}};
  EXPECT_EQ(run_verdict(run).scenario, "waypoints");
  EXPECT_EQ(run_verdict(run).failed_targets(), Keys{"end_error.distance_m"});
  // Without a name in the summary, the caller's (the report's run label).
  EXPECT_EQ(run_verdict({{"fell", false}, {"max_abs_theta_rad", 0.2}}, "balance").failed_targets(), Keys{"max_abs_theta_rad"});
}

TEST(RunVerdict, KeysTheSummaryLacksAreNotChecked) {
  // A robot run without truth: no fell, no path; nothing to fail.
  const RunVerdict v = run_verdict({{"mission", "square"}, {"square", {{"completed", true}}}});
  EXPECT_TRUE(v.pass);
  ASSERT_EQ(v.checks.size(), 1u);
  EXPECT_EQ(v.checks[0].target.key, "square.completed");
  // A step whose response could not be measured (stepinfo null): its targets are not checked.
  EXPECT_TRUE(run_verdict({{"scenario", "step-position"}, {"fell", false}, {"stepinfo", nullptr}}).pass);
  // A boolean given as a number is no boolean.
  EXPECT_EQ(run_verdict({{"fell", 0}}).failed_targets(), Keys{"fell"});
}

TEST(RunVerdict, ASummaryThatIsNoObjectFails) {
  for (const nlohmann::json& s : {nlohmann::json(), nlohmann::json::array(), nlohmann::json("x")}) {
    const RunVerdict v = run_verdict(s);
    EXPECT_FALSE(v.pass);
    EXPECT_EQ(v.failed_targets(), Keys{"summary"});
  }
}

TEST(RunVerdict, AsJson) {
  nlohmann::json s = good_step();
  s["stepinfo"]["overshoot_pct"] = 31.5;
  const nlohmann::json j = run_verdict_json(run_verdict(s));
  EXPECT_EQ(j["scenario"], "step-position");
  EXPECT_EQ(j["pass"], false);
  EXPECT_EQ(j["failed_targets"], nlohmann::json({"stepinfo.overshoot_pct"}));
  ASSERT_EQ(j["checks"].size(), 5u);
  const nlohmann::json& o = j["checks"][3];
  EXPECT_EQ(o["key"], "stepinfo.overshoot_pct");
  EXPECT_EQ(o["label"], "overshoot");
  EXPECT_EQ(o["unit"], "%");
  EXPECT_EQ(o["target"], "≤ 20 %");
  EXPECT_EQ(o["value"], 31.5);
  EXPECT_EQ(o["pass"], false);
}

}  // namespace
}  // namespace bb
