#pragma once
/// @file robot_run.hpp
/// `balancebot run`: a mission on the robot, through its drivers (docs/robot.md).
///
/// run_robot() is the whole command:
///  1. loads the configuration and the board (a file, a built-in name, the one
///     `board --detect` finds, or `pil`: processor in the loop, the built-in
///     BeagleBone Blue board over simulated devices under DIR/devices/);
///  2. prepares the motor cut-off (every PWM channel's duty_cycle and enable,
///     exported first where needed) and forks the control process under the
///     supervisor (robot/supervisor.hpp): whatever ends the control process,
///     the supervisor writes 0 to those files at once;
///  3. the control process writes its pid to DIR/run.pid, locks its memory,
///     takes SCHED_FIFO at runtime.rt_priority (a warning when not permitted),
///     opens every driver (motors first, forced off; any failure names the
///     device, path and errno text, and the motors are never enabled), and runs
///     the mission with the runtime's tick loop (runtime/runtime.hpp), paced by
///     the IMU's data-ready edge. SIGINT, SIGTERM, SIGHUP and SIGQUIT end the
///     loop after the current tick, motors halted. PAUSE arms and disarms; the
///     green LED shows armed, the red one disarmed (blinking after a safety trip);
///  4. DIR/telemetry.csv (rows leave the loop through the asynchronous writer,
///     which drops rather than blocks when it falls behind), DIR/config.yaml and
///     DIR/summary.json, as `balancebot sim` writes them; the caller adds the report.
///
/// Missions: balance (hold position), square (rotate-translate-rotate around a
/// --side square), waypoints (--waypoints FILE), rc (drive with the radio).
/// On the robot the pick-up sequence or PAUSE arms; in processor in the loop
/// the start-up is the simulator scenario's (balance and rc: held upright, armed,
/// released; square and waypoints: armed at once), so `run --board pil` and
/// `sim --scenario` of the same mission and seed can be compared.

#include "balancebot/config/config.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/core/field_error.hpp"
#include "balancebot/io/telemetry.hpp"
#include "balancebot/onboard/button_script.hpp"
#include "balancebot/onboard/mocap_truth.hpp"
#include "balancebot/station/station.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace bb {

struct RobotRunOptions {
  std::string board;             ///< FILE, built-in NAME, "pil" or "pil:NAME"; empty: the built-in board --detect finds
  std::string root = "/";        ///< where the board's /sys and /dev paths are (robot only)
  std::string config_path;       ///< --config (empty: the seed robot)
  std::vector<std::string> sets; ///< --set
  /// pil: --plant-set, keys of the simulated robot only (applied over the
  /// configuration and `sets`): a rehearsal on a robot that differs from the
  /// one the controller is designed for
  std::vector<std::string> plant_sets;
  std::string mission = "balance";
  std::optional<ControllerKind> controller;
  std::optional<double> duration_s;  ///< default: until done (square, waypoints) or stopped (balance, rc on the robot)
  std::string out_dir = "run-out";
  std::string waypoints_path;    ///< --waypoints FILE (mission waypoints)
  double side_m = 1.0;           ///< square
  int laps = 1;                  ///< square
  std::string direction = "ccw"; ///< square
  std::string rc_script;         ///< pil: the radio's sticks over time, sent as DSM frames (mission rc needs it)
  std::string rc_calibration;    ///< DSM calibration file from `balancebot rc-calibrate` (default: nominal travel)
  std::optional<int> rt_priority;  ///< default: runtime.rt_priority
  bool fast = false;             ///< pil: no wall-clock pacing (not with mission rc)
  std::uint64_t seed = 1;        ///< pil: the simulated sensors' noise
  bool supervise = true;         ///< false: no supervisor process (debugging; the motor cut-off then depends on the process itself)
  std::function<void(const std::string&)> log;  ///< start-up and warning lines (stderr); may be empty
  /// A status display: called about five times a second with the newest
  /// telemetry row and the planned end of the run [s] (0: until stopped),
  /// from a thread of the control process that is never the loop's (the loop
  /// only copies the row into a lock-free ring). May be empty.
  std::function<void(const TelemetryRow& row, double end_s)> status;
  std::optional<StationOptions> live;  ///< --live / --listen: the ground station, in the control process (docs/live.md)
  std::optional<MocapSourceOptions> mocap;  ///< --mocap-udp / --mocap-serial: truth from motion capture
  /// pil: the supervisor watches the loop's ticks as on a robot (off by
  /// default there: the machine running the simulated devices is no
  /// real-time machine, and one stall of its scheduler past the watchdog
  /// would end the run)
  bool pil_watchdog = false;
  bool pil_mocap = false;        ///< pil: the simulated robot's pose is sent as relay frames to the --mocap-udp port
  /// One run of the service (onboard/service.hpp, docs/service.md): the run
  /// waits disarmed for PAUSE (in pil too: no start-up arming; the simulated
  /// robot is held upright until just after it is armed), MODE while not yet
  /// armed ends it (summary "service.end_reason" "mode"), the first disarm
  /// after arming ends it ("disarmed: REASON"), a finished mission keeps
  /// balancing until PAUSE disarms; while disarmed the green LED blinks
  /// service_mission + 1 times, then pauses.
  bool service = false;
  int service_mission = 0;       ///< the selected mission's index in the service's list (the blink code)
  std::vector<ButtonScriptLine> pil_buttons;  ///< pil: PAUSE and MODE over time (--pil-buttons)
  double pil_buttons_offset_s = 0.0;          ///< pil: the script's time at the run's tick 0
  std::string pil_devices_dir;   ///< pil: where the simulated devices go (default DIR/devices)
};

/// A bad option or option combination (exit code 2). The message names the
/// options by their RobotRunOptions fields, {field} in its template
/// (core/field_error.hpp); the command line renders them with its flags.
struct RobotRunError : FieldError {
  using FieldError::FieldError;
};

/// Runs the command (see the file comment) and returns summary.json as written.
/// @throws RobotRunError, ConfigError, BoardError for bad input;
///         std::runtime_error when the control process failed (its message is
///         on stderr; the summary, if written, says how it ended).
nlohmann::json run_robot(const RobotRunOptions& options);

/// The checks run_robot() makes before anything is written (options, board,
/// configuration, the mission's files), and nothing else.
/// @throws as run_robot().
void check_robot_run(const RobotRunOptions& options);

/// The missions run knows, for help text and errors.
const std::vector<std::string>& robot_missions();

}  // namespace bb
