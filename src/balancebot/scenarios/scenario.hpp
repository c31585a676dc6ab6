#pragma once
/// @file scenario.hpp
/// Scenarios of `balancebot sim` (docs/commands.md): what only a simulator can
/// do — a fall, open-loop duty, a push, a tilt by hand, scheduled faults, the
/// motor bench and the bifilar pendulum, plant mismatch — each a set-up of the
/// simulator backend (sim/sim_backend.hpp) plus a mission of the runtime
/// (runtime/mission.hpp) run by the one tick loop (runtime/runtime.hpp). The
/// metrics are computed afterwards from the run's telemetry (analysis/run_metrics.hpp).
///
/// ## Adding a scenario
///  1. Write `bb::ScenarioOutcome run_mything(bb::ScenarioContext& ctx)` in a
///     .cpp of scenarios/, declared in its header. Typically:
///
///        bb::ScenarioOutcome run_mything(bb::ScenarioContext& ctx) {
///          bb::Simulator sim = bb::make_simulator(ctx);   // plant, seed, --fault events
///          sim.reset(bb::PlantState{});                   // upright at rest
///          bb::SimBackend backend(sim, ctx.dt_s(), bb::rc_script_hook(ctx.rc_script), ctx.options.realtime);
///          bb::HoldMission mission;                       // or a step, RC, waypoints
///          bb::HoldTracker hold(1.0);                     // a metric, fed each row
///          bb::RuntimeOptions ro = bb::make_runtime_options(ctx, [&](const bb::TelemetryRow& r) { hold.add(r); });
///          ro.startup.arm_at_s = 1.0;
///          bb::ScenarioOutcome out = bb::run_on_sim(ctx, backend, mission, ro);
///          out.metrics["my_metric"] = hold.result().max_displacement_m;  // merged into summary.json
///          return out;
///        }
///
///  2. Append ONE line to the table in scenarios/scenarios.cpp:
///        {"mything", "what it does", /*uses_controller=*/true, /*default_duration_s=*/10.0, run_mything},
///     Registration is explicit on purpose: static initialisers in a static
///     library are dropped by the linker.
///
/// ctx.config is what the controller believes (--config, --set, --controller);
/// ctx.plant is the simulated robot (--plant, --plant-set). Never give the
/// controller ctx.plant.

#include "balancebot/core/field_error.hpp"
#include "balancebot/hal/hal.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/io/telemetry.hpp"
#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/missions/input_files.hpp"
#include "balancebot/runtime/runtime.hpp"
#include "balancebot/sim/faults.hpp"
#include "balancebot/sim/sim_backend.hpp"
#include "balancebot/sim/simulator.hpp"
#include "balancebot/runtime/run_attachment.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// Every option of `balancebot sim` (docs/architecture.md), parsed but not yet checked.
struct ScenarioOptions {
  std::string scenario = "fall";              ///< --scenario NAME
  std::optional<ControllerKind> controller;   ///< --controller pid|lqr (default: control.controller)
  std::uint64_t seed = 1;                     ///< --seed N
  std::optional<double> duration_s;           ///< --duration S (default: until the task is done)
  std::string out_dir = "sim-out";            ///< --out DIR
  double initial_tilt_rad = 0.1;              ///< --initial-tilt RAD
  double initial_rate_radps = 0.0;            ///< --initial-rate RAD/S (fall, tilt-recovery: body rate at the release)
  std::optional<double> step;                 ///< --step VALUE (scenario-defined meaning)
  std::optional<double> impulse_ns;           ///< --impulse NS
  std::string rc_script;                      ///< --rc-script FILE
  double side_m = 1.0;                        ///< --side M (square)
  int laps = 1;                               ///< --laps N (square)
  std::string direction = "ccw";              ///< --direction ccw|cw (square)
  std::string waypoints_path;                 ///< --waypoints FILE (waypoints)
  bool force = false;                         ///< --force: run past the telemetry size limit (kRunTelemetryLimitBytes)
  /// Set (by a signal handler) to end the run at the next tick, as `run` does
  /// on Ctrl-C: the rows so far, a summary with "stopped_by_signal", the report.
  const std::atomic<bool>* stop = nullptr;
  bool mcap = false;                          ///< --mcap
  bool realtime = false;                      ///< --realtime: pace the loop to the wall clock (one tick per control period)
  std::string config_path;                    ///< --config FILE (controller's belief; empty = seed robot)
  std::vector<std::string> sets;              ///< --set k=v (controller's configuration; also the plant's without --plant)
  std::string plant_path;                     ///< --plant FILE (simulated robot)
  std::vector<std::string> plant_sets;        ///< --plant-set k=v (simulated robot only)
  std::vector<std::string> faults;            ///< --fault KIND@T[:DURATION[:VALUE]] (repeatable)
  double duty = 0.0;                          ///< --duty D (open-loop: duty on both wheels, forward +)
  double turn_duty = 0.0;                     ///< --turn-duty T (open-loop: right += T, left -= T)
  double after_fall_s = 0.0;                  ///< --after-fall S: keep running S after the body touches the ground
  /// --live [PORT] / --listen ADDR:PORT (needs --realtime): makes the ground station of the run from the
  /// controller's configuration and the output folder, composed by the command line (station/station.hpp
  /// attach_station); empty: none.
  std::function<std::unique_ptr<RunAttachment>(const Config& config, const std::string& out_dir)> live;
  /// The scenario-specific options given (kScenarioSpecificOptions, by field):
  /// each must be one the scenario uses (ScenarioInfo::options).
  std::vector<std::string> given_options;
  /// Called after every telemetry row with the row and the run's planned end
  /// time (the most it runs; a task may end it sooner): a progress display. Empty: none.
  std::function<void(const TelemetryRow& row, double end_s)> progress;
};

/// The options that only some scenarios read (ScenarioInfo::options), by
/// their ScenarioOptions fields; giving one to a scenario that does not read
/// it is an error naming the scenario.
inline constexpr std::string_view kScenarioSpecificOptions[] = {"initial_tilt_rad", "initial_rate_radps", "step",      "impulse_ns",
                                                                "duty",             "turn_duty",          "side_m",    "laps",
                                                                "direction",        "waypoints_path"};

/// Physical ranges of the scenario options: a value outside is a typing
/// slip (centimetres for metres) or a runaway, refused before the run.
inline constexpr double kMaxSideM = 10.0;        ///< --side: a square on a floor
inline constexpr int kMaxLaps = 100;             ///< --laps
inline constexpr double kMaxImpulseNs = 10.0;    ///< --impulse: ~10 m/s of a 1 kg body, far past any fall
/// The most telemetry a run may write without --force (2 GB of CSV: about
/// 6.4 simulated hours at 100 Hz) and the estimate behind it: 14 bytes per
/// column and row (13.4 measured on the seed robot's square).
inline constexpr double kRunTelemetryLimitBytes = 2e9;
inline constexpr double kTelemetryBytesPerField = 14.0;

/// The telemetry a run of `duration_s` at control period `dt_s` writes: rows
/// and estimated CSV bytes.
struct RunSize {
  double rows = 0.0;
  double bytes = 0.0;
};
RunSize estimate_run_size(double duration_s, double dt_s);

/// Thrown for options that are well-formed for the parser but wrong (exit 2).
/// The message names the options by their ScenarioOptions fields, written
/// {field} in its template (core/field_error.hpp): what() says
/// "side_m 20: must be at most 10 m ...", the command line renders it with its
/// flags ("--side 20: ..."), Python with its keywords.
struct ScenarioOptionError : FieldError {
  using FieldError::FieldError;
};

/// A simulator hook (SimBackend::Hook) that applies an RC script (missions/input_files.hpp; empty script: no hook).
SimBackend::Hook rc_script_hook(std::vector<RcScriptLine> script);

/// Everything a scenario function gets.
struct ScenarioContext {
  const ScenarioOptions& options;
  Config config;                  ///< what the controller believes
  Config plant;                   ///< the simulated robot
  std::vector<FaultEvent> faults; ///< parsed --fault events (already checked against the run's length)
  TelemetrySink* sink = nullptr;  ///< where rows go; nullptr = nowhere (tests, benchmarks)
  double default_duration_s = 10.0;
  std::vector<RcScriptLine> rc_script;  ///< --rc-script, loaded
  /// --waypoints, loaded and checked with the other options (scenario
  /// waypoints), so a bad file is refused before the output folder is touched.
  std::vector<Waypoint> waypoints{};
  ArmRequests* requests = nullptr;      ///< arm/disarm from a ground station (--live), else null
  LiveControl* live = nullptr;          ///< mission, driving and tuning from a ground station (--live), else null
  /// --duration if given, else the scenario's default.
  [[nodiscard]] double duration_s() const { return options.duration_s.value_or(default_duration_s); }
  [[nodiscard]] double dt_s() const { return config.control.dt_s; }
};

/// A Simulator of ctx.plant with the run's seed and control period and
/// ctx.faults scheduled.
Simulator make_simulator(const ScenarioContext& ctx);
/// RuntimeOptions of the run: control period, ctx.duration_s(), stop on fall (after --after-fall),
/// the `runtime` section, ctx.sink and `observe` (each row, for the metrics; may be empty).
RuntimeOptions make_runtime_options(const ScenarioContext& ctx, std::function<void(const TelemetryRow&)> observe);

/// |true pitch| beyond which no fall can be stopped: the body counts as down
/// (as when it lies on the ground) for the "motors driven while down" count.
inline constexpr double kBodyDownAngleRad = 1.35;

/// The safety layer's record of a run, from its telemetry rows (summary.json
/// "safety_log"; docs/safety.md).
struct SafetyLog {
  struct Event {
    double t_s = 0.0;
    std::int64_t tick = 0;
    int mode = 0;
    int reason = 0;
  };
  struct Detection {
    double t_s = 0.0;
    std::int64_t tick = 0;
    int reason = 0;  ///< SafetyReason code
  };
  std::vector<Event> events;           ///< every change of (mode, reason)
  std::vector<Detection> detections;   ///< the first tick each detector saw its fault
  std::int64_t driven_while_down_ticks = 0;  ///< body down (lying or |theta| > kBodyDownAngleRad) with a duty != 0
  std::int64_t down_ticks = 0;         ///< ticks with the body down
  double max_abs_theta_rad = 0.0;      ///< true pitch
  double tip_angle_rad = 0.85;         ///< control.limits.tip_angle_rad (set by run_on_sim)
  std::int64_t true_tip_tick = -1;     ///< first tick with |true pitch| > tip_angle_rad (-1: none)
  std::int64_t imu_bridged_ticks = 0;  ///< ticks whose IMU reading the model bridged (warn bit kWarnImuBridged)
  /// Adds one telemetry row.
  void observe(const TelemetryRow& row, std::int64_t tick);
  [[nodiscard]] nlohmann::json to_json(const std::vector<FaultEvent>& faults, double dt_s) const;
};

/// What a scenario function returns: the run and the scenario's own metrics
/// (top-level keys merged into summary.json after base_summary's).
struct ScenarioOutcome {
  RunResult run;
  double fall_time_s = __builtin_nan("");  ///< when the body touched the ground (NaN: it did not)
  nlohmann::json metrics = nlohmann::json::object();
  SafetyLog safety;                        ///< filled by run_on_sim
};

/// run_mission() with the controller of ctx.config on `backend`, then the
/// simulator's fall time; the rows pass through a SafetyLog on their way to the sink.
/// @throws as make_control_constants and run_mission.
ScenarioOutcome run_on_sim(const ScenarioContext& ctx, SimBackend& backend, Mission& mission, const RuntimeOptions& options);

/// The summary.json fields every run has: scenario, controller, seed,
/// duration_s, ticks, fell, fall_time_s, final_truth, faults, safety_log, ...
nlohmann::json base_summary(const ScenarioContext& ctx, const ScenarioOutcome& out, bool uses_controller);

using ScenarioFn = ScenarioOutcome (*)(ScenarioContext& ctx);

struct ScenarioInfo {
  std::string_view name;
  std::string_view description;      ///< a field template (core/field_error.hpp): its options as {field}
  bool uses_controller = false;      ///< false: summary.json says controller "none"
  double default_duration_s = 10.0;  ///< length without --duration (the longest a task may take)
  ScenarioFn run = nullptr;
  std::string_view options;          ///< the kScenarioSpecificOptions fields it reads, space-separated ("" = none)
  double step_limit = 0.0;           ///< with --step: the largest |step| that is physical, in step_unit
  std::string_view step_unit;        ///< --step's unit ("rad", "m", "m/s")
};

/// The registry (table in scenarios/scenarios.cpp).
const std::vector<ScenarioInfo>& scenarios();
/// nullptr for an unknown name.
const ScenarioInfo* find_scenario(std::string_view name);

/// Every option of `scenario` that it does not read among `given` (scenario-specific
/// options, kScenarioSpecificOptions fields) is an error:
/// "side_m: scenario balance does not use it (used by square)".
/// @throws ScenarioOptionError
void check_scenario_options(const ScenarioInfo& scenario, const std::vector<std::string>& given);

/// Loads both configurations, checks the options and builds the context
/// (sink left null).
/// @throws ScenarioOptionError for bad options (unknown scenario, an option the
///         scenario does not use, negative duration, a fault outside the run, ...), ConfigError for a bad
///         configuration or plant override (--plant-set issues are named so).
ScenarioContext make_context(const ScenarioOptions& options);

/// Runs a scenario end to end: context, DIR/telemetry.csv, DIR/summary.json.
/// Returns the summary.
/// @throws as make_context; std::runtime_error when the output cannot be written.
nlohmann::json run_scenario(const ScenarioOptions& options);

/// The rows a run writes to DIR/telemetry.csv, kept in memory for its report
/// (so that the report need not read the file back: io/telemetry_keeper.hpp).
struct KeptTelemetry {
  std::size_t max_rows = 0;         ///< the most rows kept (the report's, kReportMaxRows)
  std::optional<TelemetryLog> log;  ///< set by run_scenario when the run wrote at most max_rows and dropped none
};

/// run_scenario, keeping the rows in `keep` as well.
nlohmann::json run_scenario(const ScenarioOptions& options, KeptTelemetry& keep);

/// Runs a scenario into `sink` (may be nullptr) without touching files.
nlohmann::json run_scenario(const ScenarioOptions& options, TelemetrySink* sink);


}  // namespace bb
