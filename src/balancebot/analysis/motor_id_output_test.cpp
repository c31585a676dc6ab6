#include "balancebot/analysis/motor_id_output.hpp"
#include "balancebot/core/test_thrown.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace bb {
namespace {

std::string refusal(const MotorIdRequest& req) {
  return what_thrown<std::invalid_argument>([&] { (void)motor_id_options(req, RobotParams{}, MotorParams{}); }, "accepted");
}

TEST(MotorIdOutput, OptionsTakeTheConfigurationsDefaults) {
  RobotParams robot;
  robot.encoder_counts_per_rev = 1234.5;
  MotorParams motor;
  motor.nominal_voltage_v = 11.1;
  MotorIdRequest req;
  req.resistance_ohm = 6.1;
  MotorIdOptions o = motor_id_options(req, robot, motor);
  EXPECT_EQ(o.resistance_ohm, 6.1);
  EXPECT_EQ(o.counts_per_rev, 1234.5);
  EXPECT_EQ(o.nominal_voltage_v, 11.1);
  EXPECT_TRUE(std::isnan(o.settle_time_s));
  EXPECT_FALSE(o.coulomb);
  req.counts_per_rev = 500.0;
  req.nominal_voltage_v = 7.4;
  req.settle_s = 0.0;
  req.coulomb = true;
  o = motor_id_options(req, robot, motor);
  EXPECT_EQ(o.counts_per_rev, 500.0);
  EXPECT_EQ(o.nominal_voltage_v, 7.4);
  EXPECT_EQ(o.settle_time_s, 0.0);
  EXPECT_TRUE(o.coulomb);
}

// In the library's words (the request's fields); the command line and Python
// render them with their own names (core/field_error.hpp).
TEST(MotorIdOutput, BadOptionsAreNamed) {
  MotorIdRequest req;
  EXPECT_EQ(refusal(req), "resistance_ohm: the coil resistance must be a finite number > 0, got n/a");
  req.resistance_ohm = -6;
  EXPECT_EQ(refusal(req), "resistance_ohm: the coil resistance must be a finite number > 0, got -6");
  req.resistance_ohm = 6;
  req.counts_per_rev = 0;
  EXPECT_EQ(refusal(req), "counts_per_rev: the encoder resolution must be a finite number > 0, got 0");
  req.counts_per_rev = 100;
  req.nominal_voltage_v = INFINITY;
  EXPECT_EQ(refusal(req), "nominal_voltage_v: the nominal voltage must be a finite number > 0, got n/a");
  req.nominal_voltage_v = 12;
  req.settle_s = -1;
  EXPECT_EQ(refusal(req), "settle_s: must be a finite number >= 0, got -1");
  req.settle_s = 0.5;
  req.side = "middle";
  EXPECT_EQ(refusal(req), "side: must be left or right, got 'middle'");
  req.side = "right";
  EXPECT_EQ(refusal(req), "accepted");
}

TEST(MotorIdOutput, UnknownEstimatesAreNullAndUnmeasuredInertiaKeepsTheCurrentValue) {
  MotorIdResult r;
  r.resistance_ohm = 6.1;
  r.K = {0.28, 0.001};
  r.b = {-1e-6, 1e-6};  // a negative friction estimate is written as 0
  MotorParams current;
  current.inertia_kgm2 = 0.0042;
  MotorIdRequest req;
  req.input = "bench/motor_right.csv";
  req.side = "right";
  const std::string yaml = motor_id_yaml_block(r, current, req);
  EXPECT_NE(yaml.find("motors:\n  right:\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("    friction_nms_per_rad: 0\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("    inertia_kgm2: 0.0042  # NOT MEASURED"), std::string::npos) << yaml;
  const nlohmann::json j = motor_id_json(r, req, yaml);
  EXPECT_EQ(j["K"]["value"], 0.28);
  EXPECT_TRUE(j["inertia_kgm2"].is_null());
  EXPECT_TRUE(j["tau_m_s"].is_null());
  EXPECT_FALSE(j.contains("coulomb_torque_nm"));
  EXPECT_FALSE(j["config"].contains("motors.right.inertia_kgm2"));
  EXPECT_EQ(j["config"]["motors.right.friction_nms_per_rad"], 0.0);
  EXPECT_EQ(j["input"], "bench/motor_right.csv");
  EXPECT_EQ(j["yaml"], yaml);
}

}  // namespace
}  // namespace bb
