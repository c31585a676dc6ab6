#include "balancebot/analysis/path_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace bb {

ClosestPoint closest_point_on_polyline(const std::vector<Point2>& path, const Point2& p) {
  if (path.empty()) throw std::invalid_argument("closest_point_on_polyline: the reference path has no points");
  ClosestPoint best{path.front(), std::hypot(p.x_m - path.front().x_m, p.y_m - path.front().y_m), 0};
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Point2& a = path[i];
    const Point2& b = path[i + 1];
    const double ux = b.x_m - a.x_m, uy = b.y_m - a.y_m;
    const double len2 = ux * ux + uy * uy;
    double t = 0.0;
    if (len2 > 0.0) t = std::clamp(((p.x_m - a.x_m) * ux + (p.y_m - a.y_m) * uy) / len2, 0.0, 1.0);
    const Point2 q{a.x_m + t * ux, a.y_m + t * uy};
    const double d = std::hypot(p.x_m - q.x_m, p.y_m - q.y_m);
    if (d < best.distance_m) best = {q, d, i};
  }
  return best;
}

PathErrorTracker::PathErrorTracker(std::vector<Point2> reference) : reference_(std::move(reference)) {
  if (reference_.empty()) throw std::invalid_argument("path_error: the reference path has no points");
}

void PathErrorTracker::add(const Point2& p) {
  ++n_;
  if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m)) {
    non_finite_ = true;
    return;
  }
  const ClosestPoint c = closest_point_on_polyline(reference_, p);
  sx_ += p.x_m - c.point.x_m;
  sy_ += p.y_m - c.point.y_m;
  s2_ += c.distance_m * c.distance_m;
  max_ = std::max(max_, c.distance_m);
}

PathErrorMetrics PathErrorTracker::result() const {
  if (n_ == 0) throw std::invalid_argument("path_error: no ground-truth samples");
  if (non_finite_) throw std::invalid_argument("path_error: a sample is not finite");
  PathErrorMetrics m;
  const auto n = static_cast<double>(n_);
  m.samples = n_;
  m.max_cross_track_m = max_;
  m.process_dx_m = sx_ / n;
  m.process_dy_m = sy_ / n;
  m.process_error_m = std::hypot(m.process_dx_m, m.process_dy_m);
  m.rms_cross_track_m = std::sqrt(s2_ / n);
  return m;
}

PathErrorMetrics path_error(const std::vector<Point2>& reference, const std::vector<Point2>& samples) {
  PathErrorTracker tracker(reference);
  for (const Point2& p : samples) tracker.add(p);
  return tracker.result();
}

PoseError pose_difference(const Pose2& a, const Pose2& b) {
  PoseError e;
  e.dx_m = a.x_m - b.x_m;
  e.dy_m = a.y_m - b.y_m;
  e.distance_m = std::hypot(e.dx_m, e.dy_m);
  e.dpsi_rad = wrap_angle(a.psi_rad - b.psi_rad);
  return e;
}

}  // namespace bb
