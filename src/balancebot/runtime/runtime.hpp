#pragma once
/// @file runtime.hpp
/// The tick loop, the same for every backend (hal/backend.hpp): the
/// simulator, the robot and scripted replay. Once per control period, tick k:
///
///   1. sample = backend.read()              (robot: waits for the IMU's data-ready;
///                                            simulator: advances the physics)
///      tick_start = backend.sample_time_s()  (robot: the data-ready, before the
///                                            devices were read)
///   2. mission.update(t, state) -> reference; the start-up plan adds arm
///      requests (runtime/startup.hpp); too many consecutive overruns add a
///      deadline fault
///   3. outputs = control_step(constants, state, sample, reference)
///      (an open-loop mission's fixed command instead, without a controller)
///   4. a non-finite command becomes "motors off"; backend.write(command);
///      the heartbeat beats (RuntimeOptions::heartbeat)
///      tick_duration = backend.now_s() - tick_start (the read included); an
///      overrun is a duration above the control period
///   5. the telemetry row (runtime/telemetry_map.hpp) goes to the sink
///
/// It stops after the tick at which `duration_s` is reached, the mission is
/// done, or (stop_on_fall) one tick (plus after_fall_s) after the ground truth
/// says the body lies on the ground. Every way out of the loop, exceptions included, halts the
/// backend (motors off), then rests the heartbeat, then flushes the sink.

#include "balancebot/control/control_step.hpp"
#include "balancebot/hal/backend.hpp"
#include "balancebot/io/telemetry.hpp"
#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/runtime/live_control.hpp"
#include "balancebot/runtime/mission.hpp"
#include "balancebot/runtime/runtime_params.hpp"
#include "balancebot/runtime/startup.hpp"

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace bb {

/// Told that the loop is alive, for a watchdog outside it (`balancebot run`:
/// the supervisor's Heartbeat, robot/supervisor.hpp). Both calls must be cheap
/// and must not block.
class LoopHeartbeat {
 public:
  virtual ~LoopHeartbeat() = default;
  virtual void beat() noexcept = 0;  ///< after each tick's command went to the backend
  virtual void rest() noexcept = 0;  ///< once, when the loop has ended and halted the backend
};

struct RuntimeOptions {
  double dt_s = 0.01;          ///< control period
  double duration_s = 10.0;    ///< stop once the tick time reaches this
  bool stop_on_fall = true;    ///< stop one tick after the ground truth says fallen
  double after_fall_s = 0.0;   ///< with stop_on_fall: run this much longer after the fall (the body lying)
  RuntimeParams params;        ///< deadline accounting
  StartupPlan startup;
  ArmRequests* requests = nullptr;        ///< arm/disarm from outside the loop (may be null)
  TelemetrySink* sink = nullptr;          ///< where rows go (may be null)
  /// Each row after the sink has it, for the run's metrics (may be empty):
  /// the metrics are computed as the rows go by, never from rows kept.
  std::function<void(const TelemetryRow&)> observe;
  /// Set from outside the loop (a signal handler: the flag must be lock-free)
  /// to end the run after the current tick; the backend is halted as on every way out.
  const std::atomic<bool>* stop = nullptr;
  /// A ground station (runtime/live_control.hpp; may be null): mission start
  /// and stop, driving with a deadman, new constants swapped in between ticks.
  LiveControl* live = nullptr;
  LoopHeartbeat* heartbeat = nullptr;  ///< may be null
};

struct RunResult {
  double end_time_s = 0.0;     ///< time of the last row
  std::int64_t ticks = 0;      ///< ticks run (rows written)
  bool fell = false;           ///< the ground truth says fallen after the last tick
  std::optional<GroundTruth> final_truth;  ///< the last truth the backend gave (the last tick's in the simulator)
  std::uint32_t faults_seen = 0;  ///< OR of every tick's injected-fault mask (simulator)
  std::int64_t overruns = 0;      ///< ticks whose duration exceeded the period
  double max_tick_duration_s = 0.0;
  bool stopped = false;           ///< ended by RuntimeOptions::stop
  bool diverged = false;          ///< ended because the simulated state became non-finite (GroundTruth::diverged)
  ControlState final_state;       ///< the controller after the last tick
};

/// Runs `mission` on `backend` with the controller `constants` (see the file comment).
/// @throws BackendError from the backend (after halting it).
RunResult run_mission(Backend& backend, Mission& mission, const ControlConstants& constants, const RuntimeOptions& options);

}  // namespace bb
