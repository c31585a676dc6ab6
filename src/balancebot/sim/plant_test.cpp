#include "balancebot/sim/plant.hpp"
#include "balancebot/sim/test_plant_inputs.hpp"

#include "balancebot/model/planar_model.hpp"

#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {

/// Plant state with both wheels at the planar state x = [theta, theta_dot, phi, phi_dot].
PlantState from_planar(const State4& x) {
  PlantState s;
  s.theta_rad = x[kTheta];
  s.theta_dot_radps = x[kThetaDot];
  s.phi_left_rad = s.phi_right_rad = x[kPhi];
  s.phi_left_dot_radps = s.phi_right_dot_radps = x[kPhiDot];
  return s;
}

State4 planar_part(const PlantState& d) {
  return {d.theta_rad, d.theta_dot_radps, 0.5 * (d.phi_left_rad + d.phi_right_rad),
          0.5 * (d.phi_left_dot_radps + d.phi_right_dot_radps)};
}

TEST(Plant, EqualWheelsReduceExactlyToThePlanarModel) {
  // Different motors on each side (Table III) but equal wheel inertia: the sum
  // of the torques drives pitch and forward motion as in the planar model (model/planar_model.hpp).
  const Config cfg;
  const Plant plant(plant_config(cfg));
  const PlanarCoefficients k = planar_coefficients(cfg.robot, cfg.motors);
  const State4 states[] = {{0.3, -1.2, 2.0, 4.0}, {-0.8, 2.5, -1.0, -7.0}, {1.2, 0.1, 0.0, 0.5}};
  for (const State4& x : states) {
    for (double u : {-0.7, 0.0, 0.4}) {
      const State4 want = planar_dynamics(k, x, u, 11.1);
      const State4 got = planar_part(plant.derivative(from_planar(x), driven(u, 11.1)));
      for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], 1e-12 * (1 + std::abs(want[i]))) << i;
    }
  }
}

TEST(Plant, LinearisationAboutUprightMatchesTheFoundationsAandB) {
  // Central finite differences of the 3D model with equal wheels, against
  // model/planar_model's analytic A and B at the nominal voltage.
  const Config cfg;
  const Plant plant(plant_config(cfg));
  const LinearModel lin = linearize_upright(cfg.robot, cfg.motors);
  const double v = nominal_voltage(cfg.motors);
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    State4 dx = State4::Zero();
    dx[j] = h;
    const State4 col = (planar_part(plant.derivative(from_planar(dx), driven(0.0, v))) -
                        planar_part(plant.derivative(from_planar(-dx), driven(0.0, v)))) / (2 * h);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(col[i], lin.A(i, j), 1e-6 * (1 + std::abs(lin.A(i, j)))) << i << "," << j;
  }
  const State4 bcol = (planar_part(plant.derivative(from_planar(State4::Zero()), driven(h, v))) -
                       planar_part(plant.derivative(from_planar(State4::Zero()), driven(-h, v)))) / (2 * h);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(bcol[i], lin.B[i], 1e-6 * (1 + std::abs(lin.B[i]))) << i;
}

TEST(Plant, EnergyIsConservedWithMotorsDisconnectedAndNoFriction) {
  // Motors disabled (no back-EMF path), viscous friction zero: no torque at
  // all, so E = T + V is an invariant of the 3D dynamics (including the yaw
  // and lean gyroscopic terms). Different wheel inertias exercise M12.
  Config cfg = load_config("", {"motors.left.friction_nms_per_rad=0", "motors.right.friction_nms_per_rad=0",
                                "motors.right.inertia_kgm2=0.0015", "sim.ground.friction_coefficient=0"});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.theta_rad = 0.4;
  s.theta_dot_radps = -0.5;
  s.phi_left_dot_radps = 3.0;
  s.phi_right_dot_radps = 9.0;  // turning and rolling
  const DriveInput off;          // enabled = false
  const double e0 = plant.energy(s);
  double worst = 0.0, widest = 0.0;
  for (int i = 0; i < 10000; ++i) {  // 10 s at 1 kHz
    plant.rk4_step(s, off, 1e-3);
    worst = std::max(worst, std::abs(plant.energy(s) - e0) / std::abs(e0));
    widest = std::max(widest, std::abs(s.theta_rad));
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(widest, 3.0);  // it really swung, through the ground (Plant has no contact)
  EXPECT_GT(std::abs(s.psi_rad), 1.0);  // and turned
}

TEST(Plant, EqualDutyDrivesAStraightLineOppositeDutyTurnsInPlace) {
  // Identical motors on both sides.
  Config cfg = load_config("", equal_motor_sets());
  const Plant plant(plant_config(cfg));
  {
    PlantState s;
    for (int i = 0; i < 300; ++i) plant.rk4_step(s, driven(0.3, 12.0), 1e-3);
    EXPECT_GT(s.x_m, 0.001);
    EXPECT_EQ(s.y_m, 0.0);
    EXPECT_EQ(s.psi_rad, 0.0);
  }
  {
    // Opposite duty, body held upright by symmetry: the pitch torques cancel,
    // the wheels settle where motor torque balances damping, i.e. at relative
    // speed w = (tau_s/V_nom) u V / (tau_s/omega_NL) = u V omega_NL / V_nom,
    // and the yaw rate is psi_dot = r (w_R - w_L) / b = 2 r w / b.
    PlantState s;
    DriveInput in = driven(0.0, 12.0);
    in.duty_left = -0.5;
    in.duty_right = 0.5;
    for (int i = 0; i < 20000; ++i) plant.rk4_step(s, in, 1e-3);
    const double w = 0.5 * 12.0 * 42.76 / 12.0;
    const double want = 2.0 * cfg.robot.wheel_radius_m * w / cfg.robot.baseline_m;
    const PlantRates r = plant.rates(s, in);
    EXPECT_NEAR(r.psi_dot_radps, want, 1e-9 * want);
    EXPECT_NEAR(r.v_mps, 0.0, 1e-12);
    EXPECT_NEAR(s.theta_rad, 0.0, 1e-12);
    EXPECT_NEAR(std::hypot(s.x_m, s.y_m), 0.0, 1e-12);
  }
}

TEST(Plant, ImpulseChangesMomentumByTheImpulse) {
  // A horizontal impulse p at height h above the axle changes the generalised
  // momentum M q by (p, 0, p h cos theta).
  const Config cfg;
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.theta_rad = 0.2;
  PlantState after = s;
  plant.apply_impulse(after, 0.3, 0.14);
  // Linear momentum along x of the whole robot: m_b v_G,x + m_w v + wheel spin term / r.
  const auto& rb = cfg.robot;
  const double r = rb.wheel_radius_m;
  const double v = 0.5 * r * (after.phi_left_dot_radps + after.phi_right_dot_radps);
  // The rotors (J_r, turning at phi_dot - kappa theta_dot) carry -kappa J_r theta_dot / r of it.
  const double J = cfg.motors.left.inertia_kgm2 + cfg.motors.right.inertia_kgm2;
  const double rotors = rotor_inertia(rb, cfg.motors.left) + rotor_inertia(rb, cfg.motors.right);
  const double p1 = (rb.body_mass_kg + rb.wheel_mass_kg + J / (r * r)) * v +
                    (rb.body_mass_kg * rb.com_height_m * std::cos(s.theta_rad) - rotor_coupling(rb) * rotors / r) * after.theta_dot_radps;
  EXPECT_NEAR(p1, 0.3, 1e-12);
}

}  // namespace
}  // namespace bb

namespace bb {
namespace {

Config with_backlash(double b) {
  // Identical motors, so that turning in place keeps the body exactly upright.
  std::vector<std::string> sets = {"sim.drive.backlash_rad=" + std::to_string(b)};
  for (const auto& s : equal_motor_sets()) sets.push_back(s);
  return load_config("", sets);
}

DriveInput turning(double u) {
  DriveInput in;
  in.enabled = true;
  in.duty_left = -u;
  in.duty_right = u;
  return in;
}

TEST(PlantBacklash, TheMotorSidesCrossThePlayThenTurnTheRobotAtTheRigidRate) {
  // Turning in place from rest (duty -0.3 left, +0.3 right), B = 0.06 rad:
  // no torque reaches a wheel until its motor side has turned through half
  // the play; then the steady yaw rate is the rigid gearbox's,
  // psi_dot = 2 r u V omega_NL / (V_nom b), since the play stores no torque.
  const double B = 0.06;
  const Config cfg = with_backlash(B);
  const Plant plant(plant_config(cfg));
  ASSERT_TRUE(plant.has_backlash());
  PlantState s;
  const DriveInput in = turning(0.3);
  double first_motion_s = -1.0;  // end of the first step after which the robot turns
  for (int i = 0; i < 5000; ++i) {
    plant.rk4_step(s, in, 1e-3);
    if (first_motion_s < 0.0 && plant.rates(s, in).psi_dot_radps != 0.0) first_motion_s = (i + 1) * 1e-3;
    if (first_motion_s < 0.0) {
      EXPECT_EQ(s.phi_right_dot_radps, 0.0);
      EXPECT_LT(s.gear_right_rad, B / 2);
    }
  }
  // The motor side (the rotor, J_r = 0.0012 - 8.9e-6 kg m^2) under 0.3 x 0.56 N m crosses
  // 0.03 rad in about sqrt(2 x 0.03 J_r / 0.168) = 21 ms (back-EMF slows it a little).
  EXPECT_GT(first_motion_s, 0.018);
  EXPECT_LT(first_motion_s, 0.03);
  const double want = 2.0 * cfg.robot.wheel_radius_m * 0.3 * 42.76 / cfg.robot.baseline_m;
  EXPECT_NEAR(plant.rates(s, in).psi_dot_radps, want, 1e-6 * want);
  EXPECT_EQ(s.theta_rad, 0.0);
  // At steady speed the gear carries only the wheel's viscous loss: delta sits at the edge of the play.
  EXPECT_NEAR(s.gear_right_rad, B / 2, 1e-3);
  EXPECT_NEAR(s.gear_left_rad, -B / 2, 1e-3);
}

TEST(PlantBacklash, ReversingTheDutyTakesUpThePlayTheOtherWay) {
  const double B = 0.04;
  const Plant plant(plant_config(with_backlash(B)));
  PlantState s;
  for (int i = 0; i < 1000; ++i) plant.rk4_step(s, turning(0.3), 1e-3);
  EXPECT_NEAR(s.gear_right_rad, B / 2, 1e-3);
  for (int i = 0; i < 1000; ++i) plant.rk4_step(s, turning(-0.3), 1e-3);
  EXPECT_NEAR(s.gear_right_rad, -B / 2, 1e-3);
  EXPECT_NEAR(s.gear_left_rad, B / 2, 1e-3);
}

TEST(PlantBacklash, WithoutDriveTheGearContactOnlyDissipates) {
  // Motors disconnected, no friction: the only non-conservative force is the
  // contact damper, so the energy (with the contact spring's) does not rise
  // beyond the fixed-step integration error of the non-smooth contact
  // (measured: at most a few 1e-4 of the total per impact) and falls overall.
  Config cfg = load_config("", {"sim.drive.backlash_rad=0.05", "motors.left.friction_nms_per_rad=0",
                                "motors.right.friction_nms_per_rad=0", "sim.ground.friction_coefficient=0"});
  const Plant plant(plant_config(cfg));
  PlantState s;
  s.theta_rad = 0.2;
  s.phi_left_dot_radps = 2.0;
  s.phi_right_dot_radps = -1.0;
  s.gear_left_dot_radps = 3.0;  // motor sides moving relative to the wheels
  s.gear_right_dot_radps = -2.0;
  const DriveInput off;
  const double e0 = plant.energy(s);
  double e_prev = e0;
  int contacts = 0;
  for (int i = 0; i < 2000; ++i) {
    const bool was = std::abs(s.gear_left_rad) > 0.025;
    plant.rk4_step(s, off, 1e-3);
    const double e = plant.energy(s);
    EXPECT_LT(e, e_prev + 1e-3 * std::abs(e0)) << i;
    e_prev = e;
    if (!was && std::abs(s.gear_left_rad) > 0.025) ++contacts;
  }
  EXPECT_GE(contacts, 1);
  EXPECT_LT(e_prev, e0);
}

}  // namespace
}  // namespace bb
