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

/// The number of ticks after the first in a run of `duration_s`.
/// @throws std::out_of_range for a duration past the tick counter or not a
/// number (it would wrap to a run of no ticks reported as a success; 2^53:
/// every tick time exact).
std::int64_t tick_count(double duration_s, double dt) {
  const double periods = std::floor(duration_s / dt + 1e-9);
  if (!(dt > 0.0) || !(periods >= 0.0) || periods > 9007199254740992.0)
    throw std::out_of_range("run duration " + num_text(duration_s) + " s is not a count of control periods of " + num_text(dt) +
                            " s that the tick counter holds (at most 2^53)");
  return static_cast<std::int64_t>(periods);
}

/// One run of the tick loop: the state that lasts from tick to tick, and the
/// stages of a tick (read, the ground station's commands, the reference, the
/// control step, write, accounting, the end checks).
class TickLoop {
 public:
  TickLoop(Backend& backend, Mission& mission, const ControlConstants& constants, const RuntimeOptions& o)
      : backend_(backend), mission_(mission), o_(o), cp_(&constants), state_(make_control_state(constants)), live_(o.live),
        mission_running_(live_ == nullptr), gate_(live_ != nullptr && live_->gates_mission()),  // else the caller gates (LiveGatedMission)
        open_loop_(mission.open_loop_command()) {}

  RunResult run() {
    HaltOnExit halt_on_exit{backend_, o_.heartbeat};
    if (live_) live_->set_mission_running(false);
    const std::int64_t n_ticks = tick_count(o_.duration_s, o_.dt_s);
    for (std::int64_t k = 0; k <= n_ticks; ++k)
      if (!tick(k)) break;
    // The fall flag after the last tick, as the simulator saw it.
    res_.fell = res_.final_truth && res_.final_truth->fallen;
    res_.final_state = state_;
    // Motors off before the sink is flushed, which may wait for its writer.
    halt_on_exit.now();
    if (o_.sink) o_.sink->flush();
    return res_;
  }

 private:
  /// One tick; false when the run ends after it.
  bool tick(std::int64_t k) {
    const double dt = o_.dt_s;
    const SensorSample s = backend_.read();
    // From when the sample was taken: the tick's duration includes the read.
    const double tick_start = backend_.sample_time_s();
    const std::optional<GroundTruth> truth = backend_.truth();
    TelemetryRow row;
    row.t = tick_time(k, dt);
    map_sample(s, row);
    if (truth) map_truth(*truth, row);
    if (live_) take_station_commands(k, row);
    const bool driving = update_driving(k);
    ActuatorCommand cmd = open_loop_ ? *open_loop_ : control(s, k, driving, row);
    if (!std::isfinite(cmd.duty_left) || !std::isfinite(cmd.duty_right)) {
      // Never drive with NaN: a non-finite command disables the motors.
      cmd.duty_left = cmd.duty_right = 0.0;
      cmd.motors_enabled = false;
    }
    backend_.write(cmd);
    if (o_.heartbeat) o_.heartbeat->beat();
    account(k, tick_start, cmd, row);
    return !run_ends(truth);
  }

  /// The ground station: new constants between two ticks, then this tick's commands.
  void take_station_commands(std::int64_t k, TelemetryRow& row) {
    if (const TunedController* t = live_->peek_offer()) {
      retune_control_state(t->prototype, state_);
      cp_ = &t->constants;
      live_->offer_taken();
    }
    if (live_->take_mission_stop()) mission_running_ = false;
    if (live_->take_mission_start()) {
      mission_running_ = true;
      remote_lost_ = false;
    }
    std::uint32_t seq = 0;
    double f = 0.0, w = 0.0;
    live_->read_drive(seq, f, w);
    if (seq != drive_seq_) {
      drive_seq_ = seq;
      drive_tick_ = k;
      drive_forward_ = f;
      drive_turn_ = w;
      mission_running_ = false;  // manual take-over
      remote_lost_ = false;
    }
    live_->set_mission_running(mission_running_);
    row.tune = static_cast<double>(live_->switches());
  }

  /// Whether the ground station drives this tick. A release sends one zero
  /// command, then nothing: the deadman then only ends the drive. Silence
  /// after a command that moved the robot is a lost link.
  bool update_driving(std::int64_t k) {
    const bool driving = live_ && drive_tick_ >= 0 && static_cast<double>(k - drive_tick_) * o_.dt_s < live_->deadman_s() - 1e-9;
    if (was_driving_ && !driving && (drive_forward_ != 0.0 || drive_turn_ != 0.0)) remote_lost_ = true;
    was_driving_ = driving;
    return driving;
  }

  /// The control step's reference: the mission's, or the ground station's
  /// drive, with the start-up plan's arm commands and the station's requests.
  ControlReference reference(const SensorSample& s, bool driving, const MissionOutput& mo) {
    const ControlConstants& c = *cp_;
    ControlReference ref = mo.ref;
    if (driving) {
      // Driven from a ground station; once its commands stop for the deadman time: hold.
      ref.linear = LinearRef::velocity;
      ref.velocity_mps = drive_forward_ * c.max_speed_mps;
      ref.turn = TurnRef::rate;
      ref.turn_rate_radps = drive_turn_ * c.max_turn_rate_radps;
      ref.use_rc = false;
    }
    ref.remote_lost = remote_lost_;
    // Start-up plan (runtime/startup.hpp).
    if (s.t_s >= o_.startup.arm_at_s - 1e-9) ref.arm = true;
    if (o_.startup.pulse_until_armed && !pulse_done_) {
      if (state_.ticks % 2 == 0) ref.arm = true;
      if (state_.safety.mode == SafetyMode::armed) pulse_done_ = true;
    }
    if (!forced_ && s.t_s >= o_.startup.force_armed_at_s - 1e-9) {
      force_armed(c, state_);
      forced_ = true;
    }
    if (o_.requests) {
      switch (o_.requests->take()) {
        case ArmRequests::Request::arm: ref.arm = true; break;
        case ArmRequests::Request::disarm: ref.disarm = true; break;
        case ArmRequests::Request::none: break;
      }
    }
    const int overrun_limit = o_.params.max_consecutive_overruns;
    if (overrun_limit > 0 && consecutive_overruns_ >= overrun_limit) ref.deadline_fault = true;
    return ref;
  }

  /// The mission (held while a ground station has not started it) and the control step.
  ActuatorCommand control(const SensorSample& s, std::int64_t k, bool driving, TelemetryRow& row) {
    MissionInput mi{s.t_s, k, &state_};
    const MissionOutput mo = mission_running_ || !gate_ ? mission_.update(mi) : MissionOutput{};
    const ControlReference ref = reference(s, driving, mo);
    const ControlOutputs out = control_step(*cp_, state_, s, ref);
    map_control(out, row);
    row.ref_x = mo.path_x_m;
    row.ref_y = mo.path_y_m;
    return out.command;
  }

  /// The tick's duration and overruns, its row to the sink, the run's metrics.
  void account(std::int64_t k, double tick_start, const ActuatorCommand& cmd, TelemetryRow& row) {
    const double duration = backend_.now_s() - tick_start;
    if (duration > o_.dt_s) {
      ++res_.overruns;
      ++consecutive_overruns_;
    } else {
      consecutive_overruns_ = 0;
    }
    res_.max_tick_duration_s = std::max(res_.max_tick_duration_s, duration);
    row.u_left = cmd.motors_enabled ? std::clamp(cmd.duty_left, -1.0, 1.0) : 0.0;
    row.u_right = cmd.motors_enabled ? std::clamp(cmd.duty_right, -1.0, 1.0) : 0.0;
    row.tick_start = tick_start;
    row.tick_duration = duration;
    row.overruns = static_cast<double>(res_.overruns);
    if (o_.sink) o_.sink->write(row);
    if (o_.observe) o_.observe(row);
    res_.ticks += 1;
    res_.end_time_s = tick_time(k, o_.dt_s);
  }

  /// The truth's faults and last pose; true when the run ends: fallen (after
  /// --after-fall), the mission done, or a stop asked for.
  bool run_ends(const std::optional<GroundTruth>& truth) {
    if (truth) res_.faults_seen |= truth->faults;
    if (truth) res_.final_truth = truth;  // motion capture can drop out: keep the last pose it gave
    const bool fallen = truth && truth->fallen;
    if (fallen && fallen_since_s_ < 0.0) fallen_since_s_ = res_.end_time_s;
    if (fallen && o_.stop_on_fall && res_.end_time_s - fallen_since_s_ >= o_.after_fall_s - 1e-9) return true;
    if (truth && truth->diverged) {
      res_.diverged = true;
      return true;
    }
    if ((mission_running_ || !gate_) && mission_.done()) return true;
    if (o_.stop && o_.stop->load(std::memory_order_relaxed)) {
      res_.stopped = true;
      return true;
    }
    return false;
  }

  Backend& backend_;
  Mission& mission_;
  const RuntimeOptions& o_;
  RunResult res_;
  const ControlConstants* cp_;  ///< `constants`, or the last set a ground station offered (o.live)
  ControlState state_;
  LiveControl* const live_;
  std::uint32_t drive_seq_ = 0;
  std::int64_t drive_tick_ = -1;  ///< tick of the last new drive command (-1: none)
  double drive_forward_ = 0.0, drive_turn_ = 0.0;
  /// The station went silent mid-drive (its last command moved the robot): an
  /// RC link loss for the safety logic until the next drive command or Start.
  bool remote_lost_ = false;
  bool was_driving_ = false;
  bool mission_running_;
  const bool gate_;
  int consecutive_overruns_ = 0;
  bool pulse_done_ = false;
  bool forced_ = false;
  const std::optional<ActuatorCommand> open_loop_;
  double fallen_since_s_ = -1.0;
};

}  // namespace

RunResult run_mission(Backend& backend, Mission& mission, const ControlConstants& constants, const RuntimeOptions& o) {
  return TickLoop(backend, mission, constants, o).run();
}

}  // namespace bb
