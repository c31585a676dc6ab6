#pragma once
/// @file summaries.hpp
/// The parts of summary.json a mission reports on any backend (`sim`, `run`,
/// `run --board pil`): the safety layer's end state and the path metrics of
/// the square and of a waypoint list (report §II.D–E), computed from the run's
/// telemetry rows, taken as the run makes them, and its result.

#include "balancebot/control/controller_config.hpp"
#include "balancebot/analysis/path_metrics.hpp"
#include "balancebot/analysis/run_metrics.hpp"
#include "balancebot/runtime/mission.hpp"
#include "balancebot/runtime/runtime.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

namespace bb {

/// summary.json's "safety": final_mode, final_reason, armed_at_end, transitions.
nlohmann::json safety_summary(const RunResult& run);

/// The path a waypoint mission follows, measured row by row from its start
/// (WaypointMission::follow_start_s) on: the true axle position and, for the
/// square, each odometry model's position, against the reference polyline.
class PathTracker {
 public:
  /// The square's corners (closed) with the odometry models' paths.
  static PathTracker square(const WaypointMission& mission, double side_m, const std::string& direction);
  /// The polyline from the origin through the points, the truth only.
  static PathTracker waypoints(const WaypointMission& mission, const std::vector<Waypoint>& waypoints);
  void add(const TelemetryRow& r);

  PathErrorTracker truth;
  std::array<PathErrorTracker, 3> odometry;  ///< arc, icr, gyro

 private:
  PathTracker(const WaypointMission& mission, const std::vector<Point2>& reference, bool with_odometry);
  const WaypointMission* mission_;
  bool with_odometry_;
};

/// The square's summary keys: "square" (side, laps, direction, completed,
/// follow time), "odometry_model", "path" (the true path against the square's
/// corners, from the start of the path on), "end_error" (the true end pose
/// against the start) and "odometry" (each model's path, end error, drift
/// against the truth and final pose).
nlohmann::json square_metrics(const PathTracker& path, const WaypointMission& mission, double side_m, int laps,
                              const std::string& direction, const ControllerConfig& config, const RunResult& run);

/// A waypoint list's summary keys: "waypoints" (file, points, count,
/// completed, follow time), "odometry_model", "path" (the true path against
/// the polyline from the origin through the points) and "end_error" (against
/// the last point, and its heading when it has one).
nlohmann::json waypoints_metrics(const PathTracker& path, const WaypointMission& mission, const std::vector<Waypoint>& waypoints,
                                 const std::string& file, const ControllerConfig& config, const RunResult& run);

}  // namespace bb
