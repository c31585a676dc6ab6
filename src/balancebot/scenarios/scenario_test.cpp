#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace bb {
namespace {

using ::testing::HasSubstr;

/// Keeps every row in memory.
class MemorySink final : public TelemetrySink {
 public:
  void write(const TelemetryRow& row) override {
    rows.push_back(row);
    std::string line;
    format_telemetry_csv_row(row, line);
    text += line + "\n";
  }
  void flush() override {}
  void close() override {}
  std::vector<TelemetryRow> rows;
  std::string text;
};

std::string option_error(const ScenarioOptions& o) {
  try {
    (void)make_context(o);
  } catch (const ScenarioOptionError& e) {
    return e.what();
  } catch (const ConfigError& e) {
    return std::string("config: ") + e.what();
  }
  return "";
}

TEST(Scenario, AnOptionTheScenarioDoesNotUseIsAnErrorNamingIt) {
  ScenarioOptions o;
  o.scenario = "balance";
  o.given_options = {"side_m"};
  EXPECT_EQ(option_error(o), "side_m: scenario balance does not use it (used by square)");
  o.scenario = "hold-nothing";
  o.given_options = {"step"};
  EXPECT_THAT(option_error(o), HasSubstr("unknown scenario"));  // the name first
  o.scenario = "push";
  o.given_options = {"step"};
  EXPECT_EQ(option_error(o), "step: scenario push does not use it (used by step-theta, step-position, step-velocity, step-heading)");
  o.given_options = {"impulse_ns"};
  EXPECT_EQ(option_error(o), "");
  // Every option a scenario declares is one of the scenario-specific options, and each is read by some scenario.
  for (const auto& sc : scenarios()) {
    std::string list(sc.options);
    for (std::size_t at = 0; at < list.size();) {
      const auto sp = std::min(list.find(' ', at), list.size());
      const std::string name = list.substr(at, sp - at);
      EXPECT_NE(std::find(std::begin(kScenarioSpecificOptions), std::end(kScenarioSpecificOptions), name),
                std::end(kScenarioSpecificOptions))
          << sc.name << ": " << name;
      at = sp + 1;
    }
  }
  for (const std::string_view name : kScenarioSpecificOptions) {
    bool used = false;
    for (const auto& sc : scenarios()) used = used || sc.options.find(name) != std::string_view::npos;
    EXPECT_TRUE(used) << name;
  }
}

TEST(Scenario, BadOptionsAreRefusedWithAClearMessage) {
  // Each: the default options with one change, and what the refusal says.
  using O = ScenarioOptions;
  const std::pair<void (*)(O&), const char*> cases[] = {
      {[](O& o) { o.scenario = "nosuch"; }, "scenario nosuch: unknown scenario; known: fall"},
      {[](O& o) { o.duration_s = -1.0; }, "duration_s must be a non-negative"},
      {[](O& o) { o.duration_s = 2.0; o.faults = {"imu-dropout@3"}; }, "after the end of the run"},
      {[](O& o) { o.faults = {"imu-dropout@-1"}; }, "start time must be >= 0"},
      {[](O& o) { o.faults = {"wobble@1"}; }, "unknown fault kind 'wobble'"},
      {[](O& o) { o.plant_sets = {"robot.body_mass_kg"}; }, "--plant-set robot.body_mass_kg"},
      {[](O& o) { o.plant_sets = {"robot.body_mass_kg=-2"}; }, "--plant-set robot.body_mass_kg=-2: robot.body_mass_kg: must be > 0"},
      {[](O& o) { o.plant_sets = {"robot.nosuch=1"}; }, "unknown key"},
  };
  for (const auto& c : cases) {
    ScenarioOptions o;
    c.first(o);
    EXPECT_THAT(option_error(o), HasSubstr(c.second));
  }
  EXPECT_EQ(option_error(ScenarioOptions{}), "");
}

TEST(Scenario, ARunWhoseTelemetryWouldPassTheSizeLimitIsRefusedUnlessForced) {
  ScenarioOptions o;
  o.scenario = "balance";
  o.duration_s = 1e9;  // 1e11 rows: the run that wrote 28.7 GB and died of bad_alloc
  EXPECT_THAT(option_error(o), HasSubstr("duration_s 1e+09: the run would write about 91 TB of telemetry"));
  o.duration_s = 1e17;  // once 0 ticks and exit 0 (the tick count overflowed)
  EXPECT_THAT(option_error(o), HasSubstr("over the limit of 2 GB"));
  o.duration_s = 3600.0;  // an hour: 360,001 rows, about 330 MB
  EXPECT_EQ(option_error(o), "");
  o.duration_s = 1e5;  // 28 hours, about 9 GB: allowed with --force
  EXPECT_THAT(option_error(o), HasSubstr("or force"));
  o.force = true;
  EXPECT_EQ(option_error(o), "");
}

TEST(Scenario, RunSizeIsRowsTimesColumnsTimesBytesPerField) {
  const RunSize s = estimate_run_size(10.0, 0.01);
  EXPECT_EQ(s.rows, 1001.0);
  EXPECT_EQ(s.bytes, 1001.0 * static_cast<double>(kTelemetryColumnCount) * kTelemetryBytesPerField);
}

TEST(Scenario, OptionsOutsideTheirPhysicalRangeAreRefused) {
  ScenarioOptions o;
  o.scenario = "square";
  o.side_m = 100.0;  // centimetres typed as metres: once ran to the 300 s cap with exit 0
  EXPECT_THAT(option_error(o), HasSubstr("side_m 100: must be at most 10 m"));
  o.side_m = 1.0;
  o.laps = 100000000;  // once hung at 3 GB
  EXPECT_THAT(option_error(o), HasSubstr("laps must be in [1, 100]"));
  o = {};
  o.scenario = "tilt-recovery";
  o.impulse_ns = 1e300;  // once 10 s of NaN physics reported as "fell": false
  EXPECT_THAT(option_error(o), HasSubstr("impulse_ns 1e+300: must be at most 10 N s"));
  o = {};
  o.scenario = "step-position";
  o.step = 30.0;
  EXPECT_THAT(option_error(o), HasSubstr("scenario step-position takes a step of at most 10 m"));
  o.step = 0.3;
  EXPECT_EQ(option_error(o), "");
}

TEST(Scenario, AHardPushThrowsTheRobotDownWithoutBreakingThePhysics) {
  // A push of 2 N s or more turns the body fast enough (theta_dot^2 L > g) to
  // lift the wheels; the tyre-slip model's Coulomb force with that negative
  // normal force pushed along the slip, and the state blew up within one tick:
  // a pose of -1.8e14 m at -5 N s, 35 m at 3 N s, reported as a fall.
  for (const double j : {2.0, 3.0, -5.0, 10.0}) {
    ScenarioOptions o;
    o.scenario = "push";
    o.impulse_ns = j;
    MemorySink sink;
    const nlohmann::json s = run_scenario(o, &sink);
    EXPECT_FALSE(s.contains("physics_diverged")) << j;
    EXPECT_TRUE(s["fell"].get<bool>()) << j;
    double worst = 0.0;
    for (const auto& r : sink.rows) worst = std::max(worst, std::abs(r.true_x));
    EXPECT_LT(worst, 1.0) << "push " << j << " N s";
  }
}

TEST(Scenario, PlantOverridesChangeOnlyTheSimulatedRobot) {
  ScenarioOptions o;
  o.plant_sets = {"robot.body_mass_kg=1.5"};
  o.sets = {"control.dt_s=0.005"};
  const ScenarioContext ctx = make_context(o);
  EXPECT_EQ(ctx.config.robot.body_mass_kg, Config{}.robot.body_mass_kg);
  EXPECT_EQ(ctx.plant.robot.body_mass_kg, 1.5);
  EXPECT_EQ(ctx.plant.control.dt_s, 0.005);  // without --plant the plant starts from --config + --set
}

TEST(Scenario, FallStopsOneTickAfterTouchingTheGround) {
  ScenarioOptions o;
  o.scenario = "fall";
  MemorySink sink;
  const nlohmann::json s = run_scenario(o, &sink);
  ASSERT_TRUE(s["fell"].get<bool>());
  const double tf = s["fall_time_s"].get<double>();
  ASSERT_FALSE(sink.rows.empty());
  const TelemetryRow& last = sink.rows.back();
  EXPECT_GE(last.t, tf);
  EXPECT_LT(last.t - 0.01, tf);
  EXPECT_DOUBLE_EQ(last.true_theta, Config{}.sim.ground_contact_angle_rad);
  EXPECT_EQ(s["controller"], "none");
  EXPECT_EQ(s["scenario"], "fall");
  EXPECT_EQ(sink.rows.front().true_theta, 0.1);
  EXPECT_EQ(sink.rows.front().enc_left, 0.0);
}

TEST(Scenario, SameSeedSameBytesOtherSeedOtherBytes) {
  ScenarioOptions o;
  o.scenario = "open-loop";
  o.duty = 0.2;
  o.duration_s = 1.0;
  MemorySink a, b, c;
  o.seed = 42;
  (void)run_scenario(o, &a);
  (void)run_scenario(o, &b);
  o.seed = 43;
  (void)run_scenario(o, &c);
  EXPECT_EQ(a.text, b.text);
  EXPECT_NE(a.text, c.text);
}

}  // namespace
}  // namespace bb

namespace bb {
namespace {

/// The fall scenario's fall_time_s with the options `o` (its scenario set to fall).
double fall_time(ScenarioOptions o) {
  o.scenario = "fall";
  return run_scenario(o, nullptr)["fall_time_s"].get<double>();
}

TEST(Scenario, ModelMismatchChangesTheSimulatedFallOnly) {
  // A taller centre of mass falls more slowly (the pendulum's time constant
  // grows with L); the controller's configuration is untouched.
  const double base = fall_time({});
  ScenarioOptions o;
  o.scenario = "fall";
  o.plant_sets = {"robot.com_height_m=0.3"};
  const nlohmann::json s = run_scenario(o, nullptr);
  EXPECT_GT(s["fall_time_s"].get<double>(), base * 1.2);
  EXPECT_TRUE(s["plant_differs"].get<bool>());
}

TEST(Scenario, RcScriptIsHeldFromEachLineToTheNext) {
  const std::string path = test_temp_dir() + "rc_script_test.txt";
  {
    std::ofstream f(path);
    f << "# t throttle turn arm mode aux1 aux2 valid\n0 0 0 1 0 0 0\n0.05, 0.5, -0.25, 1, 0, 0, 0\n0.1 0 0 0 0 0 0 0\n";
  }
  const auto script = load_rc_script(path);
  ASSERT_EQ(script.size(), 3u);
  Simulator sim(PlantConfig{}, SimOptions{});
  auto hook = rc_script_hook(script);
  std::vector<SensorSample> s;
  for (int k = 0; k < 12; ++k) {
    hook(sim, k * 0.01);
    s.push_back(sim.sample());
    sim.advance(0.01);
  }
  EXPECT_TRUE(s[0].rc_valid);
  EXPECT_EQ(s[4].rc[kRcThrottle], 0.0);
  EXPECT_EQ(s[5].rc[kRcThrottle], 0.5);
  EXPECT_EQ(s[9].rc[kRcTurn], -0.25);
  EXPECT_FALSE(s[10].rc_valid);
  {
    std::ofstream f(path);
    f << "0 0 0 1 0 0\n";
  }
  EXPECT_THROW((void)load_rc_script(path), InputFileError);
}

}  // namespace
}  // namespace bb

namespace bb {
namespace {

TEST(Scenario, InitialRateStartsTheBodyTurning) {
  // fall: a body released turning forward lands sooner than one released at
  // rest, one turning back towards upright later (it first rises).
  ScenarioOptions o;
  const double rest = fall_time(o);
  o.initial_rate_radps = 1.0;
  const double forward = fall_time(o);
  o.initial_rate_radps = -0.3;
  const double back = fall_time(o);
  EXPECT_LT(forward, rest);
  EXPECT_GT(back, rest);

  // tilt-recovery: the body leaves the hand at the rate given: over the first
  // tick after the release theta moves by about rate * dt (gravity and the
  // wheels add little in 10 ms).
  o = {};
  o.scenario = "tilt-recovery";
  o.initial_tilt_rad = 0.2;
  o.initial_rate_radps = 2.0;
  o.duration_s = 3.0;
  MemorySink sink;
  const nlohmann::json s = run_scenario(o, &sink);
  EXPECT_EQ(s["initial_rate_radps"].get<double>(), 2.0);
  const double release = s["release_time_s"].get<double>(), dt = s["control_dt_s"].get<double>();
  std::size_t k = 0;
  while (k < sink.rows.size() && sink.rows[k].t < release - 1e-9) ++k;
  ASSERT_LT(k + 1, sink.rows.size());
  EXPECT_NEAR(sink.rows[k - 1].true_theta, 0.2, 1e-9);  // held at the tilt up to the release
  const double rate = (sink.rows[k].true_theta - sink.rows[k - 1].true_theta) / dt;
  EXPECT_NEAR(rate, 2.0, 0.5) << "theta " << sink.rows[k - 1].true_theta << " -> " << sink.rows[k].true_theta;
  // The last held tick is the release state: turning at the rate about the axle,
  // the wheels at rest on the ground, and the controller armed with its first duty
  // already out, so the motors drive from the moment the hand lets go.
  EXPECT_NEAR(sink.rows[k - 1].true_theta_dot, 2.0, 1e-9);
  EXPECT_NEAR(sink.rows[k - 1].true_phi_dot, 0.0, 1e-9);
  EXPECT_EQ(sink.rows[k - 1].armed, 1.0);
  EXPECT_EQ(sink.rows[k - 2].armed, 0.0);
  EXPECT_GT(sink.rows[k - 1].u_left, 0.5);  // leaning forward, falling forward: driven forward hard
  // The hand brought it there smoothly: the estimate followed the rate's ramp.
  EXPECT_NEAR(sink.rows[k - 1].theta_dot, 2.0, 0.3);

  o.initial_rate_radps = 60.0;
  EXPECT_THAT(option_error(o), HasSubstr("initial_rate_radps must be a finite rate with |rate| <= 50 rad/s"));
}

TEST(Scenario, TiltRecoveryReachesNinetyFivePercentOfThePhysicalBound) {
  // tools/recovery_bound.py config/seed.yaml --rates -2:2:1 (its own planar
  // model, RK4 at 1 ms): the largest tilt from which full righting duty held
  // from the release brings the body through upright, released turning at
  // theta_dot0 with the wheels at rest. Both shipped controllers recover 95 % of
  // it at every rate, and none recovers 3 % beyond it (the 3-D plant agrees with
  // the bound).
  const std::pair<double, double> bound[] = {{-2.0, 0.904}, {-1.0, 0.794}, {0.0, 0.678}, {1.0, 0.564}, {2.0, 0.450}};
  for (const ControllerKind kind : {ControllerKind::lqr, ControllerKind::pid}) {
    for (const auto& [rate, theta_max] : bound) {
      ScenarioOptions o;
      o.scenario = "tilt-recovery";
      o.controller = kind;
      o.initial_rate_radps = rate;
      o.initial_tilt_rad = 0.95 * theta_max;
      EXPECT_TRUE(run_scenario(o, nullptr)["recovered"].get<bool>()) << (kind == ControllerKind::lqr ? "lqr" : "pid") << " at " << rate << " rad/s";
      o.initial_tilt_rad = 1.03 * theta_max;
      EXPECT_FALSE(run_scenario(o, nullptr)["recovered"].get<bool>()) << (kind == ControllerKind::lqr ? "lqr" : "pid") << " at " << rate << " rad/s";
    }
  }
}

TEST(Scenario, StepScenariosRunWellPastTheSettlingTarget) {
  // Settling is the last time the signal leaves its band, so a run that ends
  // less than the report's 5 s after the step "settles" in time whatever it
  // does. Every step scenario with a settling target runs at least 3 s past it.
  for (const char* name : {"step-position", "step-velocity", "step-heading"}) {
    ScenarioOptions o;
    o.scenario = name;
    const nlohmann::json s = run_scenario(o, nullptr);
    const double after_step = s["duration_s"].get<double>() - s["event_time_s"].get<double>();
    EXPECT_GE(after_step, 5.0 + 3.0) << name;
    EXPECT_LE(s["stepinfo"]["settling_time_s"].get<double>(), 5.0) << name;
  }
}

TEST(Scenario, TiltRecoveryPushedAtTheRelease) {
  ScenarioOptions o;
  o.scenario = "tilt-recovery";
  o.initial_tilt_rad = 0.2;
  o.duration_s = 4.0;
  const nlohmann::json still = run_scenario(o, nullptr);
  EXPECT_FALSE(still.contains("impulse_ns"));
  const double still_max = still["safety_log"]["max_abs_true_theta_rad"].get<double>();
  o.impulse_ns = 0.3;  // forward, the way it leans: it leans further before it is caught
  const nlohmann::json pushed = run_scenario(o, nullptr);
  EXPECT_EQ(pushed["impulse_ns"].get<double>(), 0.3);
  EXPECT_GT(pushed["safety_log"]["max_abs_true_theta_rad"].get<double>(), still_max + 0.01);
  o.impulse_ns = -0.3;  // backwards: towards upright, the largest lean stays the release's
  const nlohmann::json back = run_scenario(o, nullptr);
  EXPECT_NEAR(back["safety_log"]["max_abs_true_theta_rad"].get<double>(), still_max, 1e-9);
  EXPECT_NE(back["final_truth"]["x"].get<double>(), still["final_truth"]["x"].get<double>());
}

}  // namespace
}  // namespace bb
