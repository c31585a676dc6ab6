#include "balancebot/analysis/path_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace bb {
namespace {

/// The 1 m square, counter-clockwise from the origin, closed.
std::vector<Point2> unit_square() { return {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}}; }

TEST(PathMetrics, ClosestPointOnEachKindOfFeature) {
  const auto sq = unit_square();
  // Beside the first edge: (0.3, -0.02) -> (0.3, 0), 0.02 m away, segment 0.
  ClosestPoint c = closest_point_on_polyline(sq, {0.3, -0.02});
  EXPECT_NEAR(c.point.x_m, 0.3, 1e-15);
  EXPECT_NEAR(c.point.y_m, 0.0, 1e-15);
  EXPECT_NEAR(c.distance_m, 0.02, 1e-15);
  EXPECT_EQ(c.segment, 0u);
  // Outside the corner (1, 1): (1.03, 1.04) -> the corner, distance hypot(0.03, 0.04) = 0.05.
  c = closest_point_on_polyline(sq, {1.03, 1.04});
  EXPECT_NEAR(c.distance_m, 0.05, 1e-15);
  EXPECT_NEAR(c.point.x_m, 1.0, 1e-15);
  // Inside, nearer the left edge: (0.1, 0.5) -> (0, 0.5), 0.1 m, segment 3.
  c = closest_point_on_polyline(sq, {0.1, 0.5});
  EXPECT_NEAR(c.distance_m, 0.1, 1e-15);
  EXPECT_EQ(c.segment, 3u);
  // A one-point path: the distance to that point.
  c = closest_point_on_polyline({{1, 1}}, {4, 5});
  EXPECT_NEAR(c.distance_m, 5.0, 1e-15);
  EXPECT_THROW(closest_point_on_polyline({}, {0, 0}), std::invalid_argument);
}

TEST(PathMetrics, SignedOffsetsCancelButCrossTrackDoesNot) {
  // Two samples either side of the first edge: (0.5, +0.02) and (0.5, -0.02).
  // Eq. 47: dy = ((0.02 - 0) + (-0.02 - 0)) / 2 = 0, dx = 0 -> eq. 46 = 0;
  // cross-track d = 0.02, 0.02 -> RMS = sqrt((0.0004 + 0.0004)/2) = 0.02, max 0.02.
  const PathErrorMetrics m = path_error(unit_square(), {{0.5, 0.02}, {0.5, -0.02}});
  EXPECT_EQ(m.samples, 2u);
  EXPECT_NEAR(m.process_error_m, 0.0, 1e-15);
  EXPECT_NEAR(m.rms_cross_track_m, 0.02, 1e-15);
  EXPECT_NEAR(m.max_cross_track_m, 0.02, 1e-15);
}

TEST(PathMetrics, HandComputedFourSamples) {
  // Samples and their closest points on the unit square:
  //   (0.5, 0.03)  -> (0.5, 0)   offset ( 0,    0.03), d = 0.03
  //   (1.04, 0.5)  -> (1, 0.5)   offset ( 0.04, 0   ), d = 0.04
  //   (0.5, 1.0)   -> (0.5, 1)   offset ( 0,    0   ), d = 0
  //   (-0.01, 0.5) -> (0, 0.5)   offset (-0.01, 0   ), d = 0.01
  // Eq. 47: dx = (0 + 0.04 + 0 - 0.01)/4 = 0.0075, dy = 0.03/4 = 0.0075;
  // eq. 46: sqrt(2) * 0.0075 = 0.0106066.
  // RMS = sqrt((0.0009 + 0.0016 + 0 + 0.0001)/4) = sqrt(0.00065) = 0.0254951; max = 0.04.
  const PathErrorMetrics m = path_error(unit_square(), {{0.5, 0.03}, {1.04, 0.5}, {0.5, 1.0}, {-0.01, 0.5}});
  EXPECT_NEAR(m.process_dx_m, 0.0075, 1e-15);
  EXPECT_NEAR(m.process_dy_m, 0.0075, 1e-15);
  EXPECT_NEAR(m.process_error_m, 0.0075 * std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(m.rms_cross_track_m, std::sqrt(0.00065), 1e-15);
  EXPECT_NEAR(m.max_cross_track_m, 0.04, 1e-15);
}

TEST(PathMetrics, RefusesEmptyOrNonFiniteInput) {
  EXPECT_THROW(path_error({}, {{0, 0}}), std::invalid_argument);
  EXPECT_THROW(path_error(unit_square(), {}), std::invalid_argument);
  EXPECT_THROW(path_error(unit_square(), {{0, std::nan("")}}), std::invalid_argument);
}

TEST(PathMetrics, EndErrorIsGoalMinusFinal) {
  // The report's numbers: ended at (0.097, -0.127) for a goal (0, 0): error (-0.097, 0.127),
  // distance sqrt(0.097^2 + 0.127^2) = sqrt(0.009409 + 0.016129) = sqrt(0.025538)
  // = 0.159806 (report: 0.1598 m).
  const PoseError e = end_error({0, 0, 0}, {0.097, -0.127, -0.0678});
  EXPECT_NEAR(e.dx_m, -0.097, 1e-15);
  EXPECT_NEAR(e.dy_m, 0.127, 1e-15);
  EXPECT_NEAR(e.distance_m, 0.159806, 1e-6);
  EXPECT_NEAR(e.dpsi_rad, 0.0678, 1e-15);
}

TEST(PathMetrics, HeadingErrorIsWrapped) {
  // Goal heading 2 pi (one full lap, continuous heading), final 2 pi - 0.01 + 2 pi:
  // the difference -2 pi + 0.01 wraps to 0.01.
  constexpr double two_pi = 2 * std::numbers::pi;
  const PoseError e = end_error({0, 0, two_pi}, {0, 0, 2 * two_pi - 0.01});
  EXPECT_NEAR(e.dpsi_rad, 0.01 - 0.0, 1e-12);
  // Drift: odometry (1.02, 0.99, 0.05) vs truth (1, 1, -0.05): (0.02, -0.01), 0.1 rad.
  const PoseError d = odometry_drift({1.02, 0.99, 0.05}, {1, 1, -0.05});
  EXPECT_NEAR(d.dx_m, 0.02, 1e-15);
  EXPECT_NEAR(d.dy_m, -0.01, 1e-15);
  EXPECT_NEAR(d.distance_m, std::hypot(0.02, 0.01), 1e-15);
  EXPECT_NEAR(d.dpsi_rad, 0.1, 1e-15);
}

}  // namespace
}  // namespace bb
