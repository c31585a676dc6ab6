#pragma once
/// @file path_metrics.hpp
/// How well a robot followed a reference path, measured against ground truth
/// (report §III.D, eq. 46-48, with the reading notes' corrections).
///
/// The reference path is a polyline (a closed square repeats its first point at
/// the end). For each ground-truth sample p_i the closest point P_i on the
/// polyline is found; then
///  - eq. 46-47 as printed: dx = mean(x_i - X_i), dy = mean(y_i - Y_i),
///    error_process = sqrt(dx^2 + dy^2). Signed offsets cancel (a robot weaving
///    symmetrically about the path scores 0), so it is reported only for
///    comparison with the report;
///  - cross-track distance d_i = |p_i - P_i|: RMS sqrt(mean d_i^2) and max d_i;
///  - end error (eq. 48 corrected): goal minus final, x, y, distance, heading
///    wrapped to (-pi, pi];
///  - odometry drift: odometry pose minus true pose at the end.

#include "balancebot/estimation/odometry.hpp"

#include <cstddef>
#include <vector>

namespace bb {

struct Point2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// The closest point of a polyline to a point.
struct ClosestPoint {
  Point2 point;
  double distance_m = 0.0;
  std::size_t segment = 0;  ///< index i of the segment [path[i], path[i+1]] (0 for a single point)
};

/// @throws std::invalid_argument if `path` is empty.
ClosestPoint closest_point_on_polyline(const std::vector<Point2>& path, const Point2& p);

struct PathErrorMetrics {
  std::size_t samples = 0;
  double process_dx_m = 0.0;    ///< eq. 47, mean signed x offset
  double process_dy_m = 0.0;    ///< eq. 47, mean signed y offset
  double process_error_m = 0.0; ///< eq. 46 as printed
  double rms_cross_track_m = 0.0;
  double max_cross_track_m = 0.0;
};

/// Eq. 46-47 and the cross-track statistics, taken one sample at a time (a
/// run's path as its rows go by, nothing kept but the sums).
class PathErrorTracker {
 public:
  /// @throws std::invalid_argument if `reference` is empty.
  explicit PathErrorTracker(std::vector<Point2> reference);
  void add(const Point2& p);
  [[nodiscard]] std::size_t samples() const { return n_; }
  /// @throws std::invalid_argument if no sample was added or one was not finite.
  [[nodiscard]] PathErrorMetrics result() const;

 private:
  std::vector<Point2> reference_;
  std::size_t n_ = 0;
  bool non_finite_ = false;
  double sx_ = 0.0, sy_ = 0.0, s2_ = 0.0, max_ = 0.0;
};

/// Eq. 46-47 and the cross-track statistics of `samples` against `reference`.
/// @throws std::invalid_argument if either is empty or a sample is not finite.
PathErrorMetrics path_error(const std::vector<Point2>& reference, const std::vector<Point2>& samples);

/// A pose difference a - b: x, y, Euclidean distance and wrapped heading.
struct PoseError {
  double dx_m = 0.0;
  double dy_m = 0.0;
  double distance_m = 0.0;
  double dpsi_rad = 0.0;  ///< wrapped to (-pi, pi]
};

/// a - b with the heading difference wrapped.
PoseError pose_difference(const Pose2& a, const Pose2& b);

/// Eq. 48 corrected: goal minus final.
inline PoseError end_error(const Pose2& goal, const Pose2& final_pose) { return pose_difference(goal, final_pose); }

/// Odometry minus truth at the end of a run.
inline PoseError odometry_drift(const Pose2& odometry, const Pose2& truth) { return pose_difference(odometry, truth); }

}  // namespace bb
