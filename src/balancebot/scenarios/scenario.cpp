#include "balancebot/scenarios/scenario.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/core/suggest.hpp"
#include "balancebot/core/text.hpp"

#include "balancebot/io/telemetry_keeper.hpp"
#include "balancebot/io/telemetry_writer.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bb {

const ScenarioInfo* find_scenario(std::string_view name) {
  for (const auto& s : scenarios())
    if (s.name == name) return &s;
  return nullptr;
}


SimBackend::Hook rc_script_hook(std::vector<RcScriptLine> script) {
  if (script.empty()) return {};
  return [script = std::move(script), idx = std::size_t{0}](Simulator& sim, double t) mutable {
    bool changed = false;
    while (idx < script.size() && script[idx].t_s <= t + 1e-9) {
      ++idx;
      changed = true;
    }
    if (changed) sim.set_rc(script[idx - 1].channels, script[idx - 1].valid);
  };
}

Simulator make_simulator(const ScenarioContext& ctx) {
  SimOptions o;
  o.seed = ctx.options.seed;
  o.control_dt_s = ctx.dt_s();
  Simulator sim(plant_config(ctx.plant), o);
  for (const auto& f : ctx.faults) sim.schedule(f);
  return sim;
}

RuntimeOptions make_runtime_options(const ScenarioContext& ctx, std::function<void(const TelemetryRow&)> observe) {
  RuntimeOptions ro;
  ro.dt_s = ctx.dt_s();
  ro.duration_s = ctx.duration_s();
  ro.stop_on_fall = true;
  ro.stop = ctx.options.stop;
  ro.after_fall_s = ctx.options.after_fall_s;
  ro.params = ctx.config.runtime;
  ro.sink = ctx.sink;
  ro.observe = std::move(observe);
  ro.requests = ctx.requests;
  ro.live = ctx.live;
  return ro;
}

namespace {

/// Passes rows on to the run's sink, keeping the safety log.
class SafetyLogSink final : public TelemetrySink {
 public:
  SafetyLogSink(SafetyLog& log, TelemetrySink* next, const std::function<void(const TelemetryRow&, double)>& progress, double end_s)
      : log_(log), next_(next), progress_(progress), end_s_(end_s) {}
  void write(const TelemetryRow& row) override {
    log_.observe(row, tick_++);
    if (next_) next_->write(row);
    if (progress_) progress_(row, end_s_);
  }
  void flush() override {
    if (next_) next_->flush();
  }
  void close() override {
    if (next_) next_->close();
  }

 private:
  SafetyLog& log_;
  TelemetrySink* next_;
  const std::function<void(const TelemetryRow&, double)>& progress_;
  double end_s_;
  std::int64_t tick_ = 0;
};

}  // namespace

void SafetyLog::observe(const TelemetryRow& row, std::int64_t tick) {
  if (std::isfinite(row.mode) && std::isfinite(row.reason)) {
    const int m = static_cast<int>(row.mode), r = static_cast<int>(row.reason);
    if (events.empty() || events.back().mode != m || events.back().reason != r) events.push_back({row.t, tick, m, r});
  }
  if (std::isfinite(row.detected) && row.detected > 0.0) {
    const auto mask = static_cast<std::uint32_t>(row.detected);
    for (int r = 0; r < kSafetyReasonCount; ++r) {
      if (!(mask & reason_bit(static_cast<SafetyReason>(r)))) continue;
      const bool seen = std::any_of(detections.begin(), detections.end(), [r](const Detection& d) { return d.reason == r; });
      if (!seen) detections.push_back({row.t, tick, r});
    }
  }
  if (std::isfinite(row.warn) && (static_cast<unsigned>(row.warn) & kWarnImuBridged)) ++imu_bridged_ticks;
  if (std::isfinite(row.true_theta)) {
    max_abs_theta_rad = std::max(max_abs_theta_rad, std::abs(row.true_theta));
    if (true_tip_tick < 0 && std::abs(row.true_theta) > tip_angle_rad) true_tip_tick = tick;
    const bool down = row.true_fallen > 0.5 || std::abs(row.true_theta) > kBodyDownAngleRad;
    if (down) {
      ++down_ticks;
      const bool driven = (std::isfinite(row.u_left) && row.u_left != 0.0) || (std::isfinite(row.u_right) && row.u_right != 0.0);
      if (driven) ++driven_while_down_ticks;
    }
  }
}

nlohmann::json SafetyLog::to_json(const std::vector<FaultEvent>& faults, double dt_s) const {
  nlohmann::json ev = nlohmann::json::array();
  for (const Event& e : events)
    ev.push_back({{"t_s", e.t_s},
                  {"tick", e.tick},
                  {"mode", to_string(static_cast<SafetyMode>(e.mode))},
                  {"reason", to_string(static_cast<SafetyReason>(e.reason))}});
  // Latency: ticks from the first fault's start (its first tick) to the detection.
  double first_fault = std::nan("");
  for (const FaultEvent& f : faults)
    if (!(first_fault <= f.start_s)) first_fault = f.start_s;
  nlohmann::json det = nlohmann::json::array();
  for (const Detection& d : detections) {
    nlohmann::json j = {{"reason", to_string(static_cast<SafetyReason>(d.reason))}, {"t_s", d.t_s}, {"tick", d.tick}};
    if (d.reason == static_cast<int>(SafetyReason::tip_over) && true_tip_tick >= 0)
      j["latency_ticks"] = d.tick - true_tip_tick;  // from the true pitch passing the tip angle
    else if (std::isfinite(first_fault) && d.t_s >= first_fault - 1e-9)
      j["latency_ticks"] = static_cast<std::int64_t>(std::llround((d.t_s - first_fault) / dt_s));
    det.push_back(j);
  }
  nlohmann::json j = {{"events", ev},
                      {"detections", det},
                      {"motors_driven_while_down_ticks", driven_while_down_ticks},
                      {"down_ticks", down_ticks},
                      {"max_abs_true_theta_rad", max_abs_theta_rad},
                      {"true_tip_tick", true_tip_tick}};
  if (imu_bridged_ticks > 0) j["imu_bridged_ticks"] = imu_bridged_ticks;  // only then: a run's log otherwise has no such key
  return j;
}

ScenarioOutcome run_on_sim(const ScenarioContext& ctx, SimBackend& backend, Mission& mission, const RuntimeOptions& options) {
  const ControlConstants constants = make_control_constants(ctx.config);
  ScenarioOutcome out;
  RuntimeOptions o = options;
  out.safety.tip_angle_rad = ctx.config.control.limits.tip_angle_rad;
  SafetyLogSink log_sink(out.safety, options.sink, ctx.options.progress, options.duration_s);
  o.sink = &log_sink;
  out.run = run_mission(backend, mission, constants, o);
  out.fall_time_s = backend.simulator().fall_time_s();
  return out;
}

nlohmann::json base_summary(const ScenarioContext& ctx, const ScenarioOutcome& out, bool uses_controller) {
  const RunResult& r = out.run;
  const GroundTruth g = r.final_truth.value_or(GroundTruth{});
  nlohmann::json j;
  j["scenario"] = ctx.options.scenario;
  j["controller"] = uses_controller ? std::string(to_string(ctx.config.control.controller)) : std::string("none");
  j["seed"] = ctx.options.seed;
  j["duration_s"] = r.end_time_s;
  j["ticks"] = r.ticks;
  j["control_dt_s"] = ctx.dt_s();
  j["physics_rate_hz"] = ctx.plant.sim.physics_rate_hz;
  j["fell"] = r.fell;
  if (r.diverged) j["physics_diverged"] = true;  // only then: a run's summary otherwise has no such key
  if (r.stopped) j["stopped_by_signal"] = true;  // Ctrl-C or SIGTERM (ScenarioOptions::stop)
  j["fall_time_s"] = std::isfinite(out.fall_time_s) ? nlohmann::json(out.fall_time_s) : nlohmann::json(nullptr);
  j["final_truth"] = {{"x", g.x_m}, {"y", g.y_m}, {"psi", g.psi_rad}, {"theta", g.theta_rad}, {"phi", g.phi_rad}};
  nlohmann::json faults = nlohmann::json::array();
  for (const auto& f : ctx.faults)
    faults.push_back({{"kind", std::string(fault_name(f.kind))},
                      {"start_s", f.start_s},
                      {"duration_s", f.duration_s},
                      {"value", f.value},
                      {"bit", static_cast<int>(f.kind)}});
  j["faults"] = faults;
  j["faults_seen_mask"] = r.faults_seen;
  j["plant_differs"] = !ctx.options.plant_path.empty() || !ctx.options.plant_sets.empty();
  j["deadline"] = {{"overruns", r.overruns}, {"max_tick_duration_s", r.max_tick_duration_s}};
  if (uses_controller) j["safety_log"] = out.safety.to_json(ctx.faults, ctx.dt_s());
  return j;
}

namespace {

Config load_plant(const ScenarioOptions& o) { return load_plant_config(o.config_path, o.sets, o.plant_path, o.plant_sets); }

/// "2 GB", "87.6 TB": a size for a message, 3 significant digits.
std::string byte_text(double bytes) {
  const char* units[] = {"B", "kB", "MB", "GB", "TB", "PB"};
  int u = 0;
  while (bytes >= 1000.0 && u < 5) {
    bytes /= 1000.0;
    ++u;
  }
  return num_text(bytes, 3) + " " + units[u];
}

/// `field`: the option's ScenarioOptions field, as it stands in a message ({field}).
void check_number(double x, const char* field, bool positive) {
  if (!std::isfinite(x)) throw ScenarioOptionError("{" + std::string(field) + "} must be a finite number");
  if (positive && !(x > 0.0)) throw ScenarioOptionError("{" + std::string(field) + "} must be > 0, got " + num_text(x));
}

bool reads_option(const ScenarioInfo& s, std::string_view option) {
  std::string_view list = s.options;
  while (!list.empty()) {
    const auto sp = list.find(' ');
    if (list.substr(0, sp) == option) return true;
    if (sp == std::string_view::npos) break;
    list.remove_prefix(sp + 1);
  }
  return false;
}

}  // namespace

RunSize estimate_run_size(double duration_s, double dt_s) {
  RunSize s;
  s.rows = std::floor(duration_s / dt_s) + 1.0;
  s.bytes = s.rows * static_cast<double>(kTelemetryColumnCount) * kTelemetryBytesPerField;
  return s;
}

void check_scenario_options(const ScenarioInfo& scenario, const std::vector<std::string>& given) {
  for (const auto& option : given) {
    if (reads_option(scenario, option)) continue;
    std::string users;
    for (const auto& s : scenarios())
      if (reads_option(s, option)) users += (users.empty() ? "" : ", ") + std::string(s.name);
    throw ScenarioOptionError("{" + field_literal(option) + "}: scenario " + std::string(scenario.name) + " does not use it" +
                              (users.empty() ? std::string() : " (used by " + users + ")"));
  }
}

ScenarioContext make_context(const ScenarioOptions& o) {
  const ScenarioInfo* info = find_scenario(o.scenario);
  if (!info) {
    std::string names;
    std::vector<std::string> list;
    for (const auto& s : scenarios()) {
      names += (names.empty() ? "" : ", ") + std::string(s.name);
      list.emplace_back(s.name);
    }
    throw ScenarioOptionError("{scenario} " + field_literal(o.scenario) + ": unknown scenario" + field_literal(did_you_mean(o.scenario, list)) +
                              "; known: " + names);
  }
  check_scenario_options(*info, o.given_options);
  if (o.live && !o.realtime)
    throw ScenarioOptionError("{live} needs {realtime} (the ground station watches a loop paced to the wall clock)");
  if (o.live && !info->uses_controller)
    throw ScenarioOptionError("{live}: scenario " + field_literal(o.scenario) + " runs no controller; use a controlled scenario (hold, square, ...)");
  if (o.duration_s) {
    if (!std::isfinite(*o.duration_s) || *o.duration_s < 0.0)
      throw ScenarioOptionError("{duration_s} must be a non-negative number of seconds, got " + num_text(*o.duration_s));
  }
  if (!std::isfinite(o.initial_tilt_rad) || std::abs(o.initial_tilt_rad) >= 1.5)
    throw ScenarioOptionError("{initial_tilt_rad} must be a finite angle with |tilt| < 1.5 rad, got " + num_text(o.initial_tilt_rad));
  if (!std::isfinite(o.initial_rate_radps) || std::abs(o.initial_rate_radps) > 50.0)
    throw ScenarioOptionError("{initial_rate_radps} must be a finite rate with |rate| <= 50 rad/s, got " + num_text(o.initial_rate_radps));
  if (o.impulse_ns) {
    check_number(*o.impulse_ns, "impulse_ns", false);
    if (std::abs(*o.impulse_ns) > kMaxImpulseNs)
      throw ScenarioOptionError("{impulse_ns} " + num_text(*o.impulse_ns) + ": must be at most " + num_text(kMaxImpulseNs) +
                                " N s in size (a push of 0.2 N s is firm; 10 N s throws a 1 kg robot at 10 m/s)");
  }
  if (o.step) {
    check_number(*o.step, "step", false);
    if (info->step_limit > 0.0 && std::abs(*o.step) > info->step_limit)
      throw ScenarioOptionError("{step} " + num_text(*o.step) + ": scenario " + field_literal(o.scenario) + " takes a step of at most " +
                                num_text(info->step_limit) + " " + std::string(info->step_unit) + " in size");
  }
  check_number(o.side_m, "side_m", true);
  if (o.side_m > kMaxSideM)
    throw ScenarioOptionError("{side_m} " + num_text(o.side_m) + ": must be at most " + num_text(kMaxSideM) +
                              " m (the side is in metres: {side_m} 1 is a 1 m square)");
  if (o.laps < 1 || o.laps > kMaxLaps)
    throw ScenarioOptionError("{laps} must be in [1, " + std::to_string(kMaxLaps) + "], got " + std::to_string(o.laps));
  if (o.direction != "ccw" && o.direction != "cw")
    throw ScenarioOptionError("{direction} must be ccw or cw, got '" + field_literal(o.direction) + "'");
  if (!std::isfinite(o.duty) || std::abs(o.duty) > 1.0) throw ScenarioOptionError("{duty} must be in [-1, 1]");
  if (!std::isfinite(o.turn_duty) || std::abs(o.turn_duty) > 1.0) throw ScenarioOptionError("{turn_duty} must be in [-1, 1]");
  if (!std::isfinite(o.after_fall_s) || o.after_fall_s < 0.0 || o.after_fall_s > kFaultMaxTimeS)
    throw ScenarioOptionError("{after_fall_s} must be a number of seconds in [0, 1e6], got " + num_text(o.after_fall_s));

  Config cfg = load_config(o.config_path, o.sets);
  if (o.controller) cfg.control.controller = *o.controller;
  Config plant = load_plant(o);
  if (plant.robot.com_height_m <= 0.0) throw ScenarioOptionError("plant: robot.com_height_m must be > 0");

  ScenarioContext ctx{o, std::move(cfg), std::move(plant), {}, nullptr, info->default_duration_s, {}};
  const double run_end = ctx.duration_s();
  const RunSize size = estimate_run_size(run_end + o.after_fall_s, ctx.dt_s());
  if (size.bytes > kRunTelemetryLimitBytes && !o.force)
    throw ScenarioOptionError("{duration_s} " + num_text(run_end) + ": the run would write about " + byte_text(size.bytes) +
                              " of telemetry (" + num_text(size.rows, 3) + " rows), over the limit of " +
                              byte_text(kRunTelemetryLimitBytes) + "; give a shorter {duration_s}, or {force}");
  for (const auto& text : o.faults) {
    FaultEvent e;
    try {
      e = parse_fault(text);
    } catch (const std::invalid_argument& err) {
      throw ScenarioOptionError("{faults} " + field_literal(err.what()));
    }
    if (e.start_s > run_end)
      throw ScenarioOptionError("{faults} " + field_literal(text) + ": starts at " + num_text(e.start_s) + " s, after the end of the run (" +
                                num_text(run_end) + " s)");
    ctx.faults.push_back(e);
  }
  if (!o.rc_script.empty()) {
    try {
      ctx.rc_script = load_rc_script(o.rc_script);
    } catch (const InputFileError& e) {
      throw ScenarioOptionError("{rc_script} " + field_literal(e.what()));
    }
  }
  if (info->name == "waypoints") {
    if (o.waypoints_path.empty())
      throw ScenarioOptionError("{waypoints_path} FILE is required (CSV lines x_m,y_m[,heading_rad] or a YAML list)");
    try {
      ctx.waypoints = load_waypoints(o.waypoints_path);
    } catch (const InputFileError& e) {
      throw ScenarioOptionError("{waypoints_path} " + field_literal(e.what()));
    }
  }
  return ctx;
}

nlohmann::json run_scenario(const ScenarioOptions& options, TelemetrySink* sink) {
  ScenarioContext ctx = make_context(options);
  ctx.sink = sink;
  const ScenarioInfo* info = find_scenario(options.scenario);
  const ScenarioOutcome out = info->run(ctx);
  nlohmann::json summary = base_summary(ctx, out, info->uses_controller);
  for (const auto& [k, v] : out.metrics.items()) summary[k] = v;
  return summary;
}

namespace {

/// Refuses a run whose telemetry would not fit on the disk of `dir` (or of
/// its nearest existing parent).
void check_free_space(const std::string& dir, double bytes) {
  std::filesystem::path at = std::filesystem::absolute(dir);
  std::error_code ec;
  while (!std::filesystem::exists(at, ec) && at.has_parent_path() && at != at.parent_path()) at = at.parent_path();
  const std::filesystem::space_info s = std::filesystem::space(at, ec);
  if (ec) return;  // unknown: the writer reports a full disk when it meets one
  if (bytes > static_cast<double>(s.available))
    throw std::runtime_error("the run would write about " + byte_text(bytes) + " of telemetry to " + dir + ", and only " +
                             byte_text(static_cast<double>(s.available)) + " are free there");
}

}  // namespace

nlohmann::json run_scenario(const ScenarioOptions& options) {
  KeptTelemetry none;
  return run_scenario(options, none);
}

nlohmann::json run_scenario(const ScenarioOptions& options, KeptTelemetry& keep) {
  keep.log.reset();
  ScenarioContext ctx = make_context(options);
  const ScenarioInfo* info = find_scenario(options.scenario);
  std::error_code ec;
  const RunSize size = estimate_run_size(ctx.duration_s() + options.after_fall_s, ctx.dt_s());
  check_free_space(options.out_dir, size.bytes);
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) throw std::runtime_error("cannot create the output directory " + options.out_dir + ": " + ec.message());
  // Every check has passed: the new run replaces the old one from here on. The
  // old run's summary, report and MCAP file go first, so that a run killed
  // before its end (SIGKILL, a crash) leaves its own telemetry and
  // configuration alone in the folder, as in a new one, never beside another
  // run's summary.
  for (const char* stale : {"summary.json", "report.html", "telemetry.mcap"}) {
    std::filesystem::remove(std::filesystem::path(options.out_dir) / stale, ec);
    if (ec) throw std::runtime_error("cannot replace the previous run in " + options.out_dir + ": " + ec.message());
  }
  const std::string csv_path = (std::filesystem::path(options.out_dir) / "telemetry.csv").string();
  // The configuration beside the telemetry, so the run can be re-reported.
  const std::string config_path = (std::filesystem::path(options.out_dir) / "config.yaml").string();
  write_file_atomically(config_path, dump_config_yaml(ctx.config));
  nlohmann::json summary;
  {
    // Rows leave the control loop through a ring drained by a writer thread
    // (crash-safe, see io/telemetry_writer.hpp). Faster than real time every
    // row is kept (write() waits for room); paced to the wall clock the loop
    // never waits and a full ring drops rows, counted in the summary.
    AsyncTelemetryOptions wopt;
    wopt.overflow = options.realtime ? AsyncTelemetryOptions::Overflow::drop : AsyncTelemetryOptions::Overflow::wait;
    AsyncTelemetryWriter writer(csv_path, wopt);
    TelemetryKeeper keeper(writer, keep.max_rows, static_cast<std::size_t>(std::min(size.rows, 1e9)) + 2);
    ctx.sink = &keeper;
    // The ground station (--live): rows teed to it, its commands read by the loop.
    std::unique_ptr<RunAttachment> station;
    if (options.live) {
      station = options.live(ctx.config, options.out_dir);
      ctx.sink = station->tee(&keeper);
      ctx.requests = &station->arm_requests();
      ctx.live = &station->control();
    }
    const ScenarioOutcome out = info->run(ctx);
    if (station) station->stop();
    writer.close();
    summary = base_summary(ctx, out, info->uses_controller);
    for (const auto& [k, v] : out.metrics.items()) summary[k] = v;
    summary["telemetry_dropped_rows"] = writer.dropped_rows();
    if (writer.dropped_rows() == 0) keep.log = keeper.take();  // else the file has fewer rows than were kept
    if (station) summary["live"] = station->summary();
  }
  summary["outputs"] = {{"telemetry_csv", csv_path}, {"config_yaml", config_path}};
  const std::string summary_path = (std::filesystem::path(options.out_dir) / "summary.json").string();
  summary["outputs"]["summary_json"] = summary_path;
  write_file_atomically(summary_path, summary.dump(2) + "\n");
  return summary;
}

}  // namespace bb
