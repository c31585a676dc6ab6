// The square task end to end in the simulator (issue "Done when"), and UMBmark
// calibration of a robot whose wheels differ.
#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/scenarios/square_scenario.hpp"

#include "balancebot/analysis/umbmark.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace bb {
namespace {

/// The plant's masses and inertias 5 % heavier and motor constants 5 % weaker than
/// the controller believes (seed robot), a constant gyro bias; sensor noise is on.
std::vector<std::string> mismatch() {
  return {"robot.body_mass_kg=1.1151",          "robot.wheel_mass_kg=0.0231",
          "robot.body_pitch_inertia_kgm2=0.003948", "robot.body_yaw_inertia_kgm2=5.4957e-4",
          "motors.left.inertia_kgm2=0.00126",   "motors.right.inertia_kgm2=0.00126",
          "motors.left.torque_constant_nm_per_a=0.2641", "motors.right.torque_constant_nm_per_a=0.26695",
          "motors.left.stall_torque_nm=0.532",  "motors.right.stall_torque_nm=0.513",
          "motors.left.no_load_speed_radps=44.898", "motors.right.no_load_speed_radps=44.688",
          "sim.imu.gyro_bias_radps=0.005"};
}

nlohmann::json run_square(ControllerKind k, const std::vector<std::string>& plant_sets, const std::string& direction = "ccw",
                   const std::vector<std::string>& sets = {}) {
  ScenarioOptions o;
  o.scenario = "square";
  o.controller = k;
  o.plant_sets = plant_sets;
  o.sets = sets;
  o.direction = direction;
  return run_scenario(o, nullptr);
}

void expect_done(ControllerKind k) {
  const nlohmann::json j = run_square(k, mismatch());
  SCOPED_TRACE(j.dump());
  ASSERT_FALSE(j["fell"].get<bool>());
  ASSERT_TRUE(j["square"]["completed"].get<bool>());
  EXPECT_LT(j["path"]["rms_cross_track_m"].get<double>(), 0.02);
  EXPECT_LT(j["end_error"]["distance_m"].get<double>(), 0.03);
  EXPECT_LT(std::abs(j["end_error"]["heading_rad"].get<double>()), 0.02);
  // Every odometry model is reported, and the encoder models stay within a few mm of the truth.
  for (const char* m : {"arc", "icr", "gyro"}) ASSERT_TRUE(j["odometry"].contains(m)) << m;
  EXPECT_LT(j["odometry"]["arc"]["drift"]["distance_m"].get<double>(), 0.01);
}

TEST(SquareScenario, PidDrivesTheMetreSquareWithModelMismatchAndNoise) { expect_done(ControllerKind::pid); }
TEST(SquareScenario, LqrDrivesTheMetreSquareWithModelMismatchAndNoise) { expect_done(ControllerKind::lqr); }

TEST(SquareScenario, WaypointsCompletedOnlyWhenTheLastIsReached) {
  const std::string path = test_temp_dir() + "one_waypoint.csv";
  std::ofstream(path) << "0.3,0\n";
  ScenarioOptions o;
  o.scenario = "waypoints";
  o.waypoints_path = path;
  const nlohmann::json done = run_scenario(o, nullptr);
  EXPECT_TRUE(done["waypoints"]["completed"].get<bool>());
  EXPECT_LT(done["end_error"]["distance_m"].get<double>(), 0.05);
  // Cut short while it drives (the path starts about 2.2 s in): not completed.
  o.duration_s = 3.0;
  const nlohmann::json cut = run_scenario(o, nullptr);
  EXPECT_FALSE(cut["waypoints"]["completed"].get<bool>());
  EXPECT_TRUE(cut["waypoints"]["follow_time_s"].is_null());
}

TEST(SquareScenario, RefusesBadOptions) {
  ScenarioOptions o;
  o.scenario = "square";
  o.direction = "left";
  EXPECT_THROW(run_scenario(o, nullptr), ScenarioOptionError);
  o.direction = "cw";
  o.side_m = -1;
  EXPECT_THROW(run_scenario(o, nullptr), ScenarioOptionError);
}

Point2 return_error(const nlohmann::json& j, const char* model = "arc") {
  // true minus odometry at the end = -(drift)
  const auto& d = j["odometry"][model]["drift"];
  return {-d["x_m"].get<double>(), -d["y_m"].get<double>()};
}

TEST(SquareScenario, UmbmarkShrinksTheReturnErrorOfUnequalWheelsFiveFold) {
  // Plant: left wheel 1 % larger, baseline 2 % wider than the controller's configuration.
  const std::vector<std::string> plant = {"sim.wheel_radius_left_m=0.0406525", "robot.baseline_m=0.21012"};
  const auto cw = run_square(ControllerKind::lqr, plant, "cw");
  const auto ccw = run_square(ControllerKind::lqr, plant, "ccw");
  const Point2 e_cw = return_error(cw), e_ccw = return_error(ccw);
  const UmbmarkResult u = umbmark(1.0, 0.206, {e_cw}, {e_ccw});
  const WheelGeometry fixed = apply_umbmark({0.04025, 0.04025, 0.206, 979.62}, u);
  char buf[3][64];
  std::snprintf(buf[0], sizeof buf[0], "odometry.left_wheel_radius_m=%.10g", fixed.left_radius_m);
  std::snprintf(buf[1], sizeof buf[1], "odometry.right_wheel_radius_m=%.10g", fixed.right_radius_m);
  std::snprintf(buf[2], sizeof buf[2], "odometry.baseline_m=%.10g", fixed.baseline_m);
  const std::vector<std::string> sets = {buf[0], buf[1], buf[2]};
  const auto cw2 = run_square(ControllerKind::lqr, plant, "cw", sets);
  const auto ccw2 = run_square(ControllerKind::lqr, plant, "ccw", sets);
  const Point2 f_cw = return_error(cw2), f_ccw = return_error(ccw2);
  const double before = std::max(std::hypot(e_cw.x_m, e_cw.y_m), std::hypot(e_ccw.x_m, e_ccw.y_m));
  const double after = std::max(std::hypot(f_cw.x_m, f_cw.y_m), std::hypot(f_ccw.x_m, f_ccw.y_m));
  std::printf("UMBmark in the simulator: E_d %.5f (true D_R/D_L %.5f), E_b %.5f; return error %.4f m -> %.4f m (x%.1f)\n",
              u.e_d, 1 / 1.01, u.e_b, before, after, before / after);
  EXPECT_GT(before, 0.05);
  EXPECT_LT(after * 5.0, before);
  EXPECT_NEAR(u.e_d, 1.0 / 1.01, 2e-3);
}

}  // namespace
}  // namespace bb
