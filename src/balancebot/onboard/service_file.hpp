#pragma once
/// @file service_file.hpp
/// The service's file (`balancebot run --service FILE`, by default
/// /etc/balancebot/service.yaml; docs/service.md): which configuration and
/// board the service runs, the missions MODE steps through, where the runs go
/// and how many are kept. Read with the parameter visitors of the robot
/// configuration (params/yaml_visitors.hpp): every issue with file, line, key
/// and reason, unknown keys with "did you mean", duplicate keys refused.

#include "balancebot/core/param_visitor.hpp"
#include "balancebot/params/issues.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bb {

enum class ServiceDirection { ccw, cw };

/// The square mission's shape.
struct ServiceSquare {
  double side_m = 1.0;
  int laps = 1;
  ServiceDirection direction = ServiceDirection::ccw;

  template <class V>
  void visit(V& v) {
    v.num("side_m", side_m, "m", Range::closed(0.1, 20.0), "side of the square");
    v.integer("laps", laps, "", Range::closed(1, 100), "laps of the square");
    v.choice("direction", direction, {{"ccw", ServiceDirection::ccw}, {"cw", ServiceDirection::cw}}, "the way round");
  }
};

struct ServiceFile {
  std::string config;  ///< the robot configuration file (required)
  std::string board = "auto";  ///< auto: the built-in board `board --detect` finds; a built-in name or a board file
  std::vector<std::string> missions{"balance", "square", "rc"};  ///< what MODE steps through, in order
  std::string runs_dir = "/var/lib/balancebot/runs";
  int keep_runs = 20;  ///< the newest N run folders kept
  ServiceSquare square;
  std::string rc_calibration;  ///< DSM calibration file (empty: nominal stick travel)

  /// The keys the visitors read (`missions`, a list, is read on its own).
  template <class V>
  void visit(V& v) {
    v.text("config", config, "the robot configuration file");
    v.text("board", board, "auto, a built-in board name or a board file");
    v.text("runs_dir", runs_dir, "where each run's folder goes");
    v.integer("keep_runs", keep_runs, "", Range::closed(1, 10000), "the newest run folders kept");
    v.section("square", square, "the square mission", Presence::optional);
    v.text("rc_calibration", rc_calibration, "DSM calibration file written by rc-calibrate");
  }
};

/// The missions a service can step through.
const std::vector<std::string>& service_missions();

/// The service file is wrong: what() is "invalid service file:" and one line per issue.
class ServiceFileError : public IssuesError {
 public:
  explicit ServiceFileError(std::vector<ConfigIssue> issues) : IssuesError("invalid service file", std::move(issues)) {}
};

/// @throws ServiceFileError listing every problem.
ServiceFile parse_service_file(const std::string& text, const std::string& source);
/// @throws ServiceFileError (also for a file that cannot be read).
ServiceFile load_service_file(const std::string& path);

/// "ccw" or "cw".
const char* to_string(ServiceDirection d);

}  // namespace bb
