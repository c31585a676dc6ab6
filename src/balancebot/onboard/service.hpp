#pragma once
/// @file service.hpp
/// `balancebot run --service FILE`: the robot's service (docs/service.md,
/// packaging/balancebot.service). It reads and checks the service file, the
/// robot configuration and the board first; any of them wrong, it says why on
/// stderr, blinks the red LED until a signal and returns 1 (it never arms).
/// Otherwise it waits disarmed: each turn of its loop is one run_robot() in
/// service mode (RobotRunOptions::service): PAUSE arms and disarms, MODE
/// before arming selects the next mission of the list. An armed session's
/// outputs are written in RUNS_DIR/.incoming-PID/ and renamed to
/// RUNS_DIR/YYYYmmdd-HHMMSS[-N]/ (the time it was armed, local time) when
/// complete; then only the newest keep_runs run folders are kept. One line on
/// stderr per run (start, end, reason). SIGINT, SIGTERM, SIGHUP and SIGQUIT
/// end it cleanly (the current run's motors off and its outputs kept).

#include "balancebot/onboard/robot_run.hpp"
#include "balancebot/onboard/service_file.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

namespace bb {

struct ServiceOptions {
  std::string service_path;  ///< the service file
  /// What the command line adds: board (overrides the file's; pil to rehearse),
  /// root, seed, supervise, rc_script, pil_buttons, out_dir (pil: the simulated
  /// devices go under DIR/devices), log (stderr).
  RobotRunOptions base;
  /// Adds to a finished run's folder what the command line adds to a run's
  /// (report.html), rewriting summary.json; may be empty.
  std::function<void(const std::string& dir, nlohmann::json& summary)> finish_run;
};

/// Runs the service until a signal (or, with a button script, until a second
/// after its last line). Returns the exit status: 0 after a clean stop, 1
/// after refusing a bad configuration or a run that failed.
int run_service(const ServiceOptions& options);

/// Whether `name` is a run folder's name: YYYYmmdd-HHMMSS or YYYYmmdd-HHMMSS-N.
bool is_run_folder_name(const std::string& name);

/// Removes the oldest run folders of `dir` (by name) until `keep` are left;
/// other entries are left alone. Returns the names removed, oldest first.
std::vector<std::string> rotate_runs(const std::string& dir, int keep);

/// `dir`/`stamp`, or `dir`/`stamp`-2, -3, ... the first that does not exist.
std::string unique_run_folder(const std::string& dir, const std::string& stamp);

}  // namespace bb
