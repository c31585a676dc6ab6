#pragma once
/// @file planar_plant_testing.hpp
/// Test support, not part of the library: the planar model of
/// model/planar_model.hpp integrated by RK4 with ideal sensors, the closed
/// loop's stand-in for the simulator in the control layer's unit tests
/// (control_step_test.cpp, control_effects_test.cpp).

#include "balancebot/control/controller_config.hpp"
#include "balancebot/hal/hal.hpp"
#include "balancebot/model/planar_model.hpp"

#include <cmath>
#include <cstdint>
#include <numbers>

namespace bb::test_support {

/// The planar model of the reading notes (model/planar_model.hpp) integrated by
/// RK4, with ideal sensors: an independent stand-in for the simulator, enough to
/// close the loop on the pitch/wheel dynamics in a unit test.
struct PlanarPlant {
  explicit PlanarPlant(const ControllerConfig& cfg) : k(planar_coefficients(cfg.robot, cfg.motors)), cfg_(cfg) {}
  PlanarCoefficients k;
  ControllerConfig cfg_;
  State4 x = State4::Zero();
  double t = 0.0;
  double battery_v = 12.0;

  void step(double u, double dt) {
    const int n = 10;
    const double h = dt / n;
    for (int i = 0; i < n; ++i) {
      const State4 k1 = planar_dynamics(k, x, u, battery_v);
      const State4 k2 = planar_dynamics(k, x + 0.5 * h * k1, u, battery_v);
      const State4 k3 = planar_dynamics(k, x + 0.5 * h * k2, u, battery_v);
      const State4 k4 = planar_dynamics(k, x + h * k3, u, battery_v);
      x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    t += dt;
  }
  SensorSample sample() const {
    SensorSample s;
    s.t_s = t;
    const double g = cfg_.robot.gravity_mps2;
    s.gyro_radps = {1e-4 * std::sin(t * 37.0), x[kThetaDot], 1e-4 * std::cos(t * 41.0)};  // tiny "noise": never bit-identical
    s.accel_mps2 = {-g * std::sin(x[kTheta]), 0.0, g * std::cos(x[kTheta])};
    const double counts = (x[kPhi] - x[kTheta]) * cfg_.robot.encoder_counts_per_rev / (2 * std::numbers::pi);
    s.enc_left = s.enc_right = static_cast<std::int64_t>(std::llround(counts));
    s.battery_v = battery_v;
    return s;
  }
};

}  // namespace bb::test_support
