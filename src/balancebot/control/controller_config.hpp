#pragma once
/// @file controller_config.hpp
/// The sections of the robot configuration that the controller is built from:
/// everything the control step, the estimator, the safety state machine,
/// odometry and path following read, and nothing of the simulated world. The
/// configuration aggregate (config/config.hpp) extends it with the simulator's
/// sections and hands it down; the layers below never see the aggregate.

#include "balancebot/control/control_params.hpp"
#include "balancebot/control/safety_params.hpp"
#include "balancebot/estimation/estimation_params.hpp"
#include "balancebot/estimation/odometry_params.hpp"
#include "balancebot/model/robot_params.hpp"
#include "balancebot/planning/planning_params.hpp"

namespace bb {

struct ControllerConfig {
  RobotParams robot;
  MotorPair motors;
  ControlParams control;
  EstimationParams estimation;
  SafetyParams safety;
  DriveParams drive;
  OdometryParams odometry;
  PlanningParams planning;
};

}  // namespace bb
