#include "balancebot/runtime/runtime.hpp"

#include "balancebot/core/text.hpp"

#include "balancebot/runtime/telemetry_map.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

namespace {

/// Halts the backend on every way out of the loop, then rests the heartbeat
/// (the motors are off: nothing left for a watchdog to cut).
struct HaltOnExit {
  Backend& backend;
  LoopHeartbeat* heartbeat;
  bool done = false;
  void now() noexcept {
    if (done) return;
    done = true;
    backend.halt();
    if (heartbeat) heartbeat->rest();
  }
  ~HaltOnExit() { now(); }
};

}  // namespace

RunResult run_mission(Backend& backend, Mission& mission, const ControlConstants& constants, const RuntimeOptions& o) {
  RunResult res;
  // The constants in use: `constants`, or the last set a ground station offered (o.live).
  const ControlConstants* cp = &constants;
  ControlState state = make_control_state(constants);
  LiveControl* const live = o.live;
  std::uint32_t drive_seq = 0;
  std::int64_t drive_tick = -1;  // tick of the last new drive command (-1: none)
  double drive_forward = 0.0, drive_turn = 0.0;
  // The station went silent mid-drive (its last command moved the robot): an
  // RC link loss for the safety logic until the next drive command or Start.
  bool remote_lost = false;
  bool was_driving = false;
  bool mission_running = live == nullptr;
  const bool gate = live != nullptr && live->gates_mission();  // else the caller gates (LiveGatedMission)
  if (live) live->set_mission_running(false);
  HaltOnExit halt_on_exit{backend, o.heartbeat};
  const double dt = o.dt_s;
  // A duration past the tick counter (or not a number) would wrap to a run of
  // no ticks reported as a success: refused (2^53: every tick time exact).
  const double periods = std::floor(o.duration_s / dt + 1e-9);
  if (!(dt > 0.0) || !(periods >= 0.0) || periods > 9007199254740992.0)
    throw std::out_of_range("run duration " + num_text(o.duration_s) + " s is not a count of control periods of " + num_text(dt) +
                            " s that the tick counter holds (at most 2^53)");
  const auto n_ticks = static_cast<std::int64_t>(periods);
  const int overrun_limit = o.params.max_consecutive_overruns;
  int consecutive_overruns = 0;
  bool pulse_done = false;
  bool forced = false;
  const std::optional<ActuatorCommand> open_loop = mission.open_loop_command();
  double fallen_since_s = -1.0;

  for (std::int64_t k = 0; k <= n_ticks; ++k) {
    const SensorSample s = backend.read();
    // From when the sample was taken: the tick's duration includes the read.
    const double tick_start = backend.sample_time_s();
    const std::optional<GroundTruth> truth = backend.truth();

    TelemetryRow row;
    row.t = tick_time(k, dt);
    map_sample(s, row);
    if (truth) map_truth(*truth, row);

    // Ground station: new constants between two ticks, then this tick's commands.
    if (live) {
      if (const TunedController* t = live->peek_offer()) {
        retune_control_state(t->prototype, state);
        cp = &t->constants;
        live->offer_taken();
      }
      if (live->take_mission_stop()) mission_running = false;
      if (live->take_mission_start()) {
        mission_running = true;
        remote_lost = false;
      }
      std::uint32_t seq = 0;
      double f = 0.0, w = 0.0;
      live->read_drive(seq, f, w);
      if (seq != drive_seq) {
        drive_seq = seq;
        drive_tick = k;
        drive_forward = f;
        drive_turn = w;
        mission_running = false;  // manual take-over
        remote_lost = false;
      }
      live->set_mission_running(mission_running);
      row.tune = static_cast<double>(live->switches());
    }
    const ControlConstants& c = *cp;
    const bool driving = live && drive_tick >= 0 && static_cast<double>(k - drive_tick) * dt < live->deadman_s() - 1e-9;
    // A release sends one zero command, then nothing: the deadman then only ends
    // the drive. Silence after a command that moved the robot is a lost link.
    if (was_driving && !driving && (drive_forward != 0.0 || drive_turn != 0.0)) remote_lost = true;
    was_driving = driving;

    ActuatorCommand cmd;
    if (open_loop) {
      cmd = *open_loop;
    } else {
      MissionInput mi{s.t_s, k, &state};
      // Waiting for a ground station's start (or stopped by it): hold.
      const MissionOutput mo = mission_running || !gate ? mission.update(mi) : MissionOutput{};
      ControlReference ref = mo.ref;
      if (driving) {
        // Driven from a ground station; once its commands stop for the deadman time: hold.
        ref.linear = LinearRef::velocity;
        ref.velocity_mps = drive_forward * c.max_speed_mps;
        ref.turn = TurnRef::rate;
        ref.turn_rate_radps = drive_turn * c.max_turn_rate_radps;
        ref.use_rc = false;
      }
      ref.remote_lost = remote_lost;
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
        switch (o.requests->take()) {
          case ArmRequests::Request::arm: ref.arm = true; break;
          case ArmRequests::Request::disarm: ref.disarm = true; break;
          case ArmRequests::Request::none: break;
        }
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
    if (o.heartbeat) o.heartbeat->beat();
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
    if (truth) res.final_truth = truth;  // motion capture can drop out: keep the last pose it gave
    const bool fallen = truth && truth->fallen;
    if (fallen && fallen_since_s < 0.0) fallen_since_s = res.end_time_s;
    if (fallen && o.stop_on_fall && res.end_time_s - fallen_since_s >= o.after_fall_s - 1e-9) break;
    if ((mission_running || !gate) && mission.done()) break;
    if (o.stop && o.stop->load(std::memory_order_relaxed)) {
      res.stopped = true;
      break;
    }
  }
  // The fall flag after the last tick, as the simulator saw it.
  res.fell = res.final_truth && res.final_truth->fallen;
  res.final_state = state;
  // Motors off before the sink is flushed, which may wait for its writer.
  halt_on_exit.now();
  if (o.sink) o.sink->flush();
  return res;
}

}  // namespace bb
