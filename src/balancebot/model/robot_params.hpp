#pragma once
/// @file robot_params.hpp
/// Physical parameters of a two-wheeled balancing robot: the `robot` and `motors`
/// sections of the configuration. Defaults are the seed robot (report Tables III
/// and IV, with the corrections of the reading notes): they are the built-in
/// configuration and are shipped as config/seed.yaml.

#include "balancebot/core/param_visitor.hpp"

namespace bb {

/// `robot`: rigid-body and geometry parameters (report Table IV, §II.C.5).
struct RobotParams {
  double body_mass_kg = 1.062;             ///< m_b
  double wheel_mass_kg = 0.022;            ///< m_w, both wheels together
  double body_pitch_inertia_kgm2 = 0.00376;  ///< I_b about the centre of mass, pitch axis
  double body_yaw_inertia_kgm2 = 5.234e-4;   ///< J_zz about the centre of mass (Table II)
  double wheel_radius_m = 0.04025;         ///< r (wheel diameter 0.0805 m)
  double com_height_m = 0.14;              ///< L, wheel axle to the body's centre of mass
  double baseline_m = 0.206;               ///< distance between the wheel contact points
  double encoder_counts_per_rev = 979.62;  ///< encoder counts per wheel revolution (48 CPR x 20.4)
  double gravity_mps2 = 9.81;              ///< g
  double wheel_inertia_kgm2 = 8.911e-6;    ///< J_w, each wheel's own inertia about its axle (11 g disc, r 4.025 cm)
  double gear_ratio = 20.4;                ///< G, motor turns per wheel turn

  template <class V>
  void visit(V& v) {
    v.num("body_mass_kg", body_mass_kg, "kg", Range::positive(), "Mass of the body (everything but the wheels), m_b.");
    v.num("wheel_mass_kg", wheel_mass_kg, "kg", Range::non_negative(), "Mass of both wheels together, m_w.");
    v.num("body_pitch_inertia_kgm2", body_pitch_inertia_kgm2, "kg m^2", Range::positive(),
          "Body moment of inertia about its centre of mass, pitch axis (I_b).");
    v.num("body_yaw_inertia_kgm2", body_yaw_inertia_kgm2, "kg m^2", Range::positive(),
          "Body moment of inertia about the vertical axis through its centre of mass (J_zz).");
    v.num("wheel_radius_m", wheel_radius_m, "m", Range::positive(), "Wheel radius r.");
    v.num("com_height_m", com_height_m, "m", Range::positive(), "Distance L from the wheel axle to the body's centre of mass.");
    v.num("baseline_m", baseline_m, "m", Range::positive(), "Distance between the two wheels' contact points (wheel base b).");
    v.num("encoder_counts_per_rev", encoder_counts_per_rev, "counts", Range::positive(),
          "Encoder counts per wheel revolution (after the gearbox).");
    v.num("gravity_mps2", gravity_mps2, "m/s^2", Range::positive(), "Gravitational acceleration g.");
    v.num("wheel_inertia_kgm2", wheel_inertia_kgm2, "kg m^2", Range::positive(),
          "Each wheel's own inertia about its axle (J_w: wheel and tyre, turning with the wheel). The rest of "
          "motors.<side>.inertia_kgm2 is the motor's rotor and gears, turning with the motor relative to the body.");
    v.num("gear_ratio", gear_ratio, "", Range::closed(1.0, 1.0e6),
          "Gearbox ratio G (motor turns per wheel turn): the rotor turns at theta_dot + G (phi_dot - theta_dot). "
          "1 puts the rotor on the absolute wheel angle; a large value gives the large-ratio limit.");
  }
};

/// One motor and gearbox, all quantities referred to the wheel (gearbox output)
/// shaft (report Table III; reading notes on eq. 6-14).
struct MotorParams {
  double resistance_ohm = 6.0;          ///< R, coil resistance
  double torque_constant_nm_per_a = 0.28;  ///< K (= back-EMF constant in V s/rad) at the wheel shaft
  double friction_nms_per_rad = 2.8e-5;  ///< b, viscous friction at the wheel shaft
  double stall_torque_nm = 0.56;        ///< tau_s at the nominal voltage
  double no_load_speed_radps = 42.76;   ///< omega_NL at the nominal voltage
  double nominal_voltage_v = 12.0;      ///< voltage at which tau_s and omega_NL hold
  double inertia_kgm2 = 0.0012;         ///< wheel, gearbox and armature inertia at the wheel shaft, body held (bench)
  int motor_polarity = 1;               ///< +1 or -1: sign from duty to forward wheel torque
  int encoder_polarity = 1;             ///< +1 or -1: sign from forward wheel rotation to counts

  template <class V>
  void visit(V& v) {
    v.num("resistance_ohm", resistance_ohm, "ohm", Range::positive(), "Coil resistance R.");
    v.num("torque_constant_nm_per_a", torque_constant_nm_per_a, "N m/A", Range::positive(),
          "Motor constant K at the wheel shaft (torque per amp = back-EMF volts per rad/s).");
    v.num("friction_nms_per_rad", friction_nms_per_rad, "N m s/rad", Range::non_negative(),
          "Viscous friction b at the wheel shaft.");
    v.num("stall_torque_nm", stall_torque_nm, "N m", Range::positive(), "Stall torque tau_s at the nominal voltage (K V / R).");
    v.num("no_load_speed_radps", no_load_speed_radps, "rad/s", Range::positive(),
          "No-load wheel speed omega_NL at the nominal voltage (K V / (K^2 + R b)).");
    v.num("nominal_voltage_v", nominal_voltage_v, "V", Range::positive(), "Voltage at which stall torque and no-load speed hold.");
    v.num("inertia_kgm2", inertia_kgm2, "kg m^2", Range::positive(),
          "Inertia of wheel, gearbox and armature at the wheel shaft with the body held, as a bench test measures it "
          "(I = tau_m (b + K^2/R)). The model splits it: robot.wheel_inertia_kgm2 turns with the wheel, the rest (the rotor "
          "J_r, reflected through the gearbox) with the motor relative to the body.");
    v.integer("motor_polarity", motor_polarity, "", Range::closed(-1, 1), "+1 or -1: sign from positive duty to forward wheel torque.");
    v.integer("encoder_polarity", encoder_polarity, "", Range::closed(-1, 1), "+1 or -1: sign from forward wheel rotation to encoder counts.");
  }
};

/// The rotor's share of a motor's wheel-shaft inertia, J_r = inertia_kgm2 - J_w
/// (never below 0).
inline double rotor_inertia(const RobotParams& robot, const MotorParams& motor) {
  const double j = motor.inertia_kgm2 - robot.wheel_inertia_kgm2;
  return j > 0.0 ? j : 0.0;
}

/// kappa = 1 - 1/G: the rotor's kinetic energy is 1/2 J_r (phi_dot - kappa theta_dot)^2
/// (its absolute speed theta_dot + G (phi_dot - theta_dot), over G; docs/model.md).
inline double rotor_coupling(const RobotParams& robot) { return 1.0 - 1.0 / robot.gear_ratio; }

/// `motors`: the left and right motor (Table III gives both).
struct MotorPair {
  MotorParams left{6.1, 0.278, 2.82e-5, 0.56, 42.76, 12.0, 0.0012, 1, 1};
  MotorParams right{5.9, 0.281, 2.79e-5, 0.54, 42.56, 12.0, 0.0012, 1, 1};

  template <class V>
  void visit(V& v) {
    v.section("left", left, "Left motor (Table III, left column).");
    v.section("right", right, "Right motor (Table III, right column).");
  }
};

}  // namespace bb
