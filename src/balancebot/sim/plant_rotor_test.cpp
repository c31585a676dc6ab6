// The rotor turning with the motor, the H-bridge's current limit and tyre slip
// (docs/model.md).
#include "balancebot/sim/plant.hpp"

#include "balancebot/config/config.hpp"
#include "balancebot/model/planar_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace bb {
namespace {

DriveInput driven_sides(double left, double right) {
  DriveInput in;
  in.enabled = true;
  in.duty_left = left;
  in.duty_right = right;
  return in;
}

/// theta(t) at 1 kHz for `steps` steps of constant duty u from a small forward lean.
std::vector<double> pitch_run(const Config& cfg, double u, int steps) {
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.theta_rad = 0.05;
  std::vector<double> out;
  for (int i = 0; i < steps; ++i) {
    plant.rk4_step(s, driven_sides(u, u), 1e-3);
    out.push_back(s.theta_rad);
  }
  return out;
}

TEST(PlantRotor, GearRatioOneIsTheRotorOnTheAbsoluteWheelAngle) {
  // G = 1: kappa = 0, the rotor's energy 1/2 J_r phi_dot^2, as if all of
  // motors.*.inertia_kgm2 turned with the wheel (wheel_inertia = the whole).
  const auto a = pitch_run(load_config("", {"robot.gear_ratio=1", "sim.ground.friction_coefficient=0"}), 0.6, 300);
  const auto b = pitch_run(load_config("", {"robot.wheel_inertia_kgm2=0.0012", "sim.ground.friction_coefficient=0",
                                            "motors.left.inertia_kgm2=0.0012", "motors.right.inertia_kgm2=0.0012"}),
                           0.6, 300);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << i;
}

TEST(PlantRotor, TheRotorRelativeToTheBodyIsNoReactionWheel) {
  // Full duty against a forward lean: on the absolute wheel angle the rotor's
  // inertia rights the body as a reaction wheel would; turning with the motor
  // it does not, so the body is righted more slowly (docs/model.md).
  const Config placed = load_config("", {"sim.ground.friction_coefficient=0"});
  const Config absolute = load_config("", {"robot.gear_ratio=1", "sim.ground.friction_coefficient=0"});
  const auto p = pitch_run(placed, 1.0, 200), a = pitch_run(absolute, 1.0, 200);
  // At 0.2 s both have pitched backwards, the absolute rotor by much more.
  EXPECT_LT(a.back(), p.back());
  EXPECT_GT(std::abs(a.back() - p.back()), 0.2 * std::abs(a.back() - 0.05));
}

TEST(PlantRotor, LargeRatioLimitAndExactDifferByTheInverseRatio) {
  // kappa = 1 - 1/G: the linear model's pitch row moves smoothly toward the
  // limit; at G = 20.4 the difference from the limit is of order 1/G.
  const Config exact = load_config("", {});
  const Config limit = load_config("", {"robot.gear_ratio=1e6"});
  const LinearModel le = linearize_upright(exact.robot, exact.motors);
  const LinearModel ll = linearize_upright(limit.robot, limit.motors);
  const double rel = std::abs(le.B[kThetaDot] - ll.B[kThetaDot]) / std::abs(ll.B[kThetaDot]);
  EXPECT_GT(rel, 1e-4);
  EXPECT_LT(rel, 2.0 / 20.4);
  // The linearisation of the 3-D plant agrees with the planar model at both.
  for (const Config* c : {&exact, &limit}) {
    const Plant plant(plant_config(*c));
    const LinearModel lin = linearize_upright(c->robot, c->motors);
    const double h = 1e-6;
    PlantState up, dn;
    up.theta_rad = h;
    dn.theta_rad = -h;
    const double col = (plant.derivative(up, driven_sides(0, 0)).theta_dot_radps - plant.derivative(dn, driven_sides(0, 0)).theta_dot_radps) / (2 * h);
    EXPECT_NEAR(col, lin.A(kThetaDot, kTheta), 1e-6 * std::abs(lin.A(kThetaDot, kTheta)));
  }
}

TEST(PlantRotor, ABenchTestWithTheBodyHeldMeasuresTheWholeInertia) {
  // The body held (theta = 0 always), the wheel's and the rotor's inertia add:
  // motors.<side>.inertia_kgm2 is what the bench measures. Pitch row aside, the
  // wheel row of the mass matrix carries J_w + J_r = inertia_kgm2: a wheel spun
  // with the body at rest and the motors off keeps v r M11 = generalised momentum.
  const Config cfg = load_config("", {"sim.ground.friction_coefficient=0"});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.phi_left_dot_radps = s.phi_right_dot_radps = 10.0;
  const double e = plant.energy(s);
  const auto& rb = cfg.robot;
  const double v = rb.wheel_radius_m * 10.0;
  const double want = 0.5 * (rb.body_mass_kg + rb.wheel_mass_kg) * v * v +
                      0.5 * (cfg.motors.left.inertia_kgm2 + cfg.motors.right.inertia_kgm2) * 100.0 + rb.body_mass_kg * rb.gravity_mps2 * rb.com_height_m;
  EXPECT_NEAR(e, want, 1e-12 * want);
}

TEST(PlantCurrentLimit, TheCurrentIsHeldToTheLimitInAReversal) {
  // Wheels spinning backwards at 30 rad/s, full forward duty: unlimited, the
  // current would be (V + K w) / R, about 3.4 A; the bridge passes 3.2 A.
  for (const double limit : {0.0, 3.2, 1.5}) {
    const Config cfg = load_config("", {"sim.drive.current_limit_a=" + std::to_string(limit)});
    const Plant plant(plant_config(cfg));
    PlantState s;
    s.phi_left_dot_radps = s.phi_right_dot_radps = -30.0;
    const PlantRates r = plant.rates(s, driven_sides(1.0, 1.0));
    const auto& m = cfg.motors.left;
    const double unlimited = (m.stall_torque_nm / m.nominal_voltage_v * 12.0 -
                              (m.stall_torque_nm / m.no_load_speed_radps - m.friction_nms_per_rad) * -30.0) /
                             m.torque_constant_nm_per_a;
    ASSERT_GT(unlimited, 3.2);
    EXPECT_NEAR(r.current_left_a, limit > 0.0 ? limit : unlimited, 1e-12) << limit;
    // The torque on the wheel is K I less the viscous friction.
    EXPECT_NEAR(r.tau_left_nm, m.torque_constant_nm_per_a * r.current_left_a - m.friction_nms_per_rad * -30.0, 1e-12);
    EXPECT_NEAR(plant.motor_torque(0, 1.0, -30.0, driven_sides(1.0, 1.0)), r.tau_left_nm, 1e-12);
  }
}

TEST(PlantCurrentLimit, BelowTheLimitNothingChanges) {
  const Config on = load_config("", {}), off = load_config("", {"sim.drive.current_limit_a=0"});
  const auto a = pitch_run(on, 0.3, 200), b = pitch_run(off, 0.3, 200);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-13) << i;
}

struct Slide {
  double max_spin_minus_ground_m = 0.0;  // r phi - x, the wheels' spin run ahead of the ground
  bool slid = false;
  double max_abs_slip_mps = 0.0;
  double worst_law = 0.0;                // max | |F| - mu N / 2 | while sliding
};

Slide full_duty_from_rest(double mu, double duty) {
  const Config cfg = load_config("", {"sim.ground.friction_coefficient=" + std::to_string(mu)});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.theta_rad = 0.3;  // leaning forward: full duty drives the wheels hard under it
  // (held past upright, it would swing the body back so fast that the wheels
  // lift: N falls to 0 at theta_dot^2 m_b L = (m_b + m_w) g)
  Slide out;
  const DriveInput in = driven_sides(duty, duty);
  for (int i = 0; i < 300 && s.theta_rad > 0.0; ++i) {  // until the body is upright
    plant.rk4_step(s, in, 1e-3);
    if (s.slide_left != 0) {
      out.slid = true;
      const PlantRates r = plant.rates(s, in);
      out.worst_law = std::max(out.worst_law, std::abs(std::abs(r.traction_left_n) - 0.5 * mu * r.normal_n));
    }
    out.max_abs_slip_mps = std::max({out.max_abs_slip_mps, std::abs(s.slip_left_mps), std::abs(s.slip_right_mps)});
    const double spin = cfg.robot.wheel_radius_m * 0.5 * (s.phi_left_rad + s.phi_right_rad);
    out.max_spin_minus_ground_m = std::max(out.max_spin_minus_ground_m, std::abs(spin - s.x_m));
  }
  return out;
}

TEST(PlantSlip, ALowFrictionFloorLetsTheWheelsSpinAheadOfTheGround) {
  const Slide ice = full_duty_from_rest(0.1, 1.0);
  EXPECT_TRUE(ice.slid);
  EXPECT_GT(ice.max_spin_minus_ground_m, 0.005);
  EXPECT_LT(ice.worst_law, 1e-9);  // sliding, the floor gives exactly mu N / 2 a wheel
  const Slide grip = full_duty_from_rest(2.0, 1.0);
  EXPECT_FALSE(grip.slid);
  EXPECT_EQ(grip.max_abs_slip_mps, 0.0);  // rolling: ground speed = r phi_dot
  EXPECT_LT(grip.max_spin_minus_ground_m, 1e-4 * ice.max_spin_minus_ground_m);  // (unequal motors: a slight turn)
}

TEST(PlantSlip, FrictionThatIsNeverExceededChangesNothing) {
  const auto a = pitch_run(load_config("", {"sim.ground.friction_coefficient=2"}), 0.3, 300);
  const auto b = pitch_run(load_config("", {"sim.ground.friction_coefficient=0"}), 0.3, 300);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]) << i;
}

TEST(PlantSlip, SlidingOnlyDissipates) {
  // Motors off, no friction in the gearboxes, wheels spun against the floor:
  // the floor's sliding friction is the only non-conservative force.
  const Config cfg = load_config("", {"sim.ground.friction_coefficient=0.2", "motors.left.friction_nms_per_rad=0",
                                      "motors.right.friction_nms_per_rad=0"});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.phi_left_dot_radps = 20.0;  // spinning, not moving: slip -r phi_dot
  s.phi_right_dot_radps = 20.0;
  s.slip_left_mps = s.slip_right_mps = -cfg.robot.wheel_radius_m * 20.0;
  s.slide_left = s.slide_right = -1;
  const DriveInput off;
  double e_prev = plant.energy(s);
  const double e0 = e_prev;
  int steps = 0;
  for (; steps < 1000 && (s.slide_left != 0 || s.slide_right != 0); ++steps) {
    plant.rk4_step(s, off, 1e-3);
    const double e = plant.energy(s);
    EXPECT_LE(e, e_prev + 1e-12) << steps;
    e_prev = e;
  }
  // Friction has brought spin and ground speed together: rolling again (in
  // about 45 ms: pushed at the axle, the axle moves nearly free of the body's
  // mass, which pitches back over it).
  EXPECT_GT(steps, 10);
  EXPECT_LT(steps, 200);
  EXPECT_LT(e_prev, e0);
  EXPECT_GT(s.x_m, 0.0);
}

}  // namespace
}  // namespace bb
