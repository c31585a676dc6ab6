#include "balancebot/scenarios/balance_scenarios.hpp"

#include "balancebot/analysis/run_metrics.hpp"
#include "balancebot/missions/summaries.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace bb {

namespace {

using Timeline = BalanceTimeline;
Timeline timeline(const Config& cfg) { return balance_timeline(cfg); }

/// A simulator hook holding the robot at `held` until `release_s`, then the
/// RC script and `extra`.
SimBackend::Hook held_until(const ScenarioContext& ctx, const PlantState& held, double release_s, SimBackend::Hook extra = {}) {
  SimBackend::Hook rc = rc_script_hook(ctx.rc_script);
  return [rc, extra = std::move(extra), held, release_s](Simulator& s, double t) {
    hold_before_release(s, t, release_s, held);
    if (rc) rc(s, t);
    if (extra) extra(s, t);
  };
}

/// Runs `mission` on a simulator started upright at rest, held until the
/// release and armed by command at the arm time.
/// Each row goes to `observe`, for the metrics.
ScenarioOutcome run_held_mission(ScenarioContext& ctx, Mission& mission, const Timeline& tl,
                                 std::function<void(const TelemetryRow&)> observe, SimBackend::Hook extra = {}) {
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  SimBackend backend(sim, ctx.dt_s(), held_until(ctx, PlantState{}, tl.release_s, std::move(extra)), ctx.options.realtime);
  RuntimeOptions ro = make_runtime_options(ctx, std::move(observe));
  ro.startup.arm_at_s = tl.arm_s;
  return run_on_sim(ctx, backend, mission, ro);
}


nlohmann::json step_json(const StepResponse& r) {
  auto opt = [](const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); };
  return {{"rise_time_s", opt(r.info.rise_time_s)}, {"settling_time_s", opt(r.info.settling_time_s)},
          {"overshoot_pct", r.info.overshoot_pct},  {"undershoot_pct", r.info.undershoot_pct},
          {"steady_state_error", r.steady_state_error}, {"initial_value", r.initial_value},
          {"final_value", r.final_value},           {"peak", r.info.peak},
          {"peak_time_s", r.info.peak_time_s}};
}

nlohmann::json optional_json(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

/// Common shape of the step scenarios.
ScenarioOutcome run_step(ScenarioContext& ctx, double default_step, const char* signal_name, StepSignal signal, StepKind kind) {
  const double step = ctx.options.step.value_or(default_step);
  const Timeline tl = timeline(ctx.config);
  StepMission mission(kind, step, tl.event_s);
  StepTracker tracker(signal, ctx.config.robot.wheel_radius_m, tl.event_s);
  ScenarioOutcome out = run_held_mission(ctx, mission, tl, [&tracker](const TelemetryRow& r) { tracker.add(r); });
  out.metrics["step"] = step;
  out.metrics["signal"] = signal_name;
  out.metrics["event_time_s"] = tl.event_s;
  try {
    out.metrics["stepinfo"] = step_json(tracker.result(step));
  } catch (const std::invalid_argument& e) {
    out.metrics["stepinfo"] = nullptr;
    out.metrics["stepinfo_error"] = e.what();
  }
  out.metrics["safety"] = safety_summary(out.run);
  return out;
}

}  // namespace

ScenarioOutcome run_balance(ScenarioContext& ctx) {
  const Timeline tl = timeline(ctx.config);
  HoldMission mission;
  HoldTracker hold(tl.release_s);
  ScenarioOutcome out = run_held_mission(ctx, mission, tl, [&hold](const TelemetryRow& r) { hold.add(r); });
  const HoldMetrics m = hold.result();
  out.metrics["release_time_s"] = tl.release_s;
  out.metrics["max_displacement_m"] = m.max_displacement_m;
  out.metrics["rms_displacement_m"] = m.rms_displacement_m;
  out.metrics["max_abs_theta_rad"] = m.max_abs_theta_rad;
  out.metrics["safety"] = safety_summary(out.run);
  return out;
}

ScenarioOutcome run_step_theta(ScenarioContext& ctx) {
  return run_step(ctx, 0.1, "true_theta", StepSignal::true_theta, StepKind::theta);
}

ScenarioOutcome run_step_position(ScenarioContext& ctx) {
  return run_step(ctx, 0.3, "true_x", StepSignal::true_x, StepKind::position);
}

ScenarioOutcome run_step_velocity(ScenarioContext& ctx) {
  return run_step(ctx, 0.3, "true_v", StepSignal::true_v, StepKind::velocity);
}

ScenarioOutcome run_step_heading(ScenarioContext& ctx) {
  return run_step(ctx, 1.0, "true_psi", StepSignal::true_psi, StepKind::heading);
}

ScenarioOutcome run_push(ScenarioContext& ctx) {
  const double impulse = ctx.options.impulse_ns.value_or(0.2);
  const Timeline tl = timeline(ctx.config);
  HoldMission mission;
  PushTracker push(tl.event_s);
  bool pushed = false;
  ScenarioOutcome out = run_held_mission(ctx, mission, tl, [&push](const TelemetryRow& r) { push.add(r); }, [&pushed, tl, impulse](Simulator& s, double t) {
    if (!pushed && t >= tl.event_s - 1e-9) {
      s.apply_impulse(impulse);
      pushed = true;
    }
  });
  const PushMetrics m = push.result();
  const bool recovered = !out.run.fell && is_armed(out.run.final_state.safety.mode) && m.have_x0;
  out.metrics["impulse_ns"] = impulse;
  out.metrics["event_time_s"] = tl.event_s;
  out.metrics["recovered"] = recovered;
  out.metrics["max_abs_theta_rad"] = m.max_abs_theta_rad;
  out.metrics["max_displacement_m"] = m.max_displacement_m;
  out.metrics["return_time_s"] = optional_json(m.return_time_s);
  out.metrics["safety"] = safety_summary(out.run);
  return out;
}

ScenarioOutcome run_tilt_recovery(ScenarioContext& ctx) {
  // Held upright and still to calibrate, tilted by hand over 0.5 s, then let go
  // already armed: the controller arms at the last held tick, so that its first
  // duty drives the wheels from the moment the hand lets go (the plant steps
  // free from that tick). The last held tick is the release state: the body at
  // --initial-tilt turning at --initial-rate, the wheels at rest on the ground
  // (the release tools/recovery_bound.py bounds). With a rate the hand tilts to
  // initial-tilt - rate T / 2 and then, over the T = 0.1 s - one tick before the
  // release, turns the body about the axle up to the rate (a smooth ramp, no
  // jerk at the end), the wheels still, so that the gyro and the estimator see
  // the motion as they would a real hand's. With --impulse it is pushed at the
  // release.
  const double tilt = ctx.options.initial_tilt_rad;
  const double rate = ctx.options.initial_rate_radps;
  const std::optional<double> impulse = ctx.options.impulse_ns;
  const Timeline tl = timeline(ctx.config);
  const double tilt_end = tl.arm_s + 0.5;
  const double release = tilt_end + 0.1;
  const double dt = ctx.dt_s();
  const double last_held = release - dt;
  const double ramp = last_held - tilt_end;
  const double tilt_start = tilt - rate * ramp / 2;  // where the ramp starts
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  bool pushed = false;
  SimBackend backend(
      sim, ctx.dt_s(),
      [tl, tilt_start, rate, impulse, tilt_end, release, last_held, ramp, &pushed](Simulator& s, double t) {
        if (impulse && !pushed && t >= release - 1e-9) {
          s.apply_impulse(*impulse);
          pushed = true;
        }
        if (t >= release - 1e-9) return;
        PlantState p;
        double theta_ddot = 0.0;
        if (t < tilt_end - 1e-9 || rate == 0.0 || ramp <= 0.0) {
          const double span = tilt_end - tl.arm_s;
          const double f = std::clamp((t - tl.arm_s) / span, 0.0, 1.0);
          const bool tilting = t > tl.arm_s && t < tilt_end;
          p.theta_rad = tilt_start * f * f * (3 - 2 * f);  // smooth 0 -> 1
          p.theta_dot_radps = tilting ? tilt_start * 6 * f * (1 - f) / span : 0.0;
          theta_ddot = tilting ? tilt_start * (6 - 12 * f) / (span * span) : 0.0;
          p.phi_left_rad = p.phi_right_rad = p.theta_rad;  // wheels held relative to the body
          p.phi_left_dot_radps = p.phi_right_dot_radps = p.theta_dot_radps;
        } else {
          // The ramp: rate (3 g^2 - 2 g^3), g from 0 at the tilt's end to 1 at
          // the last held tick; the wheels stay where the tilt left them.
          const double g = std::clamp((t - tilt_end) / ramp, 0.0, 1.0);
          p.theta_rad = tilt_start + rate * ramp * (g * g * g - g * g * g * g / 2);
          p.theta_dot_radps = rate * g * g * (3 - 2 * g);
          theta_ddot = t < last_held - 1e-9 ? rate * 6 * g * (1 - g) / ramp : 0.0;
          p.phi_left_rad = p.phi_right_rad = tilt_start;
        }
        s.hold(p, theta_ddot);
      },
      ctx.options.realtime);
  HoldMission mission;
  RecoveryTracker recovery(release);
  RuntimeOptions ro = make_runtime_options(ctx, [&recovery](const TelemetryRow& r) { recovery.add(r); });
  ro.startup.force_armed_at_s = last_held;
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, ro);
  const RecoveryMetrics m = recovery.result();
  const bool recovered = !out.run.fell && is_armed(out.run.final_state.safety.mode) && m.upright_time_s.has_value();
  out.metrics["initial_tilt_rad"] = tilt;
  out.metrics["initial_rate_radps"] = rate;
  if (impulse) out.metrics["impulse_ns"] = *impulse;
  out.metrics["release_time_s"] = release;
  out.metrics["recovered"] = recovered;
  out.metrics["max_abs_theta_rad"] = m.max_abs_theta_rad;
  out.metrics["upright_time_s"] = optional_json(m.upright_time_s);
  out.metrics["safety"] = safety_summary(out.run);
  return out;
}

ScenarioOutcome run_rc(ScenarioContext& ctx) {
  if (ctx.rc_script.empty()) throw ScenarioOptionError("scenario rc needs {rc_script} FILE (lines t,throttle,turn[,arm])");
  const Timeline tl = timeline(ctx.config);
  RcMission mission(tl.release_s);
  DistanceTracker distance;
  ScenarioOutcome out = run_held_mission(ctx, mission, tl, [&distance](const TelemetryRow& r) { distance.add(r); });
  out.metrics["distance_m"] = distance.result();
  out.metrics["release_time_s"] = tl.release_s;
  out.metrics["safety"] = safety_summary(out.run);
  return out;
}

}  // namespace bb
