// Plant::motor_torque, the plant's public per-motor torque (issue 16's mutation
// check found it untested): at stall it is the stall torque scaled by duty and
// voltage, it vanishes at the no-load speed, a duty inside the deadband drives
// nothing (only the back-EMF brakes), and it agrees with the torque and current
// the plant's rates use.
#include "balancebot/sim/plant.hpp"
#include "balancebot/sim/test_plant_inputs.hpp"

#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

TEST(PlantMotorTorque, StallTorqueAndNoLoadSpeedOfTheConfiguredMotors) {
  const Config cfg;
  const Plant plant(plant_config(cfg));
  const MotorParams* m[2] = {&cfg.motors.left, &cfg.motors.right};
  for (int side = 0; side < 2; ++side) {
    const MotorParams& p = *m[side];
    // Stall: tau_s * duty * V / V_nom.
    for (double duty : {1.0, 0.5, -0.3}) {
      double current = 0.0;
      const double tau = plant.motor_torque(side, duty, 0.0, driven(duty, 11.0), &current);
      EXPECT_NEAR(tau, p.stall_torque_nm * duty * 11.0 / p.nominal_voltage_v, 1e-12) << side << " " << duty;
      EXPECT_NEAR(current, tau / p.torque_constant_nm_per_a, 1e-12);
    }
    // Full duty at the nominal voltage: no torque at the no-load speed, braking above it.
    const DriveInput full = driven(1.0, p.nominal_voltage_v);
    EXPECT_NEAR(plant.motor_torque(side, 1.0, p.no_load_speed_radps, full), 0.0, 1e-12) << side;
    EXPECT_LT(plant.motor_torque(side, 1.0, 1.1 * p.no_load_speed_radps, full), 0.0);
    EXPECT_GT(plant.motor_torque(side, 1.0, 0.9 * p.no_load_speed_radps, full), 0.0);
    // Motors off: only the viscous friction of the gearbox.
    DriveInput off = full;
    off.enabled = false;
    double current = 1.0;
    EXPECT_NEAR(plant.motor_torque(side, 1.0, 10.0, off, &current), -p.friction_nms_per_rad * 10.0, 1e-15);
    EXPECT_EQ(current, 0.0);
  }
}

TEST(PlantMotorTorque, DeadbandDrivesNothingAndTheBoundaryDrives) {
  Config cfg;
  cfg.sim.drive.deadband_duty = 0.1;
  const Plant plant(plant_config(cfg));
  const MotorParams& p = cfg.motors.left;
  const double w = 5.0;
  const double braking = plant.motor_torque(0, 0.0, w, driven(0.0, 12.0));
  EXPECT_NEAR(braking, -p.stall_torque_nm / p.no_load_speed_radps * w, 1e-12);  // back-EMF and friction
  EXPECT_EQ(plant.motor_torque(0, 0.099, w, driven(0.099, 12.0)), braking);
  EXPECT_EQ(plant.motor_torque(0, -0.099, w, driven(-0.099, 12.0)), braking);
  EXPECT_NEAR(plant.motor_torque(0, 0.1, w, driven(0.1, 12.0)) - braking, p.stall_torque_nm * 0.1, 1e-12);
}

TEST(PlantMotorTorque, AgreesWithTheTorqueAndCurrentOfThePlantsRates) {
  const Config cfg;
  const Plant plant(plant_config(cfg));
  for (double duty : {0.8, -0.4}) {
    PlantState s;
    s.theta_dot_radps = 0.7;
    s.phi_left_dot_radps = 9.0;
    s.phi_right_dot_radps = -3.0;
    DriveInput in = driven(duty, 11.5);
    in.duty_right = -duty;
    const PlantRates r = plant.rates(s, in);
    double il = 0.0, ir = 0.0;
    const double tl = plant.motor_torque(0, in.duty_left, s.phi_left_dot_radps - s.theta_dot_radps, in, &il);
    const double tr = plant.motor_torque(1, in.duty_right, s.phi_right_dot_radps - s.theta_dot_radps, in, &ir);
    EXPECT_NEAR(tl, r.tau_left_nm, 1e-12) << duty;
    EXPECT_NEAR(tr, r.tau_right_nm, 1e-12) << duty;
    EXPECT_NEAR(il, r.current_left_a, 1e-12);
    EXPECT_NEAR(ir, r.current_right_a, 1e-12);
  }
}

}  // namespace
}  // namespace bb
