#include "balancebot/runtime/mission.hpp"

#include <utility>

namespace bb {

MissionOutput StepMission::update(const MissionInput& in) {
  MissionOutput out;
  if (in.t_s < at_s_ - 1e-9) return out;
  ControlReference& r = out.ref;
  switch (kind_) {
    case StepKind::theta:
      r.linear = LinearRef::none;
      r.theta_offset_rad = value_;
      break;
    case StepKind::position:
      r.linear = LinearRef::position;
      r.position_m = value_;
      break;
    case StepKind::velocity:
      r.linear = LinearRef::velocity;
      r.velocity_mps = value_;
      break;
    case StepKind::heading:
      r.turn = TurnRef::heading;
      r.heading_rad = value_;
      break;
  }
  return out;
}

MissionOutput RcMission::update(const MissionInput& in) {
  MissionOutput out;
  out.ref.use_rc = in.t_s >= from_s_;
  return out;
}

WaypointMission::WaypointMission(const PlanningParams& planning, std::vector<Waypoint> waypoints, double settle_s,
                                 double final_hold_s)
    : planner_(planning, std::move(waypoints)), settle_s_(settle_s), final_hold_s_(final_hold_s) {}

MissionOutput WaypointMission::update(const MissionInput& in) {
  MissionOutput out;
  const ControlState& s = *in.state;
  const double t = in.t_s;
  switch (phase_) {
    case Phase::arming:
      if (s.safety.mode == SafetyMode::armed) {  // fully armed: soft start over
        phase_ = Phase::settling;
        phase_t0_ = t;
      }
      break;
    case Phase::settling:
      if (t - phase_t0_ >= settle_s_) {
        phase_ = Phase::following;
        planner_.start(s.odo.pose(), s.odo.distance_m(), t);
        follow_t0_ = t;
      }
      break;
    default: break;
  }
  if (phase_ == Phase::following || phase_ == Phase::final_hold) {
    const MotionReference mr = planner_.update(s.odo.pose(), s.odo.distance_m(), t);
    ControlReference& ref = out.ref;
    ref.linear = LinearRef::path;
    ref.position_m = mr.distance_m;
    ref.velocity_mps = mr.velocity_mps;
    ref.turn = TurnRef::path;
    ref.heading_rad = mr.heading_rad;
    ref.turn_rate_radps = mr.yaw_rate_radps;
    out.path_x_m = mr.path_x_m;
    out.path_y_m = mr.path_y_m;
    if (phase_ == Phase::following && mr.done) {
      phase_ = Phase::final_hold;
      phase_t0_ = t;
      follow_time_s_ = t - follow_t0_;
      completed_ = true;
    } else if (phase_ == Phase::final_hold && t - phase_t0_ >= final_hold_s_) {
      phase_ = Phase::finished;
    }
  }
  return out;
}

void WaypointMission::report(nlohmann::json& metrics) const {
  metrics["path_completed"] = completed_;
  metrics["follow_time_s"] = follow_time_s_ == follow_time_s_ ? nlohmann::json(follow_time_s_) : nlohmann::json(nullptr);
}

}  // namespace bb
