#pragma once
/// @file test_plant_inputs.hpp
/// Tests only: the drive inputs and configuration overrides the plant and
/// simulator tests share.

#include "balancebot/sim/plant.hpp"

#include <string>
#include <vector>

namespace bb {

/// Both motors enabled at `duty`, each seeing `volts`.
inline DriveInput driven(double duty, double volts) {
  DriveInput in;
  in.duty_left = in.duty_right = duty;
  in.enabled = true;
  in.voltage_left_v = in.voltage_right_v = volts;
  return in;
}

/// --set overrides that make the right motor the left one of Table III:
/// identical motors on both sides.
inline std::vector<std::string> equal_motor_sets() {
  return {"motors.right.resistance_ohm=6.1", "motors.right.torque_constant_nm_per_a=0.278",
          "motors.right.friction_nms_per_rad=2.82e-5", "motors.right.stall_torque_nm=0.56",
          "motors.right.no_load_speed_radps=42.76"};
}

}  // namespace bb
