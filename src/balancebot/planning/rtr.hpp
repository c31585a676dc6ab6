#pragma once
/// @file rtr.hpp
/// Rotate-translate-rotate waypoint following (report §II.C.4, §III.D) on the
/// odometry estimate: for each waypoint, turn in place to face it, drive to it in
/// a straight line, and (if it has one) turn to its final heading. Each segment
/// is a SmoothProfile in heading or travelled distance, planned from the
/// odometry pose when the segment starts, so the error of one segment does not
/// carry into the next. After each segment the references hold until the error
/// has stayed within tolerance for `settle_time_s` (or `segment_timeout_s` has
/// passed), then the next segment starts.
///
/// The planner produces per-tick references for the outer loops of the control
/// step: travelled distance d (report eq. 44) with its rate, and heading psi
/// (eq. 45, continuous, not wrapped) with its rate. While translating, the
/// heading reference is the line's heading minus
/// atan(k e_lat), clamped to +-max_cross_track_correction_rad, where e_lat is
/// the odometry's lateral offset from the line (left +): it steers back onto the
/// line.
///
/// `update` does not allocate or throw (control-step safe); the waypoint list is
/// given at construction.

#include "balancebot/estimation/odometry.hpp"
#include "balancebot/planning/planning_params.hpp"
#include "balancebot/planning/profile.hpp"

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace bb {

struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
  /// Final heading at this waypoint (rad, + counter-clockwise); NaN = none (no final rotation).
  double heading_rad = std::numeric_limits<double>::quiet_NaN();
};

/// What the outer loops follow this tick.
struct MotionReference {
  double distance_m = 0.0;      ///< travelled-distance reference (eq. 44)
  double velocity_mps = 0.0;    ///< its rate
  double heading_rad = 0.0;     ///< heading reference (continuous)
  double yaw_rate_radps = 0.0;  ///< its rate
  /// The reference point on the planned path (for logs): along the line while
  /// translating, the corner being turned at while turning in place (the start
  /// pose before the first line), the last waypoint when finished.
  double path_x_m = 0.0;
  double path_y_m = 0.0;
  bool done = false;            ///< every waypoint reached and settled
};

enum class SegmentKind { face, translate, final_heading, finished };

class RtrPlanner {
 public:
  RtrPlanner() = default;
  RtrPlanner(const PlanningParams& params, std::vector<Waypoint> waypoints);

  /// Starts following from the current odometry pose and travelled distance at time t.
  void start(const Pose2& pose, double distance_m, double t_s);

  /// One tick: the references for the odometry pose and distance at time t.
  /// Before start() (or with no waypoints) it holds the first pose it sees.
  MotionReference update(const Pose2& pose, double distance_m, double t_s);

  [[nodiscard]] bool done() const { return kind_ == SegmentKind::finished; }
  [[nodiscard]] std::size_t waypoint_index() const { return index_; }
  [[nodiscard]] SegmentKind segment() const { return kind_; }
  [[nodiscard]] const std::vector<Waypoint>& waypoints() const { return waypoints_; }

 private:
  void begin_segment(SegmentKind kind, const Pose2& pose, double distance_m, double t_s);
  /// A turn in place from the pose's heading to `target_rad` (continuous), at `distance_m`.
  void begin_turn(const Pose2& pose, double target_rad, double distance_m);
  void advance(const Pose2& pose, double distance_m, double t_s);

  PlanningParams p_{};
  std::vector<Waypoint> waypoints_;
  std::size_t index_ = 0;
  SegmentKind kind_ = SegmentKind::finished;
  bool started_ = false;
  SmoothProfile profile_{};
  double t0_ = 0.0;              // segment start time
  double heading0_ = 0.0;        // heading at the segment start (rotation) / line heading (translation)
  double distance0_ = 0.0;       // travelled distance at the segment start
  double x0_ = 0.0, y0_ = 0.0;   // line start (translation)
  double corner_x_ = 0.0, corner_y_ = 0.0;  // the point the robot stands at while it turns, and when finished
  double hold_heading_ = 0.0;    // references held after the profile
  double hold_distance_ = 0.0;
  double settled_since_ = -1.0;  // time the error entered the tolerance, -1 = not in it
};

/// The waypoints of a square of side `side_m` driven `laps` times from the origin
/// facing +x: counter-clockwise (left turns) through (L,0), (L,L), (0,L), (0,0),
/// or clockwise through (L,0), (L,-L), (0,-L), (0,0). The last waypoint has the
/// final heading of the start (0 rad plus the laps' turns, continuous).
/// @throws std::invalid_argument if side_m <= 0 or laps < 1.
std::vector<Waypoint> square_waypoints(double side_m, int laps, bool ccw);

/// The closed reference polyline of that square (one lap: 5 points).
std::vector<Waypoint> square_corners(double side_m, bool ccw);

}  // namespace bb
