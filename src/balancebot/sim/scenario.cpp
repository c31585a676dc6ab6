#include "balancebot/sim/scenario.hpp"

#include "balancebot/io/telemetry_writer.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace bb {

std::string_view controller_name(ControllerKind kind) { return kind == ControllerKind::lqr ? "lqr" : "pid"; }

const ScenarioInfo* find_scenario(std::string_view name) {
  for (const auto& s : scenarios())
    if (s.name == name) return &s;
  return nullptr;
}

RunResult run_loop(Simulator& sim, ControlLoop& loop, const ScenarioContext& ctx, const RunSpec& spec) {
  return run_loop(sim, loop, ctx.sink, spec, ctx.dt_s());
}

RunResult run_loop(Simulator& sim, ControlLoop& loop, TelemetrySink* sink, const RunSpec& spec, double dt) {
  RunResult res;
  const auto n_ticks = static_cast<std::int64_t>(std::floor(spec.duration_s / dt + 1e-9));
  bool fall_seen = false;
  for (std::int64_t k = 0; k <= n_ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    if (spec.before_tick) spec.before_tick(sim, t);
    const SensorSample s = sim.sample();
    const GroundTruth g = sim.truth();
    const std::uint32_t mask = sim.active_faults();
    TelemetryRow row;
    row.t = t;
    row.enc_left = static_cast<double>(s.enc_left);
    row.enc_right = static_cast<double>(s.enc_right);
    row.gyro_x = s.gyro_radps[0];
    row.gyro_y = s.gyro_radps[1];
    row.gyro_z = s.gyro_radps[2];
    row.accel_x = s.accel_mps2[0];
    row.accel_y = s.accel_mps2[1];
    row.accel_z = s.accel_mps2[2];
    row.battery_v = s.battery_v;
    row.true_x = g.x_m;
    row.true_y = g.y_m;
    row.true_psi = g.psi_rad;
    row.true_theta = g.theta_rad;
    row.true_phi = g.phi_rad;
    row.true_theta_dot = g.theta_dot_radps;
    row.true_phi_dot = g.phi_dot_radps;
    row.fault = static_cast<double>(mask);
    ActuatorCommand cmd = loop.step(s, row);
    if (!std::isfinite(cmd.duty_left) || !std::isfinite(cmd.duty_right)) {
      // Never integrate NaN: a non-finite command disables the motors.
      cmd.duty_left = cmd.duty_right = 0.0;
      cmd.motors_enabled = false;
    }
    sim.command(cmd);
    row.u_left = cmd.motors_enabled ? std::clamp(cmd.duty_left, -1.0, 1.0) : 0.0;
    row.u_right = cmd.motors_enabled ? std::clamp(cmd.duty_right, -1.0, 1.0) : 0.0;
    if (sink) sink->write(row);
    res.ticks += 1;
    res.end_time_s = t;
    res.faults_seen |= mask;
    res.final_truth = g;
    if (fall_seen && spec.stop_on_fall) break;
    if (loop.done(s, g)) break;
    if (k == n_ticks) break;
    sim.advance(dt);
    fall_seen = sim.fallen();
  }
  res.fell = sim.fallen();
  res.fall_time_s = sim.fall_time_s();
  if (sink) sink->flush();
  return res;
}

std::vector<RcScriptLine> load_rc_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ScenarioOptionError("--rc-script " + path + ": cannot open the file");
  std::vector<RcScriptLine> out;
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream is(line);
    std::vector<double> v;
    std::string tok;
    if (out.empty() && (line.find("throttle") != std::string::npos)) continue;  // header line t,throttle,turn[,arm]
    while (is >> tok) {
      double x = 0.0;
      auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), x);
      if (ec != std::errc{} || p != tok.data() + tok.size() || !std::isfinite(x))
        throw ScenarioOptionError("--rc-script " + path + ":" + std::to_string(no) + ": '" + tok + "' is not a number");
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() == 3 || v.size() == 4) {
      // Short form t,throttle,turn[,arm] (link valid).
      RcScriptLine l;
      l.t_s = v[0];
      l.channels[kRcThrottle] = v[1];
      l.channels[kRcTurn] = v[2];
      if (v.size() == 4) l.channels[kRcArm] = v[3];
      for (std::size_t i = 1; i < v.size(); ++i)
        if (std::abs(v[i]) > 1.0)
          throw ScenarioOptionError("--rc-script " + path + ":" + std::to_string(no) + ": channel value " + std::to_string(v[i]) +
                                    " outside [-1, 1]");
      if (!out.empty() && l.t_s <= out.back().t_s)
        throw ScenarioOptionError("--rc-script " + path + ":" + std::to_string(no) + ": times must increase");
      out.push_back(l);
      continue;
    }
    if (v.size() != 1 + kRcChannels && v.size() != 2 + kRcChannels)
      throw ScenarioOptionError("--rc-script " + path + ":" + std::to_string(no) + ": expected t,throttle,turn[,arm] or t and " +
                                std::to_string(kRcChannels) + " channels (and optionally valid), got " +
                                std::to_string(v.size()) + " numbers");
    RcScriptLine l;
    l.t_s = v[0];
    for (int i = 0; i < kRcChannels; ++i) l.channels[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i + 1)];
    l.valid = v.size() == 1 + kRcChannels || v.back() != 0.0;
    if (!out.empty() && l.t_s <= out.back().t_s)
      throw ScenarioOptionError("--rc-script " + path + ":" + std::to_string(no) + ": times must increase");
    out.push_back(l);
  }
  return out;
}

std::function<void(Simulator&, double)> rc_script_hook(std::vector<RcScriptLine> script) {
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
  Simulator sim(ctx.plant, o);
  for (const auto& f : ctx.faults) sim.schedule(f);
  return sim;
}

RunSpec make_run_spec(const ScenarioContext& ctx) {
  RunSpec spec;
  spec.duration_s = ctx.duration_s();
  spec.stop_on_fall = true;
  spec.before_tick = rc_script_hook(ctx.rc_script);
  return spec;
}

namespace {

/// Forwards rows to `next`, first sleeping until the row's t has passed on the
/// wall clock (measured from the first row): the simulated loop then runs at
/// the robot's pace, as --realtime asks.
class RealtimePacer final : public TelemetrySink {
 public:
  explicit RealtimePacer(TelemetrySink& next) : next_(next) {}
  void write(const TelemetryRow& row) override {
    const auto now = std::chrono::steady_clock::now();
    if (!started_) {
      started_ = true;
      t0_ = row.t;
      wall0_ = now;
    }
    std::this_thread::sleep_until(wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                               std::chrono::duration<double>(row.t - t0_)));
    next_.write(row);
  }
  void flush() override { next_.flush(); }
  void close() override { next_.close(); }

 private:
  TelemetrySink& next_;
  bool started_ = false;
  double t0_ = 0.0;
  std::chrono::steady_clock::time_point wall0_;
};

}  // namespace

nlohmann::json base_summary(const ScenarioContext& ctx, const RunResult& r, bool uses_controller) {
  nlohmann::json j;
  j["scenario"] = ctx.options.scenario;
  j["controller"] = uses_controller ? std::string(controller_name(ctx.config.control.controller)) : std::string("none");
  j["seed"] = ctx.options.seed;
  j["duration_s"] = r.end_time_s;
  j["ticks"] = r.ticks;
  j["control_dt_s"] = ctx.dt_s();
  j["physics_rate_hz"] = ctx.plant.sim.physics_rate_hz;
  j["fell"] = r.fell;
  j["fall_time_s"] = std::isfinite(r.fall_time_s) ? nlohmann::json(r.fall_time_s) : nlohmann::json(nullptr);
  j["final_truth"] = {{"x", r.final_truth.x_m},
                      {"y", r.final_truth.y_m},
                      {"psi", r.final_truth.psi_rad},
                      {"theta", r.final_truth.theta_rad},
                      {"phi", r.final_truth.phi_rad}};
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
  return j;
}

namespace {

Config load_plant(const ScenarioOptions& o) {
  std::vector<std::string> overrides;
  if (o.plant_path.empty()) overrides = o.sets;
  const std::size_t n_inherited = overrides.size();
  overrides.insert(overrides.end(), o.plant_sets.begin(), o.plant_sets.end());
  try {
    return load_config(o.plant_path.empty() ? o.config_path : o.plant_path, overrides);
  } catch (const ConfigError& e) {
    // Name --plant-set overrides as such in the messages.
    std::vector<ConfigIssue> issues = e.issues();
    for (auto& i : issues) {
      for (std::size_t k = n_inherited; k < overrides.size(); ++k)
        if (i.source == "--set " + overrides[k]) i.source = "--plant-set " + overrides[k];
      if (i.source.rfind("--set ", 0) != 0 && i.source.rfind("--plant-set ", 0) != 0 && !o.plant_path.empty() &&
          i.source == o.plant_path)
        i.source = "--plant " + i.source;
    }
    throw ConfigError(std::move(issues));
  }
}

void check_number(double x, const char* option, bool positive) {
  if (!std::isfinite(x)) throw ScenarioOptionError(std::string(option) + " must be a finite number");
  if (positive && !(x > 0.0)) throw ScenarioOptionError(std::string(option) + " must be > 0, got " + std::to_string(x));
}

}  // namespace

ScenarioContext make_context(const ScenarioOptions& o) {
  const ScenarioInfo* info = find_scenario(o.scenario);
  if (!info) {
    std::string names;
    for (const auto& s : scenarios()) names += (names.empty() ? "" : ", ") + std::string(s.name);
    throw ScenarioOptionError("--scenario " + o.scenario + ": unknown scenario; known: " + names);
  }
  if (o.duration_s) {
    if (!std::isfinite(*o.duration_s) || *o.duration_s < 0.0)
      throw ScenarioOptionError("--duration must be a non-negative number of seconds, got " + std::to_string(*o.duration_s));
  }
  if (!std::isfinite(o.initial_tilt_rad) || std::abs(o.initial_tilt_rad) >= 1.5)
    throw ScenarioOptionError("--initial-tilt must be a finite angle with |tilt| < 1.5 rad, got " + std::to_string(o.initial_tilt_rad));
  if (o.impulse_ns) check_number(*o.impulse_ns, "--impulse", false);
  if (o.step) check_number(*o.step, "--step", false);
  check_number(o.side_m, "--side", true);
  if (o.laps < 1) throw ScenarioOptionError("--laps must be >= 1, got " + std::to_string(o.laps));
  if (o.direction != "ccw" && o.direction != "cw")
    throw ScenarioOptionError("--direction must be ccw or cw, got '" + o.direction + "'");
  if (!std::isfinite(o.duty) || std::abs(o.duty) > 1.0) throw ScenarioOptionError("--duty must be in [-1, 1]");
  if (!std::isfinite(o.turn_duty) || std::abs(o.turn_duty) > 1.0) throw ScenarioOptionError("--turn-duty must be in [-1, 1]");

  Config cfg = load_config(o.config_path, o.sets);
  if (o.controller) cfg.control.controller = *o.controller;
  Config plant = load_plant(o);
  if (plant.robot.com_height_m <= 0.0) throw ScenarioOptionError("plant: robot.com_height_m must be > 0");

  ScenarioContext ctx{o, std::move(cfg), std::move(plant), {}, nullptr, info->default_duration_s, {}};
  const double run_end = ctx.duration_s();
  for (const auto& text : o.faults) {
    FaultEvent e;
    try {
      e = parse_fault(text);
    } catch (const std::invalid_argument& err) {
      throw ScenarioOptionError(err.what());
    }
    if (e.start_s > run_end)
      throw ScenarioOptionError("--fault " + text + ": starts at " + std::to_string(e.start_s) + " s, after the end of the run (" +
                                std::to_string(run_end) + " s)");
    ctx.faults.push_back(e);
  }
  if (!o.rc_script.empty()) ctx.rc_script = load_rc_script(o.rc_script);
  return ctx;
}

nlohmann::json run_scenario(const ScenarioOptions& options, TelemetrySink* sink) {
  ScenarioContext ctx = make_context(options);
  ctx.sink = sink;
  const ScenarioInfo* info = find_scenario(options.scenario);
  const ScenarioOutcome out = info->run(ctx);
  nlohmann::json summary = base_summary(ctx, out.run, info->uses_controller);
  for (const auto& [k, v] : out.metrics.items()) summary[k] = v;
  return summary;
}

nlohmann::json run_scenario(const ScenarioOptions& options) {
  ScenarioContext ctx = make_context(options);
  const ScenarioInfo* info = find_scenario(options.scenario);
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) throw std::runtime_error("cannot create the output directory " + options.out_dir + ": " + ec.message());
  const std::string csv_path = (std::filesystem::path(options.out_dir) / "telemetry.csv").string();
  // The configuration beside the telemetry, so the run can be re-reported.
  const std::string config_path = (std::filesystem::path(options.out_dir) / "config.yaml").string();
  {
    std::ofstream cfg_out(config_path);
    cfg_out << dump_config_yaml(ctx.config);
    if (!cfg_out) throw std::runtime_error("cannot write " + config_path);
  }
  nlohmann::json summary;
  {
    // Rows leave the control loop through a ring drained by a writer thread
    // (crash-safe, see io/telemetry_writer.hpp). Faster than real time every
    // row is kept (write() waits for room); paced to the wall clock the loop
    // never waits and a full ring drops rows, counted in the summary.
    AsyncTelemetryOptions wopt;
    wopt.overflow = options.realtime ? AsyncTelemetryOptions::Overflow::drop : AsyncTelemetryOptions::Overflow::wait;
    AsyncTelemetryWriter writer(csv_path, wopt);
    RealtimePacer pacer(writer);
    ctx.sink = options.realtime ? static_cast<TelemetrySink*>(&pacer) : &writer;
    const ScenarioOutcome out = info->run(ctx);
    writer.close();
    summary = base_summary(ctx, out.run, info->uses_controller);
    for (const auto& [k, v] : out.metrics.items()) summary[k] = v;
    summary["telemetry_dropped_rows"] = writer.dropped_rows();
  }
  summary["outputs"] = {{"telemetry_csv", csv_path}, {"config_yaml", config_path}};
  const std::string summary_path = (std::filesystem::path(options.out_dir) / "summary.json").string();
  summary["outputs"]["summary_json"] = summary_path;
  std::ofstream out(summary_path);
  out << summary.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + summary_path);
  return summary;
}

}  // namespace bb
