#include "balancebot/planning/rtr.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace bb {
namespace {


/// An ideal robot: its pose follows the references exactly (heading and travelled
/// distance), moving along its heading.
struct IdealRobot {
  Pose2 pose;
  double d = 0.0;
  void follow(const MotionReference& r) {
    const double dd = r.distance_m - d;
    pose.psi_rad = r.heading_rad;
    pose.x_m += dd * std::cos(pose.psi_rad);
    pose.y_m += dd * std::sin(pose.psi_rad);
    d = r.distance_m;
  }
};

/// Drives `robot` on `planner`'s references, every 0.01 s from t = 0 until they
/// are done or `t_end_s`, calling `each()` after every step; the last reference.
template <class Each>
MotionReference follow_until_done(RtrPlanner& planner, IdealRobot& robot, double t_end_s, Each each) {
  MotionReference r;
  for (double t = 0.0; t < t_end_s && !r.done; t += 0.01) {
    r = planner.update(robot.pose, robot.d, t);
    robot.follow(r);
    each();
  }
  return r;
}

PlanningParams fast_params() {
  PlanningParams p;
  p.settle_time_s = 0.1;
  return p;
}

TEST(RtrPlanner, IdealRobotDrivesTheSquareAndStopsAtTheStart) {
  RtrPlanner planner(fast_params(), square_waypoints(1.0, 1, true));
  IdealRobot robot;
  double t = 0.0;
  double max_v = 0.0, max_w = 0.0, max_heading = -10;
  int ticks = 0;
  MotionReference r;
  for (; ticks < 100000 && !r.done; ++ticks, t += 0.01) {
    r = planner.update(robot.pose, robot.d, t);
    robot.follow(r);
    max_v = std::max(max_v, std::abs(r.velocity_mps));
    max_w = std::max(max_w, std::abs(r.yaw_rate_radps));
    max_heading = std::max(max_heading, r.heading_rad);
  }
  ASSERT_TRUE(r.done);
  EXPECT_NEAR(robot.pose.x_m, 0.0, 1e-9);
  EXPECT_NEAR(robot.pose.y_m, 0.0, 1e-9);
  // Four left turns: the continuous heading ends at 2 pi (three turns to face the
  // next corner plus the final one back to the start's heading, 0 mod 2 pi).
  EXPECT_NEAR(robot.pose.psi_rad, 2 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(wrap_angle(robot.pose.psi_rad), 0.0, 1e-9);
  EXPECT_NEAR(robot.d, 4.0, 1e-9);  // four 1 m sides
  EXPECT_LE(max_v, 0.2 + 1e-12);
  EXPECT_LE(max_w, 1.0 + 1e-12);
  // Time: four legs of 6.5708 s and four quarter turns (three to face the next corner, one
  // to the final heading; the start already faces the first corner), each followed by
  // 0.1 s settling; each of the 8 segment changes may cost a tick.
  const double leg = std::numbers::pi + (1.0 - 0.2 * std::numbers::pi / 2) / 0.2;
  const SmoothProfile quarter(std::numbers::pi / 2, 1.0, 2.0);
  EXPECT_NEAR(t, 4 * (leg + 0.1) + 4 * (quarter.duration() + 0.1), 0.1);
  EXPECT_GT(max_heading, 1.5 * std::numbers::pi);
}

TEST(RtrPlanner, ReferencePointStaysAtTheCornerWhileTurning) {
  // The ideal robot stands still while it turns in place, so during every turn the
  // reference point (ref_x, ref_y in the telemetry) must be where it stands: the
  // corner being turned at, not the previous corner (the start of the last line).
  RtrPlanner planner(fast_params(), square_waypoints(1.0, 1, true));
  IdealRobot robot;
  MotionReference r;
  int turn_ticks = 0, translate_ticks = 0;
  double max_turn_error = 0.0, max_line_offset = 0.0;
  for (double t = 0.0; t < 1000 && !r.done; t += 0.01) {
    const SegmentKind kind = planner.segment();
    const Pose2 before = robot.pose;
    r = planner.update(robot.pose, robot.d, t);
    robot.follow(r);
    if (kind == SegmentKind::face || kind == SegmentKind::final_heading) {
      ++turn_ticks;
      max_turn_error = std::max(max_turn_error, std::hypot(r.path_x_m - before.x_m, r.path_y_m - before.y_m));
      // and it is one of the square's corners
      const double cx = std::round(r.path_x_m), cy = std::round(r.path_y_m);
      EXPECT_NEAR(r.path_x_m, cx, 1e-9);
      EXPECT_NEAR(r.path_y_m, cy, 1e-9);
    } else if (kind == SegmentKind::translate) {
      ++translate_ticks;
      // on a side of the unit square: one coordinate is 0 or 1
      const double off = std::min({std::abs(r.path_x_m), std::abs(r.path_x_m - 1.0), std::abs(r.path_y_m),
                                   std::abs(r.path_y_m - 1.0)});
      max_line_offset = std::max(max_line_offset, off);
    }
  }
  ASSERT_TRUE(r.done);
  EXPECT_GT(turn_ticks, 300);  // four quarter turns of ~2 s each
  EXPECT_GT(translate_ticks, 2000);
  EXPECT_LT(max_turn_error, 1e-9);
  EXPECT_LT(max_line_offset, 1e-9);
  // Finished: the last waypoint (the start), not the start of the last line (0, 1).
  EXPECT_NEAR(r.path_x_m, 0.0, 1e-9);
  EXPECT_NEAR(r.path_y_m, 0.0, 1e-9);
}

TEST(RtrPlanner, FirstTurnHoldsTheStartPose) {
  // Before the first line the robot turns at its start pose.
  RtrPlanner planner(fast_params(), {{0.3, 1.0}});
  const MotionReference r = planner.update({0.3, 0.2, 0.0}, 0.0, 0.0);
  EXPECT_EQ(planner.segment(), SegmentKind::face);
  EXPECT_EQ(r.path_x_m, 0.3);
  EXPECT_EQ(r.path_y_m, 0.2);
}

TEST(RtrPlanner, ClockwiseSquareTurnsRight) {
  RtrPlanner planner(fast_params(), square_waypoints(0.5, 2, false));
  IdealRobot robot;
  double min_y = 0.0;
  const MotionReference r = follow_until_done(planner, robot, 1000, [&] { min_y = std::min(min_y, robot.pose.y_m); });
  ASSERT_TRUE(r.done);
  EXPECT_NEAR(min_y, -0.5, 1e-9);
  EXPECT_NEAR(robot.pose.psi_rad, -4 * std::numbers::pi, 1e-9);  // two laps of right turns
  EXPECT_NEAR(robot.d, 4.0, 1e-9);
}

TEST(RtrPlanner, GoToPoseTurnsTheShortWayAndEndsAtTheHeading) {
  // From (0,0) facing +x to (0, -1) with final heading pi: face -pi/2 (right turn, not
  // +3pi/2), drive 1 m, turn to pi (from -pi/2 the short way is -pi/2 more: -pi).
  RtrPlanner planner(fast_params(), {{0.0, -1.0, std::numbers::pi}});
  IdealRobot robot;
  double min_heading = 0.0;
  const MotionReference r =
      follow_until_done(planner, robot, 100, [&] { min_heading = std::min(min_heading, robot.pose.psi_rad); });
  ASSERT_TRUE(r.done);
  EXPECT_NEAR(robot.pose.x_m, 0.0, 1e-9);
  EXPECT_NEAR(robot.pose.y_m, -1.0, 1e-9);
  EXPECT_NEAR(robot.pose.psi_rad, -std::numbers::pi, 1e-9);  // = pi, reached turning right
  EXPECT_NEAR(wrap_angle(robot.pose.psi_rad - std::numbers::pi), 0.0, 1e-9);
  EXPECT_GE(min_heading, -std::numbers::pi - 1e-9);
}

TEST(RtrPlanner, SteersBackOntoTheLine) {
  // Translating along +x while the odometry says it is 2 cm left of the line: the
  // heading reference turns right by atan(k * 0.02) = atan(2 * 0.02) = 0.039979 rad.
  RtrPlanner planner(fast_params(), {{1.0, 0.0}});
  MotionReference r = planner.update({0, 0, 0}, 0.0, 0.0);  // facing it already: translate
  EXPECT_EQ(planner.segment(), SegmentKind::translate);
  r = planner.update({0.1, 0.02, 0}, 0.1, 1.0);
  EXPECT_NEAR(r.heading_rad, -std::atan(0.04), 1e-12);
  // Clamped at max_cross_track_correction_rad = 0.2 far from the line.
  r = planner.update({0.1, -1.0, 0}, 0.1, 1.1);
  EXPECT_NEAR(r.heading_rad, 0.2, 1e-12);
}

TEST(RtrPlanner, WaitsForTheRobotThenTimesOut) {
  // The robot never moves: the planner holds the first rotation until the timeout
  // (profile + 5 s), then carries on.
  PlanningParams p = fast_params();
  RtrPlanner planner(p, {{0.0, 1.0}});
  const SmoothProfile quarter(std::numbers::pi / 2, 1.0, 2.0);
  double t = 0.0;
  for (; t < quarter.duration() + p.segment_timeout_s - 0.02; t += 0.01) planner.update({}, 0.0, t);
  EXPECT_EQ(planner.segment(), SegmentKind::face);
  for (int i = 0; i < 5; ++i, t += 0.01) planner.update({}, 0.0, t);
  EXPECT_EQ(planner.segment(), SegmentKind::translate);
}

TEST(RtrPlanner, NoWaypointsIsDoneAtOnce) {
  RtrPlanner planner(fast_params(), {});
  const MotionReference r = planner.update({1, 2, 3}, 0.5, 0.0);
  EXPECT_TRUE(r.done);
  EXPECT_EQ(r.heading_rad, 3.0);
  EXPECT_EQ(r.distance_m, 0.5);
}

TEST(Waypoints, SquareWaypointsAndCorners) {
  const auto w = square_waypoints(2.0, 2, true);
  ASSERT_EQ(w.size(), 8u);
  EXPECT_EQ(w[1].x_m, 2.0);
  EXPECT_EQ(w[1].y_m, 2.0);
  EXPECT_TRUE(std::isnan(w[3].heading_rad));
  EXPECT_EQ(w[7].heading_rad, 0.0);
  EXPECT_EQ(square_corners(1.0, false)[2].y_m, -1.0);
  EXPECT_THROW(square_waypoints(0.0, 1, true), std::invalid_argument);
  EXPECT_THROW(square_waypoints(1.0, 0, true), std::invalid_argument);
}

}  // namespace
}  // namespace bb
