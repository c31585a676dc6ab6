#include "balancebot/missions/summaries.hpp"

#include "balancebot/analysis/path_metrics.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/planning/rtr.hpp"

#include <array>
#include <cmath>

namespace bb {
namespace {

nlohmann::json path_json(const PathErrorMetrics& m) {
  return {{"eq46_error_m", m.process_error_m}, {"eq47_dx_m", m.process_dx_m},   {"eq47_dy_m", m.process_dy_m},
          {"rms_cross_track_m", m.rms_cross_track_m}, {"max_cross_track_m", m.max_cross_track_m}, {"samples", m.samples}};
}

nlohmann::json pose_error_json(const PoseError& e) {
  return {{"x_m", e.dx_m}, {"y_m", e.dy_m}, {"distance_m", e.distance_m}, {"heading_rad", e.dpsi_rad}};
}


}  // namespace

nlohmann::json safety_summary(const RunResult& run) {
  const SafetyState& s = run.final_state.safety;
  return {{"final_mode", to_string(s.mode)},
          {"final_reason", to_string(s.reason)},
          {"armed_at_end", is_armed(s.mode)},
          {"transitions", s.transitions}};
}

namespace {
std::vector<Point2> square_reference(double side_m, const std::string& direction) {
  std::vector<Point2> r;
  for (const Waypoint& w : square_corners(side_m, direction != "cw")) r.push_back({w.x_m, w.y_m});
  return r;
}

std::vector<Point2> waypoints_reference(const std::vector<Waypoint>& waypoints) {
  std::vector<Point2> r{{0.0, 0.0}};
  for (const Waypoint& w : waypoints) r.push_back({w.x_m, w.y_m});
  return r;
}
}  // namespace

PathTracker::PathTracker(const WaypointMission& mission, const std::vector<Point2>& reference, bool with_odometry)
    : truth(reference), odometry{PathErrorTracker(reference), PathErrorTracker(reference), PathErrorTracker(reference)},
      mission_(&mission), with_odometry_(with_odometry) {}

PathTracker PathTracker::square(const WaypointMission& mission, double side_m, const std::string& direction) {
  return PathTracker(mission, square_reference(side_m, direction), true);
}

PathTracker PathTracker::waypoints(const WaypointMission& mission, const std::vector<Waypoint>& waypoints) {
  return PathTracker(mission, waypoints_reference(waypoints), false);
}

void PathTracker::add(const TelemetryRow& r) {
  // The start is NaN until the path starts, so rows before it compare false.
  if (!(r.t >= mission_->follow_start_s())) return;
  if (std::isfinite(r.true_x) && std::isfinite(r.true_y)) truth.add({r.true_x, r.true_y});
  if (!with_odometry_) return;
  odometry[0].add({r.odo_arc_x, r.odo_arc_y});
  odometry[1].add({r.odo_icr_x, r.odo_icr_y});
  odometry[2].add({r.odo_gyro_x, r.odo_gyro_y});
}

nlohmann::json square_metrics(const PathTracker& path, const WaypointMission& mission, double side_m, int laps,
                              const std::string& direction, const ControllerConfig& config, const RunResult& run) {
  const Pose2 goal{0.0, 0.0, 0.0};
  const std::optional<GroundTruth> g = run.final_truth;
  const Pose2 truth = g ? Pose2{g->x_m, g->y_m, g->psi_rad} : Pose2{};
  nlohmann::json m = nlohmann::json::object();
  m["square"] = {{"side_m", side_m},
                 {"laps", laps},
                 {"direction", direction},
                 {"completed", mission.completed()},
                 {"follow_time_s", mission.follow_time_s()}};
  m["odometry_model"] = to_string(config.odometry.model);
  if (path.truth.samples() > 0) m["path"] = path_json(path.truth.result());
  if (g) m["end_error"] = pose_error_json(end_error(goal, truth));
  const OdometryTracker& odo = run.final_state.odo;
  const OdometryModel models[3] = {OdometryModel::arc, OdometryModel::icr, OdometryModel::gyro};
  nlohmann::json per_model = nlohmann::json::object();
  for (int i = 0; i < 3; ++i) {
    const Pose2& p = odo.pose(models[i]);
    nlohmann::json j;
    const PathErrorTracker& samples = path.odometry[static_cast<std::size_t>(i)];
    if (samples.samples() > 0) j["path"] = path_json(samples.result());
    j["end_error"] = pose_error_json(end_error(goal, p));
    if (g) j["drift"] = pose_error_json(odometry_drift(p, truth));
    j["final_pose"] = {{"x_m", p.x_m}, {"y_m", p.y_m}, {"psi_rad", p.psi_rad}};
    per_model[std::string(to_string(models[i]))] = j;
  }
  m["odometry"] = per_model;
  return m;
}

nlohmann::json waypoints_metrics(const PathTracker& path, const WaypointMission& mission, const std::vector<Waypoint>& waypoints,
                                 const std::string& file, const ControllerConfig& config, const RunResult& run) {
  nlohmann::json m = nlohmann::json::object();
  nlohmann::json points = nlohmann::json::array();
  for (const Waypoint& w : waypoints) points.push_back({w.x_m, w.y_m});
  m["waypoints"] = {{"file", file},
                    {"points", points},
                    {"count", waypoints.size()},
                    {"completed", mission.completed()},
                    {"follow_time_s", std::isfinite(mission.follow_time_s()) ? nlohmann::json(mission.follow_time_s()) : nlohmann::json(nullptr)}};
  m["odometry_model"] = to_string(config.odometry.model);
  if (path.truth.samples() >= 2) m["path"] = path_json(path.truth.result());
  if (run.final_truth) {
    const Waypoint& last = waypoints.back();
    const GroundTruth& g = *run.final_truth;
    const Pose2 goal{last.x_m, last.y_m, std::isfinite(last.heading_rad) ? last.heading_rad : g.psi_rad};
    m["end_error"] = pose_error_json(end_error(goal, Pose2{g.x_m, g.y_m, g.psi_rad}));
  }
  return m;
}

}  // namespace bb
