#pragma once
/// @file odometry_params.hpp
/// The optional `odometry` section: which odometry model feeds the controller,
/// and the calibrated wheel geometry (the outputs of `balancebot
/// calibrate-odometry`, UMBmark). A value of 0 for a length means "the nominal
/// value of the robot section" (robot.wheel_radius_m, robot.baseline_m), so a
/// file that leaves the section out uses the measured geometry unchanged.

#include "balancebot/core/enum_names.hpp"
#include "balancebot/core/param_visitor.hpp"

namespace bb {

/// The three odometry models of report §II.C.
enum class OdometryModel {
  arc,   ///< motion model, eq. 33-37: exact arc from both wheels' travel
  icr,   ///< velocity model, eq. 38-43: rotation about the instantaneous centre
  gyro,  ///< gyro-fused model: travel from the wheels, turn rate from the gyro
};

/// The models' names, declared once: odometry.model, summary.json, `odometry` and `calibrate-odometry`.
inline constexpr EnumNames<OdometryModel, 3> kOdometryModelNames{
    {{{"arc", OdometryModel::arc}, {"icr", OdometryModel::icr}, {"gyro", OdometryModel::gyro}}}};

/// "arc", "icr" or "gyro".
inline std::string_view to_string(OdometryModel m) { return kOdometryModelNames.name(m); }

struct OdometryParams {
  OdometryModel model = OdometryModel::arc;  ///< the model whose pose the controller uses
  double left_wheel_radius_m = 0.0;   ///< effective left wheel radius; 0 = robot.wheel_radius_m
  double right_wheel_radius_m = 0.0;  ///< effective right wheel radius; 0 = robot.wheel_radius_m
  double baseline_m = 0.0;            ///< effective wheel base; 0 = robot.baseline_m
  double gyro_bias_radps = 0.0;       ///< yaw-gyro bias known in advance, removed before the bias estimate
  double gyro_bias_window_s = 1.0;    ///< time at the start, motors off, over which the bias is averaged

  template <class V>
  void visit(V& v) {
    v.choice("model", model,
             ChoiceList<OdometryModel>{kOdometryModelNames.names[0], kOdometryModelNames.names[1], kOdometryModelNames.names[2]},
             "Odometry model whose pose (x, y, psi) feeds the controller: arc (motion model, eq. 33-37), icr (velocity model, "
             "eq. 38-43) or gyro (turn rate from the gyro). All three are computed and logged.");
    v.num("left_wheel_radius_m", left_wheel_radius_m, "m", Range::non_negative(),
          "Effective left wheel radius used by odometry (UMBmark output); 0 = robot.wheel_radius_m.");
    v.num("right_wheel_radius_m", right_wheel_radius_m, "m", Range::non_negative(),
          "Effective right wheel radius used by odometry (UMBmark output); 0 = robot.wheel_radius_m.");
    v.num("baseline_m", baseline_m, "m", Range::non_negative(),
          "Effective wheel base used by odometry (UMBmark output); 0 = robot.baseline_m.");
    v.num("gyro_bias_radps", gyro_bias_radps, "rad/s", Range::closed(-1.0, 1.0),
          "Yaw-gyro bias known in advance; subtracted before the start-up estimate.");
    v.num("gyro_bias_window_s", gyro_bias_window_s, "s", Range::closed(0.0, 60.0),
          "Start-up time (motors disarmed, robot still) over which the residual yaw-gyro bias is averaged; 0 = no estimate.");
  }
};

}  // namespace bb
