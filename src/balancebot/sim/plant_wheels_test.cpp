// Unequal wheel radii in the plant (sim.wheel_radius_left_m / _right_m), used to
// check odometry calibration against a robot whose wheels differ.
#include "balancebot/sim/plant.hpp"

#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

TEST(PlantWheels, EnergyIsConservedWithUnequalWheels) {
  // No motor or friction torque: E = T + V is invariant whatever the radii (the
  // mass matrix is the Hessian of T with J_i / r_i^2 per side).
  Config cfg = load_config("", {"motors.left.friction_nms_per_rad=0", "motors.right.friction_nms_per_rad=0", "sim.ground.friction_coefficient=0",
                                "sim.wheel_radius_left_m=0.0410", "sim.wheel_radius_right_m=0.0395"});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.theta_rad = 0.3;
  s.phi_left_dot_radps = 4.0;
  s.phi_right_dot_radps = 7.0;
  const double e0 = plant.energy(s);
  double worst = 0.0;
  for (int i = 0; i < 5000; ++i) {
    plant.rk4_step(s, DriveInput{}, 1e-3);
    worst = std::max(worst, std::abs(plant.energy(s) - e0) / std::abs(e0));
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(PlantWheels, EqualWheelSpeedsCurveTowardTheSmallerWheel) {
  // Both wheels at 10 rad/s, upright, left radius 1 % larger: v = (r_L + r_R) 10 / 2,
  // psi_dot = (r_R - r_L) 10 / b = (0.04025 - 0.0406525) * 10 / 0.206 = -0.01954 rad/s
  // (clockwise: the robot curves toward the smaller right wheel).
  Config cfg = load_config("", {"sim.wheel_radius_left_m=0.0406525"});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.phi_left_dot_radps = s.phi_right_dot_radps = 10.0;
  const PlantState d = plant.derivative(s, DriveInput{});
  EXPECT_NEAR(d.psi_rad, (0.04025 - 0.0406525) * 10.0 / 0.206, 1e-12);
  EXPECT_NEAR(d.x_m, 0.5 * (0.04025 + 0.0406525) * 10.0, 1e-12);
  EXPECT_EQ(plant.wheel_radius_left(), 0.0406525);
  EXPECT_EQ(plant.wheel_radius_right(), 0.04025);
}

}  // namespace
}  // namespace bb
