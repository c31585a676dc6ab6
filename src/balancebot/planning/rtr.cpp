#include "balancebot/planning/rtr.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bb {

RtrPlanner::RtrPlanner(const PlanningParams& params, std::vector<Waypoint> waypoints)
    : p_(params), waypoints_(std::move(waypoints)) {}

void RtrPlanner::start(const Pose2& pose, double distance_m, double t_s) {
  started_ = true;
  index_ = 0;
  hold_heading_ = pose.psi_rad;
  hold_distance_ = distance_m;
  x0_ = pose.x_m;
  y0_ = pose.y_m;
  corner_x_ = pose.x_m;
  corner_y_ = pose.y_m;
  if (waypoints_.empty()) {
    kind_ = SegmentKind::finished;
    return;
  }
  begin_segment(SegmentKind::face, pose, distance_m, t_s);
}

void RtrPlanner::begin_segment(SegmentKind kind, const Pose2& pose, double distance_m, double t_s) {
  // Skip segments with nothing to do; the loop ends at a segment that moves or at the end.
  while (true) {
    if (index_ >= waypoints_.size()) {
      kind_ = SegmentKind::finished;
      return;
    }
    const Waypoint& w = waypoints_[index_];
    const double dx = w.x_m - pose.x_m, dy = w.y_m - pose.y_m;
    const double dist = std::hypot(dx, dy);
    kind_ = kind;
    t0_ = t_s;
    distance0_ = distance_m;
    settled_since_ = -1.0;
    if (kind == SegmentKind::face || kind == SegmentKind::translate) {
      if (dist < p_.position_tolerance_m) {  // already there: straight to the final heading
        corner_x_ = w.x_m;
        corner_y_ = w.y_m;
        kind = SegmentKind::final_heading;
        continue;
      }
      const double bearing = pose.psi_rad + wrap_angle(std::atan2(dy, dx) - pose.psi_rad);
      if (kind == SegmentKind::face) {
        if (std::abs(bearing - pose.psi_rad) < p_.heading_tolerance_rad) {  // already facing it
          kind = SegmentKind::translate;
          continue;
        }
        begin_turn(pose, bearing, distance_m);
      } else {
        heading0_ = pose.psi_rad + wrap_angle(std::atan2(dy, dx) - pose.psi_rad);
        x0_ = pose.x_m;
        y0_ = pose.y_m;
        profile_ = SmoothProfile(dist, p_.max_speed_mps, p_.max_accel_mps2);
        hold_heading_ = heading0_;
        hold_distance_ = distance_m + dist;
      }
      return;
    }
    if (kind == SegmentKind::final_heading) {
      if (!std::isfinite(w.heading_rad)) {
        ++index_;
        kind = SegmentKind::face;
        continue;
      }
      const double target = pose.psi_rad + wrap_angle(w.heading_rad - pose.psi_rad);
      if (std::abs(target - pose.psi_rad) < p_.heading_tolerance_rad) {  // already at the heading
        ++index_;
        kind = SegmentKind::face;
        continue;
      }
      begin_turn(pose, target, distance_m);
      return;
    }
    return;  // finished
  }
}

void RtrPlanner::begin_turn(const Pose2& pose, double target_rad, double distance_m) {
  heading0_ = pose.psi_rad;
  profile_ = SmoothProfile(target_rad - pose.psi_rad, p_.max_yaw_rate_radps, p_.max_yaw_accel_radps2);
  hold_heading_ = target_rad;
  hold_distance_ = distance_m;
}

void RtrPlanner::advance(const Pose2& pose, double distance_m, double t_s) {
  switch (kind_) {
    case SegmentKind::face: begin_segment(SegmentKind::translate, pose, distance_m, t_s); break;
    case SegmentKind::translate:
      // The line ends at its waypoint: that is the corner of the turns that follow.
      corner_x_ = waypoints_[index_].x_m;
      corner_y_ = waypoints_[index_].y_m;
      begin_segment(SegmentKind::final_heading, pose, distance_m, t_s);
      break;
    case SegmentKind::final_heading:
      ++index_;
      begin_segment(SegmentKind::face, pose, distance_m, t_s);
      break;
    case SegmentKind::finished: break;
  }
}

MotionReference RtrPlanner::update(const Pose2& pose, double distance_m, double t_s) {
  if (!started_) start(pose, distance_m, t_s);
  MotionReference r;
  r.heading_rad = hold_heading_;
  r.distance_m = hold_distance_;
  r.path_x_m = corner_x_;
  r.path_y_m = corner_y_;
  if (kind_ == SegmentKind::finished) {
    r.done = true;
    return r;
  }
  const double tau = t_s - t0_;
  const ProfileSample s = profile_.at(tau);
  const bool profile_over = tau >= profile_.duration();
  if (kind_ == SegmentKind::translate) {
    const double c = std::cos(heading0_), sn = std::sin(heading0_);
    r.distance_m = distance0_ + s.position;
    r.velocity_mps = s.velocity;
    r.path_x_m = x0_ + c * s.position;
    r.path_y_m = y0_ + sn * s.position;
    const double e_lat = -sn * (pose.x_m - x0_) + c * (pose.y_m - y0_);
    const double corr = std::clamp(std::atan(p_.cross_track_gain_radpm * e_lat), -p_.max_cross_track_correction_rad,
                                   p_.max_cross_track_correction_rad);
    r.heading_rad = heading0_ - corr;
  } else {
    r.heading_rad = heading0_ + s.position;
    r.yaw_rate_radps = s.velocity;
    r.distance_m = distance0_;
  }
  if (profile_over) {
    const bool within = kind_ == SegmentKind::translate
                            ? std::abs(distance_m - hold_distance_) < p_.position_tolerance_m
                            : std::abs(pose.psi_rad - hold_heading_) < p_.heading_tolerance_rad;
    if (!within) {
      settled_since_ = -1.0;
    } else if (settled_since_ < 0.0) {
      settled_since_ = t_s;
    }
    const bool settled = settled_since_ >= 0.0 && t_s - settled_since_ >= p_.settle_time_s - 1e-9;
    const bool timed_out = tau - profile_.duration() >= p_.segment_timeout_s;
    if (settled || timed_out) {
      advance(pose, distance_m, t_s);
      if (kind_ == SegmentKind::finished) r.done = true;
    }
  }
  return r;
}

std::vector<Waypoint> square_waypoints(double side_m, int laps, bool ccw) {
  if (!(side_m > 0.0) || !std::isfinite(side_m)) throw std::invalid_argument("square: the side must be > 0");
  if (laps < 1) throw std::invalid_argument("square: laps must be >= 1");
  const double s = ccw ? 1.0 : -1.0;
  std::vector<Waypoint> w;
  for (int lap = 0; lap < laps; ++lap) {
    w.push_back({side_m, 0.0});
    w.push_back({side_m, s * side_m});
    w.push_back({0.0, s * side_m});
    w.push_back({0.0, 0.0});
  }
  w.back().heading_rad = 0.0;
  return w;
}

std::vector<Waypoint> square_corners(double side_m, bool ccw) {
  const double s = ccw ? 1.0 : -1.0;
  return {{0.0, 0.0}, {side_m, 0.0}, {side_m, s * side_m}, {0.0, s * side_m}, {0.0, 0.0}};
}

}  // namespace bb
