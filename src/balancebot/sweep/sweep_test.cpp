#include "balancebot/sweep/sweep.hpp"
#include "balancebot/core/test_files.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace bb {
namespace {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() / ("bb_sweep_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

TEST(SweepDistribution, ParsesTheThreeKinds) {
  const Distribution u = parse_distribution("uniform:0.5:1.5");
  EXPECT_EQ(u.kind, DistributionKind::uniform);
  EXPECT_EQ(u.a, 0.5);
  EXPECT_EQ(u.b, 1.5);
  const Distribution n = parse_distribution("normal:-1:0.25");
  EXPECT_EQ(n.kind, DistributionKind::normal);
  EXPECT_EQ(n.a, -1.0);
  EXPECT_EQ(n.b, 0.25);
  const Distribution g = parse_distribution("grid:0:1:11");
  EXPECT_EQ(g.kind, DistributionKind::grid);
  EXPECT_EQ(g.n, 11);
  // Grid points from LO to HI inclusive, rounded to 12 digits: 0.3, not 0.30000000000000004.
  EXPECT_EQ(g.grid_value(0), 0.0);
  EXPECT_EQ(g.grid_value(3), 0.3);
  EXPECT_EQ(g.grid_value(10), 1.0);
  EXPECT_EQ(parse_distribution("grid:2:2:1").grid_value(0), 2.0);
}

TEST(SweepDistribution, RefusesMalformedText) {
  auto msg = [](const char* t) {
    try {
      parse_distribution(t);
    } catch (const SweepError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(msg("unifrm:0:1").find("did you mean 'uniform'"), std::string::npos) << msg("unifrm:0:1");
  EXPECT_NE(msg("uniform:1:0").find("LO > HI"), std::string::npos);
  EXPECT_NE(msg("grid:1:0:3").find("LO > HI"), std::string::npos);
  EXPECT_NE(msg("grid:0:1:0").find("N must be in [1, 100000]"), std::string::npos);
  EXPECT_NE(msg("grid:0:1:2.5").find("not an integer"), std::string::npos);
  EXPECT_NE(msg("normal:0:-1").find("SD < 0"), std::string::npos);
  EXPECT_NE(msg("uniform:0:x").find("'x' is not a finite number"), std::string::npos);
  EXPECT_NE(msg("uniform:0:nan").find("not a finite number"), std::string::npos);
  EXPECT_NE(msg("uniform:0").find("expected uniform:LO:HI"), std::string::npos);
  EXPECT_NE(msg("grid:0:1").find("expected grid:LO:HI:N"), std::string::npos);
}

TEST(SweepParam, KeysAndScopes) {
  const SweepParam p = parse_sweep_param("robot.body_mass_kg=uniform:1:2", false);
  EXPECT_EQ(p.key, "robot.body_mass_kg");
  EXPECT_FALSE(p.is_option());
  EXPECT_TRUE(parse_sweep_param("initial-tilt=grid:0:1:3", false).is_option());
  try {
    parse_sweep_param("initial-tlit=grid:0:1:3", false);
    FAIL() << "accepted";
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'initial-tilt'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse_sweep_param("initial-tilt=grid:0:1:3", true), SweepError);  // a scenario option is no configuration key
  EXPECT_THROW(parse_sweep_param("robot.body_mass_kg", false), SweepError);
  EXPECT_THROW(parse_sweep_param("=uniform:0:1", false), SweepError);
}

TEST(SweepShard, ParsesAndSlices) {
  const Shard s = parse_shard("2/3");
  EXPECT_EQ(s.k, 2);
  EXPECT_EQ(s.n, 3);
  EXPECT_EQ(shard_indices(8, s), (std::vector<std::int64_t>{1, 4, 7}));
  // The shards together: every index exactly once.
  std::multiset<std::int64_t> all;
  for (int k = 1; k <= 3; ++k)
    for (auto i : shard_indices(8, Shard{k, 3})) all.insert(i);
  EXPECT_EQ(all, (std::multiset<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  for (const char* bad : {"0/3", "4/3", "1/0", "a/b", "1", "1/2/3", "-1/2", ""}) EXPECT_THROW(parse_shard(bad), SweepError) << bad;
}

TEST(SweepDraw, GridsCombineAsACartesianProductFirstFastest) {
  SweepSpec spec;
  spec.base.scenario = "tilt-recovery";
  spec.runs = 2;
  spec.params = {parse_sweep_param("initial-tilt=grid:0.1:0.3:3", false), parse_sweep_param("robot.body_mass_kg=grid:1:2:2", false),
                 parse_sweep_param("impulse=uniform:0:0.1", false)};
  EXPECT_EQ(grid_points(spec), 6);
  ASSERT_EQ(total_runs(spec), 12);
  std::map<std::pair<double, double>, int> count;
  for (std::int64_t i = 0; i < 12; ++i) {
    const SweepDraw d = sweep_draw(spec, i);
    ASSERT_EQ(d.values.size(), 3u);
    ++count[{d.values[0], d.values[1]}];
    EXPECT_GE(d.values[2], 0.0);
    EXPECT_LT(d.values[2], 0.1);
  }
  EXPECT_EQ(sweep_draw(spec, 1).values[0], 0.2);  // the first parameter varies fastest
  EXPECT_EQ(sweep_draw(spec, 3).values[1], 2.0);
  ASSERT_EQ(count.size(), 6u);  // every combination ...
  for (const auto& [k, n] : count) EXPECT_EQ(n, 2) << k.first << " " << k.second;  // ... --runs times
}

TEST(SweepDraw, SameIndexSameDrawAndSeedsDiffer) {
  SweepSpec spec;
  spec.base.seed = 7;
  spec.params = {parse_sweep_param("robot.body_mass_kg=normal:1.2:0.1", false)};
  std::set<std::uint64_t> seeds;
  double sum = 0.0, sum2 = 0.0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const SweepDraw a = sweep_draw(spec, i), b = sweep_draw(spec, i);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.values, b.values);
    seeds.insert(a.seed);
    sum += a.values[0];
    sum2 += a.values[0] * a.values[0];
  }
  EXPECT_GT(seeds.size(), static_cast<std::size_t>(n - 2));  // 31-bit seeds: a collision in 4000 is unlikely (p ~ 0.4 %)
  // The sample mean within 4 standard errors (0.1 / sqrt(4000) = 0.0016) of 1.2; the SD within 5 %.
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.2, 4 * 0.1 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.1, 0.005);
  // Another base seed: other seeds.
  SweepSpec other = spec;
  other.base.seed = 8;
  EXPECT_NE(sweep_draw(other, 0).seed, sweep_draw(spec, 0).seed);
}

TEST(SweepDraw, UniformDrawsFillTheirRangeAndOnlyIt) {
  SweepSpec spec;
  spec.base.seed = 11;
  spec.params = {parse_sweep_param("robot.body_mass_kg=uniform:2:3", false)};
  const int n = 4000;
  double sum = 0.0, lo = 1e300, hi = -1e300;
  for (int i = 0; i < n; ++i) {
    const double v = sweep_draw(spec, i).values[0];
    sum += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_GE(lo, 2.0);
  EXPECT_LE(hi, 3.0);
  // 4000 draws of U(2, 3): the extremes within 0.01 of the ends (probability
  // of missing one 0.99^4000, about 1e-17), the mean within 4 standard errors
  // (1 / sqrt(12 x 4000) = 0.0046) of 2.5.
  EXPECT_LT(lo, 2.01);
  EXPECT_GT(hi, 2.99);
  EXPECT_NEAR(sum / n, 2.5, 4.0 / std::sqrt(12.0 * n));
}

TEST(SweepOptions, DrawsGoWhereTheirScopeSays) {
  SweepSpec spec;
  spec.base.scenario = "tilt-recovery";
  spec.params = {parse_sweep_param("robot.body_mass_kg=grid:1.1:1.1:1", false), parse_sweep_param("control.lqr.r=grid:400:400:1", true),
                 parse_sweep_param("initial-tilt=grid:0.5:0.5:1", false)};
  const SweepDraw d = sweep_draw(spec, 0);
  const ScenarioOptions o = sweep_run_options(spec, d);
  EXPECT_EQ(o.seed, d.seed);
  EXPECT_EQ(o.plant_sets, (std::vector<std::string>{"robot.body_mass_kg=1.1"}));
  EXPECT_EQ(o.sets, (std::vector<std::string>{"control.lqr.r=400"}));
  EXPECT_EQ(o.initial_tilt_rad, 0.5);
  const std::string cmd = sim_command(o);
  EXPECT_EQ(cmd, "balancebot sim --scenario tilt-recovery --seed " + std::to_string(d.seed) +
                     " --initial-tilt 0.5 --set control.lqr.r=400 --plant-set robot.body_mass_kg=1.1 --out sim-out");
  ScenarioOptions q;
  q.faults = {"imu-stuck@1:0.5"};
  q.config_path = "my robot.yaml";
  EXPECT_NE(sim_command(q).find("--config 'my robot.yaml'"), std::string::npos) << sim_command(q);
  EXPECT_NE(sim_command(q).find("--fault imu-stuck@1:0.5"), std::string::npos) << sim_command(q);
}

TEST(SweepOptions, FaultKeysReplaceTheFieldsOfEveryFault) {
  SweepSpec spec;
  spec.base.scenario = "balance";
  spec.base.duration_s = 5.0;
  spec.base.faults = {"imu-stuck@2:0.5", "motor-left-weak@1:2:0.5"};
  spec.params = {parse_sweep_param("fault-start=grid:3:3:1", false), parse_sweep_param("fault-duration=grid:0.25:0.25:1", false)};
  const ScenarioOptions o = sweep_run_options(spec, sweep_draw(spec, 0));
  EXPECT_EQ(o.faults, (std::vector<std::string>{"imu-stuck@3:0.25", "motor-left-weak@3:0.25:0.5"}));
  EXPECT_NO_THROW(check_sweep(spec));
  spec.params = {parse_sweep_param("fault-value=uniform:0:1", false)};
  EXPECT_THROW(check_sweep(spec), SweepError);  // imu-stuck@2:0.5 has no VALUE
  spec.base.faults = {"motor-left-weak@1:2:0.5"};
  EXPECT_NO_THROW(check_sweep(spec));
  EXPECT_EQ(sweep_run_options(spec, SweepDraw{0, 1, {0.75}}).faults, (std::vector<std::string>{"motor-left-weak@1:2:0.75"}));
  spec.base.faults.clear();
  EXPECT_THROW(check_sweep(spec), SweepError);  // nothing to vary
}

TEST(SweepCheck, RefusesBadSpecs) {
  SweepSpec spec;
  spec.base.scenario = "balance";
  spec.runs = 0;
  EXPECT_THROW(check_sweep(spec), SweepError);
  spec.runs = 1;
  spec.base.scenario = "balanse";
  EXPECT_THROW(check_sweep(spec), ScenarioOptionError);  // the scenario library's own error
  spec.base.scenario = "balance";
  spec.params = {parse_sweep_param("robot.body_mass=uniform:1:2", false)};
  EXPECT_THROW(check_sweep(spec), ConfigError);
  spec.params = {parse_sweep_param("robot.body_mass_kg=uniform:-2:-1", false)};
  EXPECT_THROW(check_sweep(spec), ConfigError);  // out of the key's range
  spec.params = {parse_sweep_param("robot.body_mass_kg=uniform:1:2", false), parse_sweep_param("robot.body_mass_kg=uniform:1:2", true)};
  EXPECT_THROW(check_sweep(spec), SweepError);  // twice
  spec.params = {parse_sweep_param("initial-tilt=uniform:1.4:1.7", false)};
  EXPECT_THROW(check_sweep(spec), ScenarioOptionError);  // mid 1.55 beyond the scenario's 1.5 rad
  spec.params = {parse_sweep_param("robot.body_mass_kg=uniform:1:2", false)};
  EXPECT_NO_THROW(check_sweep(spec));
}

TEST(SweepSuccess, FromTheSummary) {
  EXPECT_TRUE(sweep_success({{"fell", false}}));
  EXPECT_FALSE(sweep_success({{"fell", true}}));
  EXPECT_FALSE(sweep_success({{"fell", false}, {"recovered", false}}));
  EXPECT_FALSE(sweep_success({{"fell", false}, {"safety", {{"armed_at_end", false}}}}));
  EXPECT_FALSE(sweep_success({{"fell", false}, {"square", {{"completed", false}}}}));
  EXPECT_FALSE(sweep_success(nlohmann::json()));
  EXPECT_TRUE(sweep_success({{"fell", false}, {"recovered", true}, {"safety", {{"armed_at_end", true}}}, {"square", {{"completed", true}}}}));
}

TEST(SweepSuccess, ARunTheReportFailsIsNoSuccess) {
  // Stayed up, armed at the end, the square completed (the old criterion met),
  // but the true path 62 mm off the planned line: the report's FAIL.
  nlohmann::json square = {{"scenario", "square"},
                           {"fell", false},
                           {"safety", {{"armed_at_end", true}}},
                           {"square", {{"completed", true}}},
                           {"path", {{"rms_cross_track_m", 0.021}, {"max_cross_track_m", 0.062}}},
                           {"end_error", {{"distance_m", 0.01}}}};
  EXPECT_FALSE(sweep_success(square));
  EXPECT_EQ(run_verdict(square).failed_targets(), std::vector<std::string>{"path.max_cross_track_m"});
  square["path"]["max_cross_track_m"] = 0.049;
  EXPECT_TRUE(sweep_success(square));
  // A position step that overshoots 27 % (the target is 20 %).
  nlohmann::json step = {{"scenario", "step-position"},
                         {"fell", false},
                         {"safety", {{"armed_at_end", true}}},
                         {"stepinfo", {{"settling_time_s", 2.1}, {"overshoot_pct", 27.0}, {"steady_state_error", 0.002}}}};
  EXPECT_FALSE(sweep_success(step));
  step["stepinfo"]["overshoot_pct"] = 12.0;
  EXPECT_TRUE(sweep_success(step));
}

TEST(SweepRuns, ARunsSuccessIsTheVerdictOnItsSummary) {
  // A position step on a light, high body: the verdict on the run's own
  // summary (what the report shows) and the sweep's row say the same.
  SweepSpec spec;
  spec.base.scenario = "step-position";
  spec.base.controller = ControllerKind::pid;
  spec.params = {parse_sweep_param("robot.com_height_m=grid:0.1:0.18:3", false)};
  check_sweep(spec);
  for (std::int64_t i = 0; i < total_runs(spec); ++i) {
    const SweepRun r = run_sweep_index(spec, i);
    ASSERT_TRUE(r.error.empty()) << r.error;
    const RunVerdict v = run_verdict(run_scenario(sweep_run_options(spec, r.draw), nullptr));
    EXPECT_EQ(r.success, v.pass) << "run " << i;
    EXPECT_EQ(r.failed_targets, v.failed_targets()) << "run " << i;
  }
  // The table's column holds them, space-separated.
  std::vector<SweepRun> runs(1);
  runs[0].draw = sweep_draw(spec, 0);
  runs[0].metrics.assign(sweep_metrics(spec.base.scenario).size(), std::nan(""));
  runs[0].failed_targets = {"fell", "stepinfo.overshoot_pct"};
  const SweepTable t = sweep_table(spec, runs);
  const auto at = std::find(t.header.begin(), t.header.end(), "failed_targets");
  ASSERT_NE(at, t.header.end());
  EXPECT_EQ(*(at - 1), "success");
  EXPECT_EQ(t.rows[0][static_cast<std::size_t>(at - t.header.begin())], "fell stepinfo.overshoot_pct");
}

TEST(SweepCsv, RoundTripsQuotedCells) {
  TempDir dir;
  SweepTable t;
  t.header = {"index", "seed", "x", "success", "error", "command"};
  t.rows = {{"0", "5", "1.5", "1", "", "balancebot sim --config 'a,b.yaml'"}, {"1", "6", "", "0", "bad \"quote\"", "x"}};
  const auto p = dir.path / "runs.csv";
  std::ofstream(p) << format_sweep_csv(t);
  const SweepTable r = read_sweep_csv(p.string());
  EXPECT_EQ(r.header, t.header);
  EXPECT_EQ(r.rows, t.rows);
  std::ofstream(dir.path / "bad.csv") << "index,seed,x,success,error,command\n0,1,2\n";
  try {
    read_sweep_csv((dir.path / "bad.csv").string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2: 3 cells"), std::string::npos) << e.what();
  }
}

/// A small, fast sweep: tilt-recovery, 3 s, tilt on a grid and the mass drawn.
SweepSpec small_spec() {
  SweepSpec spec;
  spec.base.scenario = "tilt-recovery";
  spec.base.duration_s = 3.0;
  spec.base.controller = ControllerKind::lqr;
  spec.base.seed = 3;
  spec.runs = 2;
  spec.params = {parse_sweep_param("initial-tilt=grid:0.2:0.6:3", false), parse_sweep_param("robot.body_mass_kg=uniform:1.0:1.4", false)};
  return spec;
}

TEST(SweepRuns, SameIndexSameMetricsWhateverTheJobsAndShards) {
  const SweepSpec spec = small_spec();
  check_sweep(spec);
  const auto all = shard_indices(total_runs(spec), Shard{});
  const auto one = run_sweep(spec, all, 1);
  const auto two = run_sweep(spec, all, 2);
  ASSERT_EQ(one.size(), 6u);
  std::vector<SweepRun> sharded;
  for (int k = 1; k <= 4; ++k) {  // 4 shards of 6 runs: one of them has a single run
    auto part = run_sweep(spec, shard_indices(total_runs(spec), Shard{k, 4}), 2);
    sharded.insert(sharded.end(), part.begin(), part.end());
  }
  std::map<std::int64_t, const SweepRun*> by_index;
  for (const auto& r : sharded) by_index[r.draw.index] = &r;
  ASSERT_EQ(by_index.size(), 6u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_TRUE(one[i].error.empty()) << one[i].error;
    const SweepRun* s = by_index.at(one[i].draw.index);
    for (const SweepRun* other : {&two[i], s}) {
      EXPECT_EQ(other->draw.seed, one[i].draw.seed);
      EXPECT_EQ(other->draw.values, one[i].draw.values);
      EXPECT_EQ(other->success, one[i].success);
      ASSERT_EQ(other->metrics.size(), one[i].metrics.size());
      for (std::size_t m = 0; m < one[i].metrics.size(); ++m) {
        if (std::isnan(one[i].metrics[m])) EXPECT_TRUE(std::isnan(other->metrics[m]));
        else EXPECT_EQ(other->metrics[m], one[i].metrics[m]) << "run " << i << " metric " << m;
      }
    }
  }
  // The run is the `sim` run of its options: run_scenario gives the same numbers.
  const nlohmann::json direct = run_scenario(sweep_run_options(spec, sweep_draw(spec, 4)), nullptr);
  EXPECT_EQ(direct["safety_log"]["max_abs_true_theta_rad"].get<double>(), one[4].metrics[2]);
  // Seeds and masses differ between runs: two runs at the same grid point are not identical
  // (the largest tilt is the release tilt in both, the time to upright differs).
  EXPECT_EQ(one[0].draw.values[0], one[3].draw.values[0]);
  EXPECT_NE(one[0].metrics[4], one[3].metrics[4]);
}

TEST(SweepMerge, ShardsMergeToTheUnshardedFilesByteForByte) {
  TempDir dir;
  const SweepSpec spec = small_spec();
  const auto total = total_runs(spec);
  const auto whole = run_sweep(spec, shard_indices(total, Shard{}), 2);
  write_sweep_outputs((dir.path / "whole").string(), sweep_meta(spec, Shard{}), sweep_table(spec, whole));
  std::vector<std::string> shards;
  for (int k = 3; k >= 1; --k) {  // in any order
    const Shard s{k, 3};
    const auto part = run_sweep(spec, shard_indices(total, s), 1);
    const std::string d = (dir.path / ("shard" + std::to_string(k))).string();
    write_sweep_outputs(d, sweep_meta(spec, s), sweep_table(spec, part));
    shards.push_back(d);
  }
  const auto [meta, table] = merge_sweep_dirs(shards);
  write_sweep_outputs((dir.path / "merged").string(), meta, table);
  for (const char* f : {"runs.csv", "sweep.json", "sweep.html"})
    EXPECT_EQ(file_bytes(dir.path / "merged" / f), file_bytes(dir.path / "whole" / f)) << f;
  const std::string csv = file_bytes(dir.path / "whole" / "runs.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // the header and 6 runs

  // A missing shard, a shard twice, a shard of another sweep.
  try {
    merge_sweep_dirs({shards[0], shards[1]});
    FAIL();
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("runs missing"), std::string::npos) << e.what();
  }
  EXPECT_THROW(merge_sweep_dirs({shards[0], shards[0], shards[1], shards[2]}), SweepError);
  SweepSpec other = spec;
  other.base.seed = 4;
  write_sweep_outputs((dir.path / "other").string(), sweep_meta(other, Shard{1, 3}), sweep_table(other, run_sweep(other, shard_indices(total, Shard{1, 3}), 1)));
  try {
    merge_sweep_dirs({(dir.path / "other").string(), shards[0], shards[1]});
    FAIL();
  } catch (const SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("another sweep"), std::string::npos) << e.what();
  }
  EXPECT_THROW(merge_sweep_dirs({(dir.path / "nothing").string()}), SweepError);
}

TEST(SweepSummary, CountsWorstAndMaps) {
  SweepTable t;
  t.header = {"index", "seed", "a", "b", "m", "success", "failed_targets", "error", "command"};
  // a on a grid of 2, b on a grid of 2, one run per point; run 3 failed to run, run 1 missed two targets.
  t.rows = {{"0", "1", "0", "10", "0.5", "1", "", "", "c0"}, {"1", "1", "1", "10", "0.9", "0", "fell recovered", "", "c1"},
            {"2", "1", "0", "20", "0.1", "1", "", "", "c2"}, {"3", "1", "1", "20", "", "0", "", "boom", "c3"}};
  const nlohmann::json meta = {{"scenario", "x"},
                               {"metrics", {"m"}},
                               {"primary_metric", "m"},
                               {"params", {{{"key", "a"}, {"kind", "grid"}, {"values", {0, 1}}}, {{"key", "b"}, {"kind", "grid"}, {"values", {10, 20}}}}}};
  const nlohmann::json s = sweep_summary(meta, t, 3);
  EXPECT_EQ(s["runs"], 4);
  EXPECT_EQ(s["succeeded"], 2);
  EXPECT_EQ(s["errors"], 1);
  EXPECT_DOUBLE_EQ(s["success_rate"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s["metrics"]["m"]["mean"].get<double>(), 0.5);  // (0.5 + 0.9 + 0.1) / 3
  EXPECT_EQ(s["target_failures"], nlohmann::json({{"fell", 1}, {"recovered", 1}}));
  ASSERT_EQ(s["worst"].size(), 3u);
  EXPECT_EQ(s["worst"][0]["index"], 1);  // the failed ones first, by index
  EXPECT_EQ(s["worst"][1]["index"], 3);
  EXPECT_EQ(s["worst"][2]["index"], 0);  // then by m: 0.5
  EXPECT_EQ(s["worst"][0]["failed_targets"], nlohmann::json({"fell", "recovered"}));
  EXPECT_EQ(s["worst"][2]["failed_targets"], nlohmann::json::array());
  ASSERT_EQ(s["failed_runs"].size(), 2u);
  EXPECT_EQ(s["failed_runs"][1]["failed_targets"], nlohmann::json::array());  // an error, no target
  ASSERT_EQ(s["maps"].size(), 1u);
  EXPECT_EQ(s["maps"][0]["succeeded"], nlohmann::json({1, 0, 1, 0}));
  const std::string text = sweep_text(s);
  EXPECT_NE(text.find("4 runs, 2 succeeded (50.0 %), 2 failed"), std::string::npos) << text;
  EXPECT_NE(text.find("  run 1: c1\n    failed targets: fell recovered\n  run 3: c3\n    error: boom\n"), std::string::npos) << text;
  EXPECT_NE(text.find("| 20 | 1/1 | 0/1 |"), std::string::npos) << text;
  // A table from before the column: no targets named, the rest the same.
  SweepTable old = t;
  old.header.erase(old.header.begin() + 6);
  for (auto& r : old.rows) r.erase(r.begin() + 6);
  const nlohmann::json so = sweep_summary(meta, old, 3);
  EXPECT_EQ(so["succeeded"], 2);
  EXPECT_EQ(so["target_failures"], nlohmann::json::object());
  EXPECT_EQ(so["worst"][0]["failed_targets"], nlohmann::json::array());
}

TEST(SweepSummary, PercentilesAreTheNearestRankOfTheSortedValues) {
  SweepTable t;
  t.header = {"index", "seed", "m", "success", "error", "command"};
  // m = 0, 1, ..., 20 in a shuffled order: p50 is the 11th smallest (10),
  // p95 the value at rank round(0.95 x 20) = 19 of the sorted 21.
  for (int i = 0; i <= 20; ++i) {
    const int m = (i * 8) % 21;  // 8 is coprime with 21: a permutation of 0..20
    t.rows.push_back({std::to_string(i), "1", std::to_string(m), "1", "", "c"});
  }
  const nlohmann::json meta = {{"scenario", "x"}, {"metrics", {"m"}}, {"primary_metric", "m"}, {"params", nlohmann::json::array()}};
  const nlohmann::json s = sweep_summary(meta, t, 0);
  const nlohmann::json& m = s["metrics"]["m"];
  EXPECT_EQ(m["n"], 21);
  EXPECT_EQ(m["min"].get<double>(), 0.0);
  EXPECT_EQ(m["p50"].get<double>(), 10.0);
  EXPECT_EQ(m["p95"].get<double>(), 19.0);
  EXPECT_EQ(m["max"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(m["mean"].get<double>(), 10.0);
}

}  // namespace
}  // namespace bb
