#pragma once
/// @file estimation_params.hpp
/// The optional `estimation` section: complementary attitude filter, rate
/// low-passes, heading fusion and gyro-bias calibration of the control step's
/// state estimator (estimation/estimator.hpp).

#include "balancebot/core/param_visitor.hpp"

namespace bb {

enum class HeadingSource { encoders, gyro, fused };

struct EstimationParams {
  double attitude_crossover_hz = 0.2;  ///< complementary filter: accelerometer below, gyro above
  double theta_dot_cutoff_hz = 8.0;    ///< low-pass on the gyro pitch rate
  double phi_dot_cutoff_hz = 8.5081;   ///< low-pass on the differenced wheel angle (tuned with the LQR: control_params.hpp)
  HeadingSource heading_source = HeadingSource::fused;
  double heading_crossover_hz = 0.1;   ///< fused heading: encoders below, gyro above
  double bias_time_s = 1.0;            ///< still time averaged into the gyro bias before arming
  double still_gyro_radps = 0.2;       ///< |gyro| under which the robot counts as still
  double still_accel_mps2 = 0.5;       ///< ||accel| - g| under which the robot counts as still

  template <class V>
  void visit(V& v) {
    v.num("attitude_crossover_hz", attitude_crossover_hz, "Hz", Range::positive(),
          "Crossover of the complementary body-angle filter: the accelerometer angle is trusted below it, the integrated gyro above it.");
    v.num("theta_dot_cutoff_hz", theta_dot_cutoff_hz, "Hz", Range::positive(),
          "Cut-off of the first-order low-pass on the gyro pitch rate (theta_dot).");
    v.num("phi_dot_cutoff_hz", phi_dot_cutoff_hz, "Hz", Range::positive(),
          "Cut-off of the first-order low-pass on the differenced wheel angle (phi_dot); the report's remedy for LQR oscillation.");
    v.choice("heading_source", heading_source,
             ChoiceList<HeadingSource>{{"encoders", HeadingSource::encoders}, {"gyro", HeadingSource::gyro}, {"fused", HeadingSource::fused}},
             "Heading psi from the wheel encoders (r (phi_R - phi_L) / b), the integrated gyro, or both fused by a complementary filter.");
    v.num("heading_crossover_hz", heading_crossover_hz, "Hz", Range::positive(),
          "Fused heading: encoders trusted below this frequency, gyro above.");
    v.num("bias_time_s", bias_time_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS),
          "Still time averaged into the gyro bias; arming waits until this much still time has been seen.");
    v.num("still_gyro_radps", still_gyro_radps, "rad/s", Range::positive(),
          "The robot counts as still while every gyro axis reads less than this.");
    v.num("still_accel_mps2", still_accel_mps2, "m/s^2", Range::positive(),
          "The robot counts as still while the accelerometer magnitude is within this of g.");
  }
};

}  // namespace bb
