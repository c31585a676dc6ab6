#pragma once
/// @file sim_params.hpp
/// The optional `sim` section of the configuration: everything the simulator
/// needs beyond the robot's `robot` and `motors` sections — integration rate,
/// ground contact, the body's roll inertia, battery, IMU mounting and noise,
/// and the optional (off by default) non-ideal effects of the drive train
/// (Coulomb friction, deadband, gearbox backlash).
///
/// The simulator reads this section from the *plant* configuration (the robot
/// being simulated; see scenarios/scenario.hpp for --plant / --plant-set). Defaults
/// reproduce the seed robot and the planar model of model/planar_model.hpp exactly: battery
/// at the motors' nominal 12 V, no internal resistance, no Coulomb friction,
/// no backlash.

#include "balancebot/core/param_visitor.hpp"

namespace bb {

/// `sim.battery`: the pack the motors and the voltage sensor see.
struct SimBatteryParams {
  double voltage_v = 12.0;               ///< open-circuit voltage at the start of a run
  double internal_resistance_ohm = 0.0;  ///< series resistance; 0 = ideal source
  double capacity_ah = 0.0;              ///< charge for discharge; 0 = never discharges
  double empty_voltage_v = 10.0;         ///< open-circuit voltage when the charge is used up (linear)
  double sensor_noise_v = 0.0;           ///< white noise (1 sigma) on the voltage reading

  template <class V>
  void visit(V& v) {
    v.num("voltage_v", voltage_v, "V", Range::positive(), "Open-circuit battery voltage at the start of a run.");
    v.num("internal_resistance_ohm", internal_resistance_ohm, "ohm", Range::non_negative(),
          "Battery internal resistance: the motors see V - R_int I_batt (0 = ideal source).");
    v.num("capacity_ah", capacity_ah, "A h", Range::non_negative(),
          "Battery charge; the open-circuit voltage falls linearly to empty_voltage_v as it is used (0 = no discharge).");
    v.num("empty_voltage_v", empty_voltage_v, "V", Range::positive(), "Open-circuit voltage of an empty battery.");
    v.num("sensor_noise_v", sensor_noise_v, "V", Range::non_negative(), "White noise (standard deviation) of the battery-voltage reading.");
  }
};

/// `sim.drive`: non-ideal drive-train effects (docs/model.md).
struct SimDriveParams {
  double coulomb_friction_nm = 0.0;  ///< dry friction torque per wheel at the wheel shaft
  double deadband_duty = 0.0;        ///< |duty| below this gives no drive (driver/motor deadband)
  double backlash_rad = 0.0;         ///< total gearbox play at the wheel shaft (0 = rigid)
  double current_limit_a = 3.2;      ///< largest motor current the H-bridge passes (0 = no limit)

  template <class V>
  void visit(V& v) {
    v.num("coulomb_friction_nm", coulomb_friction_nm, "N m", Range::non_negative(),
          "Coulomb (dry) friction torque of each gearbox at the wheel shaft, opposing the wheel's motion relative to the body (0 = off).");
    v.num("deadband_duty", deadband_duty, "", Range::closed(0.0, 0.5),
          "Duty deadband: |duty| below this drives nothing, above it the duty is used as given (0 = off).");
    v.num("backlash_rad", backlash_rad, "rad", Range::closed(0.0, 0.5),
          "Gearbox backlash (total play) at the wheel shaft: inside it the motor side (the rotor, motors.<side>.inertia_kgm2 "
          "less robot.wheel_inertia_kgm2) turns without driving the wheel; the encoders, on the motor shaft, see the motor "
          "side (0 = rigid gearbox).");
    v.num("current_limit_a", current_limit_a, "A", Range::closed(0.0, 100.0),
          "Largest current each motor's H-bridge channel passes: the motor's electrical torque is held to +-K I (the "
          "TB6612FNG's 3.2 A peak rating; 0 = no limit).");
  }
};

/// `sim.ground`: the contact between tyres and floor.
struct SimGroundParams {
  double friction_coefficient = 0.8;  ///< mu between tyre and floor (0 = the tyres never slip)

  template <class V>
  void visit(V& v) {
    v.num("friction_coefficient", friction_coefficient, "", Range::closed(0.0, 10.0),
          "Friction coefficient mu between tyre and floor: a wheel rolls while the forward force it needs is at most "
          "mu N/2 (N the load on both wheels), and slides beyond, its spin and its ground speed parting; the encoders "
          "see the spin (0 = the tyres never slip).");
  }
};

/// `sim.imu`: mounting point and error model of the IMU (MPU-9250 defaults).
struct SimImuParams {
  double offset_x_m = 0.0;   ///< mounting point from the axle midpoint, body frame, forward
  double offset_y_m = 0.0;   ///< ... left
  double offset_z_m = 0.10;  ///< ... up (along the body)
  double gyro_noise_density_radps_rthz = 1.745e-4;  ///< 0.01 deg/s/sqrt(Hz)
  double gyro_bias_radps = 0.0;                     ///< constant bias, each axis (sign alternates x,y,z: +,-,+)
  double gyro_bias_walk_radps_rts = 0.0;            ///< bias random walk density [rad/s/sqrt(s)]
  double gyro_full_scale_radps = 34.9066;           ///< +-2000 deg/s
  double accel_noise_density_mps2_rthz = 2.94e-3;   ///< 300 ug/sqrt(Hz)
  double accel_bias_mps2 = 0.0;                     ///< constant bias, each axis (sign alternates +,-,+)
  double accel_bias_walk_mps2_rts = 0.0;            ///< bias random walk density [m/s^2/sqrt(s)]
  double accel_full_scale_mps2 = 39.2266;           ///< +-4 g
  double bandwidth_hz = 0.0;                        ///< noise bandwidth; 0 = half the control rate (Nyquist)
  bool quantize = true;                             ///< 16-bit quantisation over the full scale

  template <class V>
  void visit(V& v) {
    v.num("offset_x_m", offset_x_m, "m", Range::any(), "IMU position from the axle midpoint along the body's forward axis.");
    v.num("offset_y_m", offset_y_m, "m", Range::any(), "IMU position from the axle midpoint along the body's left axis.");
    v.num("offset_z_m", offset_z_m, "m", Range::any(), "IMU position from the axle midpoint along the body's up axis.");
    v.num("gyro_noise_density_radps_rthz", gyro_noise_density_radps_rthz, "rad/s/sqrt(Hz)", Range::non_negative(),
          "Gyro white-noise density (MPU-9250: 0.01 deg/s/sqrt(Hz)); sigma per sample = density sqrt(bandwidth).");
    v.num("gyro_bias_radps", gyro_bias_radps, "rad/s", Range::any(),
          "Constant gyro bias, applied as +b, -b, +b on x, y, z.");
    v.num("gyro_bias_walk_radps_rts", gyro_bias_walk_radps_rts, "rad/s/sqrt(s)", Range::non_negative(),
          "Gyro bias random walk: the bias changes by N(0, (q sqrt(dt))^2) each sample.");
    v.num("gyro_full_scale_radps", gyro_full_scale_radps, "rad/s", Range::positive(),
          "Gyro full scale: readings saturate at +-this (MPU-9250 at +-2000 deg/s).");
    v.num("accel_noise_density_mps2_rthz", accel_noise_density_mps2_rthz, "m/s^2/sqrt(Hz)", Range::non_negative(),
          "Accelerometer white-noise density (MPU-9250: 300 ug/sqrt(Hz)).");
    v.num("accel_bias_mps2", accel_bias_mps2, "m/s^2", Range::any(),
          "Constant accelerometer bias, applied as +b, -b, +b on x, y, z.");
    v.num("accel_bias_walk_mps2_rts", accel_bias_walk_mps2_rts, "m/s^2/sqrt(s)", Range::non_negative(),
          "Accelerometer bias random walk density.");
    v.num("accel_full_scale_mps2", accel_full_scale_mps2, "m/s^2", Range::positive(),
          "Accelerometer full scale: readings saturate at +-this (MPU-9250 at +-4 g).");
    v.num("bandwidth_hz", bandwidth_hz, "Hz", Range::non_negative(),
          "Bandwidth that sets the per-sample noise from the densities; 0 = half the control rate.");
    v.flag("quantize", quantize, "Quantise readings to 16 bits over the full scale (LSB = full scale / 32768).");
  }
};

/// `sim`: the simulated world.
struct SimParams {
  double physics_rate_hz = 1000.0;         ///< RK4 steps per second
  double ground_contact_angle_rad = 1.45;  ///< |theta| at which the body touches the ground
  double body_roll_inertia_kgm2 = 3.755e-4;  ///< J_xx about the centre of mass (report Table II)
  double wheel_radius_left_m = 0.0;   ///< true left wheel radius; 0 = robot.wheel_radius_m
  double wheel_radius_right_m = 0.0;  ///< true right wheel radius; 0 = robot.wheel_radius_m
  SimBatteryParams battery;
  SimDriveParams drive;
  SimGroundParams ground;
  SimImuParams imu;

  template <class V>
  void visit(V& v) {
    v.num("physics_rate_hz", physics_rate_hz, "Hz", Range::closed(10.0, 1.0e6),
          "Rate of the fixed-step 4th-order Runge-Kutta integration; commands are held over each control period.");
    v.num("ground_contact_angle_rad", ground_contact_angle_rad, "rad", Range::open_closed(0.0, 1.5707963267948966),
          "Body angle |theta| at which the body touches the ground: the run records the fall and the robot stays there.");
    v.num("body_roll_inertia_kgm2", body_roll_inertia_kgm2, "kg m^2", Range::positive(),
          "Body moment of inertia about its forward axis through the centre of mass (J_xx, report Table II); enters the yaw inertia when the body leans.");
    v.num("wheel_radius_left_m", wheel_radius_left_m, "m", Range::non_negative(),
          "True radius of the simulated left wheel (unequal wheels, for odometry calibration); 0 = robot.wheel_radius_m.");
    v.num("wheel_radius_right_m", wheel_radius_right_m, "m", Range::non_negative(),
          "True radius of the simulated right wheel; 0 = robot.wheel_radius_m.");
    v.section("battery", battery, "Battery seen by the motors and the voltage sensor.", Presence::optional);
    v.section("drive", drive, "Drive-train effects: current limit, Coulomb friction, deadband, gearbox play.", Presence::optional);
    v.section("ground", ground, "Tyre-floor contact (slip).", Presence::optional);
    v.section("imu", imu, "IMU mounting point and error model (MPU-9250 defaults).", Presence::optional);
  }
};

}  // namespace bb
