#include "balancebot/sim/balance_scenarios.hpp"

#include "balancebot/analysis/step_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace bb {

BalanceLoop::BalanceLoop(const Config& config, ReferenceFn reference)
    : consts_(make_control_constants(config)), state_(make_control_state(consts_)), reference_(std::move(reference)) {
  rec_.reserve(1 << 14);
}

ActuatorCommand BalanceLoop::step(const SensorSample& sample, TelemetryRow& row) {
  if (force_arm_) {
    force_armed(consts_, state_);
    force_arm_ = false;
  }
  const ControlReference ref = reference_(sample.t_s);
  const ActuatorCommand cmd = control_step(consts_, state_, sample, ref, &row);
  rec_.push_back({sample.t_s, row.true_x, row.true_y, row.true_psi, row.true_theta, row.true_phi,
                  row.true_phi_dot * consts_.wheel_radius_m, row.theta, row.mode, row.armed, row.reason, cmd.duty_left,
                  cmd.duty_right});
  return cmd;
}

namespace {

/// The start-up every scenario shares (see the header).
struct Timeline {
  double arm_s = 0.0;      ///< arm command (still held)
  double release_s = 0.0;  ///< the hand lets go
  double event_s = 0.0;    ///< the scenario's step, push, ...
};

Timeline timeline(const Config& cfg) {
  Timeline tl;
  const double dt = cfg.control.dt_s;
  tl.arm_s = std::ceil((cfg.estimation.bias_time_s + 0.1) / dt) * dt;
  tl.release_s = tl.arm_s + 0.05;
  tl.event_s = tl.release_s + 2.0;
  return tl;
}

/// Runs with the robot pinned at `held` until `release_s`, then free.
RunResult run_held(ScenarioContext& ctx, Simulator& sim, BalanceLoop& loop, const PlantState& held, double release_s,
                   std::function<void(Simulator&, double)> extra = {}) {
  RunSpec spec = make_run_spec(ctx);
  auto rc = spec.before_tick;
  spec.before_tick = [rc, extra, held, release_s](Simulator& s, double t) {
    if (t < release_s - 1e-9) s.set_state(held);
    if (rc) rc(s, t);
    if (extra) extra(s, t);
  };
  return run_loop(sim, loop, ctx, spec);
}

ControlReference armed_hold(double t, const Timeline& tl) {
  ControlReference r;
  r.arm = t >= tl.arm_s - 1e-9;
  return r;
}

nlohmann::json safety_summary(const BalanceLoop& loop) {
  const SafetyState& s = loop.state().safety;
  return {{"final_mode", to_string(s.mode)},
          {"final_reason", to_string(s.reason)},
          {"armed_at_end", is_armed(s.mode)},
          {"transitions", s.transitions}};
}

nlohmann::json metrics_json(const StepMetrics& m) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"rise_time_s", num(m.rise_time_s)},           {"settling_time_s", num(m.settling_time_s)},
          {"overshoot_pct", num(m.overshoot_pct)},       {"steady_state_error", num(m.steady_state_error)},
          {"initial_value", num(m.initial_value)},       {"final_value", num(m.final_value)},
          {"peak", num(m.peak)},                         {"peak_time_s", num(m.peak_time_s)}};
}

/// Common shape of the step scenarios.
template <class Signal>
ScenarioOutcome run_step(ScenarioContext& ctx, double default_step, const char* signal_name, Signal signal,
                         std::function<void(ControlReference&, double step)> apply) {
  const double step = ctx.options.step.value_or(default_step);
  const Timeline tl = timeline(ctx.config);
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  BalanceLoop loop(ctx.config, [tl, step, apply](double t) {
    ControlReference r = armed_hold(t, tl);
    if (t >= tl.event_s - 1e-9) apply(r, step);
    return r;
  });
  ScenarioOutcome out;
  out.run = run_held(ctx, sim, loop, PlantState{}, tl.release_s);
  std::vector<double> t, y;
  for (const auto& rec : loop.records()) {
    if (rec.t < tl.event_s - 1.0) continue;
    t.push_back(rec.t);
    y.push_back(signal(rec));
  }
  out.metrics["step"] = step;
  out.metrics["signal"] = signal_name;
  out.metrics["event_time_s"] = tl.event_s;
  try {
    out.metrics["stepinfo"] = metrics_json(step_metrics(t, y, tl.event_s, step));
  } catch (const std::invalid_argument& e) {
    out.metrics["stepinfo"] = nullptr;
    out.metrics["stepinfo_error"] = e.what();
  }
  out.metrics["safety"] = safety_summary(loop);
  return out;
}

}  // namespace

ScenarioOutcome run_balance(ScenarioContext& ctx) {
  const Timeline tl = timeline(ctx.config);
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  BalanceLoop loop(ctx.config, [tl](double t) { return armed_hold(t, tl); });
  ScenarioOutcome out;
  out.run = run_held(ctx, sim, loop, PlantState{}, tl.release_s);
  double max_x = 0.0, max_th = 0.0, sum_x2 = 0.0;
  int n = 0;
  for (const auto& r : loop.records()) {
    if (r.t < tl.release_s) continue;
    const double d = std::hypot(r.x, r.y);
    max_x = std::max(max_x, d);
    max_th = std::max(max_th, std::abs(r.theta));
    sum_x2 += d * d;
    ++n;
  }
  out.metrics["release_time_s"] = tl.release_s;
  out.metrics["max_displacement_m"] = max_x;
  out.metrics["rms_displacement_m"] = n ? std::sqrt(sum_x2 / n) : 0.0;
  out.metrics["max_abs_theta_rad"] = max_th;
  out.metrics["safety"] = safety_summary(loop);
  return out;
}

ScenarioOutcome run_step_theta(ScenarioContext& ctx) {
  return run_step(ctx, 0.1, "true_theta", [](const BalanceLoop::Record& r) { return r.theta; },
                  [](ControlReference& r, double s) {
                    r.linear = LinearRef::none;
                    r.theta_offset_rad = s;
                  });
}

ScenarioOutcome run_step_position(ScenarioContext& ctx) {
  return run_step(ctx, 0.3, "true_x", [](const BalanceLoop::Record& r) { return r.x; },
                  [](ControlReference& r, double s) {
                    r.linear = LinearRef::position;
                    r.position_m = s;
                  });
}

ScenarioOutcome run_step_velocity(ScenarioContext& ctx) {
  return run_step(ctx, 0.3, "true_v", [](const BalanceLoop::Record& r) { return r.v; },
                  [](ControlReference& r, double s) {
                    r.linear = LinearRef::velocity;
                    r.velocity_mps = s;
                  });
}

ScenarioOutcome run_step_heading(ScenarioContext& ctx) {
  return run_step(ctx, 1.0, "true_psi", [](const BalanceLoop::Record& r) { return r.psi; },
                  [](ControlReference& r, double s) {
                    r.turn = TurnRef::heading;
                    r.heading_rad = s;
                  });
}

ScenarioOutcome run_push(ScenarioContext& ctx) {
  const double impulse = ctx.options.impulse_ns.value_or(0.2);
  const Timeline tl = timeline(ctx.config);
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  BalanceLoop loop(ctx.config, [tl](double t) { return armed_hold(t, tl); });
  bool pushed = false;
  ScenarioOutcome out;
  out.run = run_held(ctx, sim, loop, PlantState{}, tl.release_s, [&pushed, tl, impulse](Simulator& s, double t) {
    if (!pushed && t >= tl.event_s - 1e-9) {
      s.apply_impulse(impulse);
      pushed = true;
    }
  });
  double x0 = 0.0, max_th = 0.0, max_dx = 0.0, back_t = std::nan("");
  bool have_x0 = false;
  for (const auto& r : loop.records()) {
    if (r.t < tl.event_s - 1e-9) {
      x0 = r.x;
      have_x0 = true;
      continue;
    }
    max_th = std::max(max_th, std::abs(r.theta));
    max_dx = std::max(max_dx, std::abs(r.x - x0));
    const bool near = std::abs(r.x - x0) < 0.02 && std::abs(r.theta) < 0.02;
    if (near && std::isnan(back_t)) back_t = r.t - tl.event_s;
    if (!near) back_t = std::nan("");
  }
  const bool recovered = !out.run.fell && is_armed(loop.state().safety.mode) && have_x0;
  out.metrics["impulse_ns"] = impulse;
  out.metrics["event_time_s"] = tl.event_s;
  out.metrics["recovered"] = recovered;
  out.metrics["max_abs_theta_rad"] = max_th;
  out.metrics["max_displacement_m"] = max_dx;
  out.metrics["return_time_s"] = std::isfinite(back_t) ? nlohmann::json(back_t) : nlohmann::json(nullptr);
  out.metrics["safety"] = safety_summary(loop);
  return out;
}

ScenarioOutcome run_tilt_recovery(ScenarioContext& ctx) {
  // Held upright and still to calibrate, tilted by hand over 0.5 s to
  // --initial-tilt (the gyro sees the rotation), then released already armed.
  const double tilt = ctx.options.initial_tilt_rad;
  const Timeline tl = timeline(ctx.config);
  const double tilt_end = tl.arm_s + 0.5;
  const double release = tilt_end + 0.1;
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  BalanceLoop loop(ctx.config, [](double) { return ControlReference{}; });
  BalanceLoop* lp = &loop;
  RunSpec spec = make_run_spec(ctx);
  bool armed = false;
  spec.before_tick = [&, tilt, tilt_end, release](Simulator& s, double t) {
    if (t < release - 1e-9) {
      PlantState p;
      const double f = std::clamp((t - tl.arm_s) / (tilt_end - tl.arm_s), 0.0, 1.0);
      const double sm = f * f * (3 - 2 * f);  // smooth 0 -> 1
      const double dsm = (t > tl.arm_s && t < tilt_end) ? 6 * f * (1 - f) / (tilt_end - tl.arm_s) : 0.0;
      p.theta_rad = tilt * sm;
      p.theta_dot_radps = tilt * dsm;
      p.phi_left_rad = p.phi_right_rad = p.theta_rad;  // wheels held relative to the body
      p.phi_left_dot_radps = p.phi_right_dot_radps = p.theta_dot_radps;
      s.set_state(p);
    } else if (!armed) {
      lp->force_arm_next_tick();
      armed = true;
    }
  };
  ScenarioOutcome out;
  out.run = run_loop(sim, loop, ctx, spec);
  double max_th = 0.0, upright_t = std::nan("");
  for (const auto& r : loop.records()) {
    if (r.t < release) continue;
    max_th = std::max(max_th, std::abs(r.theta));
    const bool up = std::abs(r.theta) < 0.02 && r.armed > 0.5;
    if (up && std::isnan(upright_t)) upright_t = r.t - release;
    if (!up) upright_t = std::nan("");
  }
  const bool recovered = !out.run.fell && is_armed(loop.state().safety.mode) && std::isfinite(upright_t);
  out.metrics["initial_tilt_rad"] = tilt;
  out.metrics["release_time_s"] = release;
  out.metrics["recovered"] = recovered;
  out.metrics["max_abs_theta_rad"] = max_th;
  out.metrics["upright_time_s"] = std::isfinite(upright_t) ? nlohmann::json(upright_t) : nlohmann::json(nullptr);
  out.metrics["safety"] = safety_summary(loop);
  return out;
}

ScenarioOutcome run_rc(ScenarioContext& ctx) {
  if (ctx.rc_script.empty()) throw ScenarioOptionError("scenario rc needs --rc-script FILE (lines t,throttle,turn[,arm])");
  const Timeline tl = timeline(ctx.config);
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  BalanceLoop loop(ctx.config, [tl](double t) {
    ControlReference r = armed_hold(t, tl);
    r.use_rc = t >= tl.release_s;
    return r;
  });
  ScenarioOutcome out;
  out.run = run_held(ctx, sim, loop, PlantState{}, tl.release_s);
  double dist = 0.0;
  const auto& rec = loop.records();
  for (std::size_t i = 1; i < rec.size(); ++i) dist += std::hypot(rec[i].x - rec[i - 1].x, rec[i].y - rec[i - 1].y);
  out.metrics["distance_m"] = dist;
  out.metrics["release_time_s"] = tl.release_s;
  out.metrics["safety"] = safety_summary(loop);
  return out;
}

}  // namespace bb
