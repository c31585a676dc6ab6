#include "balancebot/runtime/runtime.hpp"

#include "balancebot/runtime/telemetry_map.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

namespace {

/// Halts the backend on every way out of the loop.
struct HaltOnExit {
  Backend& backend;
  ~HaltOnExit() { backend.halt(); }
};

}  // namespace

RunResult run_mission(Backend& backend, Mission& mission, const ControlConstants& c, const RuntimeOptions& o) {
  RunResult res;
  ControlState state = make_control_state(c);
  HaltOnExit halt_on_exit{backend};
  const double dt = o.dt_s;
  const auto n_ticks = static_cast<std::int64_t>(std::floor(o.duration_s / dt + 1e-9));
  const int overrun_limit = o.params.max_consecutive_overruns;
  int consecutive_overruns = 0;
  bool pulse_done = false;
  bool forced = false;
  const std::optional<ActuatorCommand> open_loop = mission.open_loop_command();
  double fallen_since_s = -1.0;

  for (std::int64_t k = 0; k <= n_ticks; ++k) {
    const SensorSample s = backend.read();
    const double tick_start = backend.now_s();
    const std::optional<GroundTruth> truth = backend.truth();

    TelemetryRow row;
    row.t = tick_time(k, dt);
    map_sample(s, row);
    if (truth) map_truth(*truth, row);

    ActuatorCommand cmd;
    if (open_loop) {
      cmd = *open_loop;
    } else {
      MissionInput mi{s.t_s, k, &state};
      const MissionOutput mo = mission.update(mi);
      ControlReference ref = mo.ref;
      // Start-up plan (runtime/startup.hpp).
      if (s.t_s >= o.startup.arm_at_s - 1e-9) ref.arm = true;
      if (o.startup.pulse_until_armed && !pulse_done) {
        if (state.ticks % 2 == 0) ref.arm = true;
        if (state.safety.mode == SafetyMode::armed) pulse_done = true;
      }
      if (!forced && s.t_s >= o.startup.force_armed_at_s - 1e-9) {
        force_armed(c, state);
        forced = true;
      }
      if (o.requests) {
        if (o.requests->take_arm()) ref.arm = true;
        if (o.requests->take_disarm()) ref.disarm = true;
      }
      if (overrun_limit > 0 && consecutive_overruns >= overrun_limit) ref.deadline_fault = true;
      const ControlOutputs out = control_step(c, state, s, ref);
      map_control(out, row);
      row.ref_x = mo.path_x_m;
      row.ref_y = mo.path_y_m;
      cmd = out.command;
    }
    if (!std::isfinite(cmd.duty_left) || !std::isfinite(cmd.duty_right)) {
      // Never drive with NaN: a non-finite command disables the motors.
      cmd.duty_left = cmd.duty_right = 0.0;
      cmd.motors_enabled = false;
    }
    backend.write(cmd);
    const double duration = backend.now_s() - tick_start;
    if (duration > dt) {
      ++res.overruns;
      ++consecutive_overruns;
    } else {
      consecutive_overruns = 0;
    }
    res.max_tick_duration_s = std::max(res.max_tick_duration_s, duration);

    row.u_left = cmd.motors_enabled ? std::clamp(cmd.duty_left, -1.0, 1.0) : 0.0;
    row.u_right = cmd.motors_enabled ? std::clamp(cmd.duty_right, -1.0, 1.0) : 0.0;
    row.tick_start = tick_start;
    row.tick_duration = duration;
    row.overruns = static_cast<double>(res.overruns);
    if (o.sink) o.sink->write(row);
    if (o.record) o.record->push_back(row);

    res.ticks += 1;
    res.end_time_s = tick_time(k, dt);
    if (truth) res.faults_seen |= truth->faults;
    res.final_truth = truth;
    const bool fallen = truth && truth->fallen;
    if (fallen && fallen_since_s < 0.0) fallen_since_s = res.end_time_s;
    if (fallen && o.stop_on_fall && res.end_time_s - fallen_since_s >= o.after_fall_s - 1e-9) break;
    if (mission.done()) break;
    if (o.stop && o.stop->load(std::memory_order_relaxed)) {
      res.stopped = true;
      break;
    }
  }
  // The fall flag after the last tick, as the simulator saw it.
  res.fell = res.final_truth && res.final_truth->fallen;
  res.final_state = state;
  if (o.sink) o.sink->flush();
  return res;
}

}  // namespace bb
