#pragma once
/// @file square_scenario.hpp
/// Scenario `square` (report §III.D): the robot starts upright at rest at the
/// origin facing +x, calibrates its gyro bias while still (disarmed), arms,
/// settles, then follows a square of side --side (default 1 m) --laps times
/// (default 1) --direction ccw|cw by rotate-translate-rotate on its odometry
/// (planning/rtr.hpp), the outer loops driving on travelled distance and
/// odometry heading (control step LinearRef::path, TurnRef::path). It runs until
/// the planner is done (or --duration, or a fall).
///
/// summary.json adds, against ground truth (missions/summaries.hpp square_metrics):
///   square: side_m, laps, direction, completed, follow_time_s
///   path: eq46_error_m, eq47_dx_m, eq47_dy_m, rms_cross_track_m, max_cross_track_m, samples
///         (true path against the reference square)
///   end_error: x_m, y_m, distance_m, heading_rad (goal minus true final pose, eq. 48 corrected)
///   odometry_model: the model that fed the controller
///   odometry.{arc,icr,gyro}: path (the model's own trajectory against the square),
///         end_error (goal minus the model's final pose), drift (model minus truth at the end)

#include "balancebot/planning/rtr.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <string>

namespace bb {

ScenarioOutcome run_square(ScenarioContext& ctx);

/// `waypoints`: rotate-translate-rotate through the waypoints of --waypoints FILE
/// (missions/input_files.hpp load_waypoints: CSV or YAML), from the origin facing +x.
/// Metrics: "waypoints" {file, count, completed, follow_time_s}, "path" (cross-track
/// error of the true path against the polyline origin -> waypoints), "end_error"
/// (true final pose against the last waypoint).
ScenarioOutcome run_waypoints(ScenarioContext& ctx);


}  // namespace bb
