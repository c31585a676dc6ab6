#pragma once
/// @file scenario.hpp
/// Scenarios of `balancebot sim` (DESIGN.md): a registry of named runs, the
/// options every run takes, and the runner loop that ties a Simulator, a
/// control loop and the telemetry together.
///
/// ## The runner loop (run_loop), once per control tick k, t = k dt
///  1. `sample = sim.sample()`; the row gets `t`, the sensor columns (enc_*,
///     gyro_*, accel_*, battery_v), the ground truth (true_*) and `fault`;
///  2. `cmd = loop.step(sample, row)`: the control step fills its own columns
///     (estimates theta..psi, mode, armed, reason, ref_*) and returns the command;
///  3. `sim.command(cmd)`; the row gets u_left/u_right (the duty sent: 0 when
///     the motors are disabled); the row goes to the TelemetrySink;
///  4. `sim.advance(dt)`.
/// It stops after the tick at which the duration is reached, `loop.done()`
/// says the task is finished, or (RunSpec::stop_on_fall) one tick after the
/// body touched the ground.
///
/// ## Adding a scenario (issues 4-7)
///  1. Write `bb::ScenarioOutcome run_mything(bb::ScenarioContext& ctx)` in
///     your own .cpp (any layer), declared in your header. Typically:
///
///        bb::ScenarioOutcome run_mything(bb::ScenarioContext& ctx) {
///          bb::Simulator sim = bb::make_simulator(ctx);   // plant, seed, --fault events
///          bb::PlantState init;                           // upright at rest
///          sim.reset(init);
///          MyLoop loop(ctx.config);                       // : bb::ControlLoop
///          bb::RunSpec spec = bb::make_run_spec(ctx);     // --duration (or default), --rc-script
///          bb::ScenarioOutcome out;
///          out.run = bb::run_loop(sim, loop, ctx, spec);
///          out.metrics["my_metric"] = ...;                // merged into summary.json
///          return out;
///        }
///
///  2. Append ONE line to the table in sim/scenarios.cpp (and include your
///     header there):
///        {"mything", "what it does", /*uses_controller=*/true, /*default_duration_s=*/10.0, run_mything},
///     Registration is explicit on purpose: static initialisers in a static
///     library are dropped by the linker.
///
/// ## Plugging in the control step
/// The control step (a plain function of config, state, sample, reference)
/// is wrapped in a ControlLoop that owns its state structs:
///
///     class BalanceLoop final : public bb::ControlLoop {
///      public:
///       explicit BalanceLoop(const bb::Config& c) : cfg_(c) {}
///       bb::ActuatorCommand step(const bb::SensorSample& s, bb::TelemetryRow& row) override {
///         const auto out = bb::control_step(cfg_, state_, s, ref_);   // issue 4's function
///         row.theta = out.theta; ...                                  // estimate/mode/ref columns
///         return out.command;
///       }
///      private:
///       bb::Config cfg_; bb::ControlState state_; bb::Reference ref_;
///     };
///
/// ctx.config is what the controller believes (--config, --set, --controller);
/// ctx.plant is the simulated robot (--plant, --plant-set). Never give the
/// control loop ctx.plant.

#include "balancebot/hal/hal.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/io/telemetry.hpp"
#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/sim/faults.hpp"
#include "balancebot/sim/simulator.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// Every option of `balancebot sim` (DESIGN.md), parsed but not yet checked.
struct ScenarioOptions {
  std::string scenario = "fall";              ///< --scenario NAME
  std::optional<ControllerKind> controller;   ///< --controller pid|lqr (default: control.controller)
  std::uint64_t seed = 1;                     ///< --seed N
  std::optional<double> duration_s;           ///< --duration S (default: until the task is done)
  std::string out_dir = "sim-out";            ///< --out DIR
  double initial_tilt_rad = 0.1;              ///< --initial-tilt RAD
  std::optional<double> step;                 ///< --step VALUE (scenario-defined meaning)
  std::optional<double> impulse_ns;           ///< --impulse NS
  std::string rc_script;                      ///< --rc-script FILE
  double side_m = 1.0;                        ///< --side M (square)
  int laps = 1;                               ///< --laps N (square)
  std::string direction = "ccw";              ///< --direction ccw|cw (square)
  bool mcap = false;                          ///< --mcap
  bool realtime = false;                      ///< --realtime: pace the loop to the wall clock (one tick per control period)
  std::string config_path;                    ///< --config FILE (controller's belief; empty = seed robot)
  std::vector<std::string> sets;              ///< --set k=v (controller's configuration; also the plant's without --plant)
  std::string plant_path;                     ///< --plant FILE (simulated robot)
  std::vector<std::string> plant_sets;        ///< --plant-set k=v (simulated robot only)
  std::vector<std::string> faults;            ///< --fault KIND@T[:DURATION[:VALUE]] (repeatable)
  double duty = 0.0;                          ///< --duty D (open-loop: duty on both wheels, forward +)
  double turn_duty = 0.0;                     ///< --turn-duty T (open-loop: right += T, left -= T)
};

/// Thrown for options that are well-formed for the parser but wrong (exit 2).
struct ScenarioOptionError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// RC script (--rc-script FILE): text lines `t ch0 ch1 ch2 ch3 ch4 ch5 [valid]`
/// or the short form `t,throttle,turn[,arm]` (channels in [-1, 1], link valid;
/// a first line naming the columns is skipped) (whitespace or commas; '#' starts
/// a comment), times increasing; channels hold from each line's time until the
/// next (valid defaults to 1).
struct RcScriptLine {
  double t_s = 0.0;
  std::array<double, kRcChannels> channels{};
  bool valid = true;
};
/// @throws ScenarioOptionError naming the file, line and reason.
std::vector<RcScriptLine> load_rc_script(const std::string& path);
/// A before_tick hook that applies `script` (empty script: no-op hook).
std::function<void(Simulator&, double)> rc_script_hook(std::vector<RcScriptLine> script);

/// Everything a scenario function gets.
struct ScenarioContext {
  const ScenarioOptions& options;
  Config config;                  ///< what the controller believes
  Config plant;                   ///< the simulated robot
  std::vector<FaultEvent> faults; ///< parsed --fault events (already checked against the run's length)
  TelemetrySink* sink = nullptr;  ///< where rows go; nullptr = nowhere (tests, benchmarks)
  double default_duration_s = 10.0;
  std::vector<RcScriptLine> rc_script;  ///< --rc-script, loaded
  /// --duration if given, else the scenario's default.
  [[nodiscard]] double duration_s() const { return options.duration_s.value_or(default_duration_s); }
  [[nodiscard]] double dt_s() const { return config.control.dt_s; }
};

/// The control step as the runner sees it.
class ControlLoop {
 public:
  virtual ~ControlLoop() = default;
  /// One tick: fill this loop's telemetry columns of `row` and return the command.
  virtual ActuatorCommand step(const SensorSample& sample, TelemetryRow& row) = 0;
  /// True when the scenario's task is finished (the run stops after this tick).
  virtual bool done(const SensorSample& /*sample*/, const GroundTruth& /*truth*/) { return false; }
};

/// A loop that sends a fixed command (motors off by default).
class FixedCommandLoop final : public ControlLoop {
 public:
  explicit FixedCommandLoop(ActuatorCommand cmd = {}) : cmd_(cmd) {}
  ActuatorCommand step(const SensorSample&, TelemetryRow&) override { return cmd_; }

 private:
  ActuatorCommand cmd_;
};

struct RunSpec {
  double duration_s = 10.0;   ///< stop once t reaches this
  bool stop_on_fall = true;   ///< stop one tick after the body touched the ground
  /// Called at the start of every tick, before sample() (scenario events, RC scripts).
  std::function<void(Simulator&, double t_s)> before_tick;
};

struct RunResult {
  double end_time_s = 0.0;   ///< time of the last row
  std::int64_t ticks = 0;    ///< rows written
  bool fell = false;
  double fall_time_s = __builtin_nan("");
  GroundTruth final_truth;
  std::uint32_t faults_seen = 0;  ///< OR of every tick's fault mask
};

/// The runner loop (see the file comment).
RunResult run_loop(Simulator& sim, ControlLoop& loop, TelemetrySink* sink, const RunSpec& spec, double dt_s);
/// Same with ctx's sink and control period.
RunResult run_loop(Simulator& sim, ControlLoop& loop, const ScenarioContext& ctx, const RunSpec& spec);

/// A Simulator of ctx.plant with the run's seed and control period and
/// ctx.faults scheduled.
Simulator make_simulator(const ScenarioContext& ctx);
/// RunSpec with ctx.duration_s(), stop_on_fall and the --rc-script hook.
RunSpec make_run_spec(const ScenarioContext& ctx);

/// The summary.json fields every run has: scenario, controller, seed,
/// duration_s, ticks, fell, fall_time_s, final_truth, faults, ...
nlohmann::json base_summary(const ScenarioContext& ctx, const RunResult& r, bool uses_controller);

/// What a scenario function returns: the run and the scenario's own metrics
/// (top-level keys merged into summary.json after base_summary's).
struct ScenarioOutcome {
  RunResult run;
  nlohmann::json metrics = nlohmann::json::object();
};

using ScenarioFn = ScenarioOutcome (*)(ScenarioContext& ctx);

struct ScenarioInfo {
  std::string_view name;
  std::string_view description;
  bool uses_controller = false;      ///< false: summary.json says controller "none"
  double default_duration_s = 10.0;  ///< length without --duration (the longest a task may take)
  ScenarioFn run = nullptr;
};

/// The registry (table in sim/scenarios.cpp).
const std::vector<ScenarioInfo>& scenarios();
/// nullptr for an unknown name.
const ScenarioInfo* find_scenario(std::string_view name);

/// Loads both configurations, checks the options and builds the context
/// (sink left null).
/// @throws ScenarioOptionError for bad options (unknown scenario, negative
///         duration, a fault outside the run, ...), ConfigError for a bad
///         configuration or plant override (--plant-set issues are named so).
ScenarioContext make_context(const ScenarioOptions& options);

/// Runs a scenario end to end: context, DIR/telemetry.csv, DIR/summary.json.
/// Returns the summary.
/// @throws as make_context; std::runtime_error when the output cannot be written.
nlohmann::json run_scenario(const ScenarioOptions& options);

/// Runs a scenario into `sink` (may be nullptr) without touching files.
nlohmann::json run_scenario(const ScenarioOptions& options, TelemetrySink* sink);

/// Names of ControllerKind ("pid", "lqr").
std::string_view controller_name(ControllerKind kind);

}  // namespace bb
