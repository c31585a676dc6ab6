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

nlohmann::json square_metrics(const TelemetryRows& rows, const WaypointMission& mission, double side_m, int laps,
                              const std::string& direction, const ControllerConfig& config, const RunResult& run) {
  const bool ccw = direction != "cw";
  // The path metrics use the ticks from the start of the path on.
  std::vector<Point2> truth_samples;
  std::array<std::vector<Point2>, 3> odo_samples;
  const double from = mission.follow_start_s();
  for (const TelemetryRow& r : rows) {
    if (!(r.t >= from)) continue;
    if (std::isfinite(r.true_x) && std::isfinite(r.true_y)) truth_samples.push_back({r.true_x, r.true_y});
    odo_samples[0].push_back({r.odo_arc_x, r.odo_arc_y});
    odo_samples[1].push_back({r.odo_icr_x, r.odo_icr_y});
    odo_samples[2].push_back({r.odo_gyro_x, r.odo_gyro_y});
  }

  const std::vector<Point2> reference = [&] {
    std::vector<Point2> r;
    for (const Waypoint& w : square_corners(side_m, ccw)) r.push_back({w.x_m, w.y_m});
    return r;
  }();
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
  if (!truth_samples.empty()) m["path"] = path_json(path_error(reference, truth_samples));
  if (g) m["end_error"] = pose_error_json(end_error(goal, truth));
  const OdometryTracker& odo = run.final_state.odo;
  const OdometryModel models[3] = {OdometryModel::arc, OdometryModel::icr, OdometryModel::gyro};
  nlohmann::json per_model = nlohmann::json::object();
  for (int i = 0; i < 3; ++i) {
    const Pose2& p = odo.pose(models[i]);
    nlohmann::json j;
    const auto& samples = odo_samples[static_cast<std::size_t>(i)];
    if (!samples.empty()) j["path"] = path_json(path_error(reference, samples));
    j["end_error"] = pose_error_json(end_error(goal, p));
    if (g) j["drift"] = pose_error_json(odometry_drift(p, truth));
    j["final_pose"] = {{"x_m", p.x_m}, {"y_m", p.y_m}, {"psi_rad", p.psi_rad}};
    per_model[std::string(to_string(models[i]))] = j;
  }
  m["odometry"] = per_model;
  return m;
}

nlohmann::json waypoints_metrics(const TelemetryRows& rows, const WaypointMission& mission, const std::vector<Waypoint>& waypoints,
                                 const std::string& file, const ControllerConfig& config, const RunResult& run) {
  std::vector<Point2> reference{{0.0, 0.0}}, truth_samples;
  for (const Waypoint& w : waypoints) reference.push_back({w.x_m, w.y_m});
  const double from = mission.follow_start_s();
  for (const TelemetryRow& r : rows)
    if (r.t >= from && std::isfinite(r.true_x) && std::isfinite(r.true_y)) truth_samples.push_back({r.true_x, r.true_y});
  nlohmann::json m = nlohmann::json::object();
  nlohmann::json points = nlohmann::json::array();
  for (const Waypoint& w : waypoints) points.push_back({w.x_m, w.y_m});
  m["waypoints"] = {{"file", file},
                    {"points", points},
                    {"count", waypoints.size()},
                    {"completed", mission.completed()},
                    {"follow_time_s", std::isfinite(mission.follow_time_s()) ? nlohmann::json(mission.follow_time_s()) : nlohmann::json(nullptr)}};
  m["odometry_model"] = to_string(config.odometry.model);
  if (truth_samples.size() >= 2) m["path"] = path_json(path_error(reference, truth_samples));
  if (run.final_truth) {
    const Waypoint& last = waypoints.back();
    const GroundTruth& g = *run.final_truth;
    const Pose2 goal{last.x_m, last.y_m, std::isfinite(last.heading_rad) ? last.heading_rad : g.psi_rad};
    m["end_error"] = pose_error_json(end_error(goal, Pose2{g.x_m, g.y_m, g.psi_rad}));
  }
  return m;
}

}  // namespace bb
