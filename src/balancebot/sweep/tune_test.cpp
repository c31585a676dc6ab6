// Robust tuning (sweep/tune.hpp): the ordering of candidates, the --set texts
// and YAML it writes, and a small search that must not end worse than it began.
#include "balancebot/sweep/tune.hpp"

#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

TuneEval eval(bool feasible, std::int64_t ok, double worst) {
  TuneEval e;
  e.feasible = feasible;
  e.runs = 9;
  e.succeeded = ok;
  e.worst_metric = worst;
  return e;
}

TEST(Tune, CandidatesRankByFeasibilityThenSuccessesThenWorstMetric) {
  EXPECT_TRUE(tune_better(eval(true, 1, 9.0), eval(false, 9, 0.1)));  // the nominal bounds first
  EXPECT_TRUE(tune_better(eval(true, 9, 0.5), eval(true, 8, 0.1)));   // then how many runs succeed
  EXPECT_TRUE(tune_better(eval(true, 9, 0.1), eval(true, 9, 0.5)));   // then the worst case
  EXPECT_FALSE(tune_better(eval(true, 9, 0.5), eval(true, 9, 0.5)));  // strictly
  EXPECT_TRUE(tune_better(eval(true, 0, std::nan("")), eval(true, 0, std::nan(""))) == false);
  TuneEval rejected = eval(true, 9, 0.0);
  rejected.error = "the LQR design failed";
  EXPECT_FALSE(tune_better(rejected, eval(false, 0, 1.0)));
  EXPECT_TRUE(tune_better(eval(false, 0, 1.0), rejected));
}

TEST(Tune, LqrSpaceComesFromTheConfigurationAndRoundTripsThroughSetsAndYaml) {
  ScenarioOptions base;
  base.scenario = "balance";
  base.sets = {"control.lqr.r=250"};
  const std::vector<TuneParam> space = tune_space(ControllerKind::lqr, base);
  ASSERT_EQ(space.size(), 6u);
  const Config seed;
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(space[static_cast<std::size_t>(i)].value, seed.control.lqr.q(i, i));
  EXPECT_EQ(space[4].key, "control.lqr.r");
  EXPECT_DOUBLE_EQ(space[4].value, 250.0);
  EXPECT_EQ(space[5].key, "estimation.phi_dot_cutoff_hz");

  const std::vector<double> v = {1.5, 0.25, 3000.0, 0.125, 40.0, 7.5};
  const std::vector<std::string> sets = tune_sets(space, v);
  ASSERT_EQ(sets.size(), 3u);
  EXPECT_EQ(sets[0], "control.lqr.q=[1.5, 0.25, 3000, 0.125]");
  EXPECT_EQ(sets[1], "control.lqr.r=40");
  // The --set texts load as a configuration with exactly these values.
  const Config c = load_config("", sets);
  EXPECT_DOUBLE_EQ(c.control.lqr.q(2, 2), 3000.0);
  EXPECT_DOUBLE_EQ(c.control.lqr.q(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(c.control.lqr.r, 40.0);
  EXPECT_DOUBLE_EQ(c.estimation.phi_dot_cutoff_hz, 7.5);
  // So does the YAML, merged over the seed robot.
  const std::string yaml = tuned_yaml(space, v);
  EXPECT_NE(yaml.find("q: [1.5, 0.25, 3000, 0.125]"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("phi_dot_cutoff_hz: 7.5"), std::string::npos) << yaml;
}

TEST(Tune, PidSpaceNamesTheCascadeGainsAndRejectsAZeroStart) {
  ScenarioOptions base;
  base.scenario = "balance";
  const std::vector<TuneParam> space = tune_space(ControllerKind::pid, base);
  ASSERT_EQ(space.size(), 7u);
  EXPECT_EQ(space[0].key, "control.pid.theta.kp");
  EXPECT_DOUBLE_EQ(space[0].value, Config{}.control.pid.theta.kp);
  const std::string yaml = tuned_yaml(space, {1, 2, 3, 0.04, 5, 6, 7});
  EXPECT_NE(yaml.find("    theta:\n      kp: 1\n      ki: 2\n      kd: 3\n      tf_s: 0.04\n"), std::string::npos) << yaml;
  base.sets = {"control.pid.phi.ki=0"};
  EXPECT_THROW((void)tune_space(ControllerKind::pid, base), SweepError);
}

TEST(Tune, ASmallSearchIsDeterministicAndNeverEndsWorseThanItBegan) {
  TuneSpec spec;
  spec.controller = ControllerKind::lqr;
  spec.base.scenario = "balance";
  spec.base.duration_s = 2.0;
  spec.mismatch = {parse_sweep_param("robot.com_height_m=grid:0.12:0.16:2", false)};
  spec.iterations = 2;
  spec.population = 2;
  spec.max_settling_s = 20.0;
  spec.max_overshoot_pct = 100.0;
  const TuneResult a = run_tune(spec);
  EXPECT_EQ(a.history.size(), 1u + 2u * 2u);
  EXPECT_EQ(a.before.runs, 2);
  EXPECT_FALSE(tune_better(a.before, a.best));
  const TuneResult b = run_tune(spec);
  ASSERT_EQ(b.history.size(), a.history.size());
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].values, b.history[i].values) << i;
    EXPECT_EQ(a.history[i].succeeded, b.history[i].succeeded) << i;
  }
  spec.iterations = -1;
  EXPECT_THROW((void)run_tune(spec), SweepError);
}

}  // namespace
}  // namespace bb
