#include "balancebot/runtime/mission.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

TEST(StepMission, HoldsUntilTheStepTimeThenAppliesTheStep) {
  const ControlState s;
  StepMission pos(StepKind::position, 0.3, 2.0);
  EXPECT_EQ(pos.update({1.99, 199, &s}).ref.linear, LinearRef::hold);
  const ControlReference r = pos.update({2.0, 200, &s}).ref;
  EXPECT_EQ(r.linear, LinearRef::position);
  EXPECT_EQ(r.position_m, 0.3);
  StepMission th(StepKind::theta, 0.1, 1.0);
  EXPECT_EQ(th.update({1.0, 100, &s}).ref.linear, LinearRef::none);
  EXPECT_EQ(th.update({1.0, 100, &s}).ref.theta_offset_rad, 0.1);
  StepMission hd(StepKind::heading, 1.0, 1.0);
  EXPECT_EQ(hd.update({1.5, 150, &s}).ref.turn, TurnRef::heading);
  StepMission v(StepKind::velocity, 0.2, 1.0);
  EXPECT_EQ(v.update({1.5, 150, &s}).ref.velocity_mps, 0.2);
}

TEST(RcMission, DrivesByTheSticksFromItsStartTime) {
  const ControlState s;
  RcMission m(1.15);
  EXPECT_FALSE(m.update({1.14, 114, &s}).ref.use_rc);
  EXPECT_TRUE(m.update({1.15, 115, &s}).ref.use_rc);
}

TEST(WaypointMission, WaitsForArmedSettlesFollowsAndFinishes) {
  ControlState s;
  PlanningParams p;
  WaypointMission m(p, {Waypoint{0.0, 0.0}}, 1.0, 0.5);  // already there: done after the holds
  // Not armed: no path, no reference point.
  MissionOutput o = m.update({0.0, 0, &s});
  EXPECT_EQ(o.ref.linear, LinearRef::hold);
  EXPECT_TRUE(std::isnan(o.path_x_m));
  s.safety.mode = SafetyMode::armed;
  m.update({2.0, 200, &s});  // armed seen: settling from 2.0
  EXPECT_EQ(m.update({2.99, 299, &s}).ref.linear, LinearRef::hold);
  o = m.update({3.0, 300, &s});  // settled: the path starts
  EXPECT_EQ(o.ref.linear, LinearRef::path);
  EXPECT_EQ(o.ref.turn, TurnRef::path);
  EXPECT_DOUBLE_EQ(m.follow_start_s(), 3.0);
  double t = 3.0;
  for (int k = 0; k < 2000 && !m.done(); ++k) m.update({t += 0.01, 300 + k, &s});
  EXPECT_TRUE(m.completed());
  EXPECT_TRUE(m.done());
  nlohmann::json j;
  m.report(j);
  EXPECT_EQ(j["path_completed"], true);
}

TEST(OpenLoopMission, ReplacesTheController) {
  OpenLoopMission m(ActuatorCommand{0.2, 0.3, true});
  ASSERT_TRUE(m.open_loop_command().has_value());
  EXPECT_EQ(m.open_loop_command()->duty_right, 0.3);
  HoldMission h;
  EXPECT_FALSE(h.open_loop_command().has_value());
}

}  // namespace
}  // namespace bb
