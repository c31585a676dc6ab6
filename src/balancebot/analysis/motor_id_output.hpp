#pragma once
/// @file motor_id_output.hpp
/// What `balancebot motor-id` makes of a MotorIdResult (docs/identification.md):
/// the options from the command line and the configuration, the motors.SIDE
/// YAML block to paste into the robot configuration, and the --json document.
/// One definition, shared by the program and the Python module (docs/python.md).

#include "balancebot/analysis/motor_id.hpp"
#include "balancebot/model/robot_params.hpp"

#include <nlohmann/json.hpp>

#include <limits>
#include <string>

namespace bb {

/// What motor-id is given besides the log itself; NaN means "the default".
struct MotorIdRequest {
  std::string input;      ///< the log's path, echoed in the JSON and the YAML block's comment
  std::string side = "left";  ///< "left" or "right": names the YAML block and the configuration keys
  double resistance_ohm = std::numeric_limits<double>::quiet_NaN();     ///< --resistance (required)
  double counts_per_rev = std::numeric_limits<double>::quiet_NaN();     ///< --counts-per-rev (NaN: robot.encoder_counts_per_rev)
  double nominal_voltage_v = std::numeric_limits<double>::quiet_NaN();  ///< --nominal-voltage (NaN: motors.SIDE.nominal_voltage_v)
  double settle_s = std::numeric_limits<double>::quiet_NaN();           ///< --settle (NaN: 10 tau_m)
  bool coulomb = false;                                                  ///< --coulomb
};

/// The identification options of `request`, defaults from the configuration's robot and
/// motors.SIDE (`motor`).
/// @throws FieldError (a std::invalid_argument; core/field_error.hpp) naming the
///   request's field: "{resistance_ohm}: the coil resistance must be a finite number > 0,
///   got -6", a side other than left or right, a negative settle_s.
MotorIdOptions motor_id_options(const MotorIdRequest& request, const RobotParams& robot, const MotorParams& motor);

/// The motors.SIDE block for the robot configuration, keys as in MotorParams; what the bench
/// does not measure (inertia without a usable step, the polarities) keeps `current`'s value with a comment.
std::string motor_id_yaml_block(const MotorIdResult& result, const MotorParams& current, const MotorIdRequest& request);

/// The `motor-id --json` document: inputs echoed, every estimate {value, std_error} (null when
/// not determined), the steady levels and steps, "config" (the keys to set), "yaml" and "warnings".
nlohmann::json motor_id_json(const MotorIdResult& result, const MotorIdRequest& request, const std::string& yaml);

}  // namespace bb
