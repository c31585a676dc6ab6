#include "balancebot/model/planar_model.hpp"

#include "balancebot/model/transfer_functions.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

/// The sections the planar model is built from (seed robot by default).
struct Sections {
  RobotParams robot;
  MotorPair motors;
};

/// The reading notes' check case: Table IV with r = 0.04 m and I_w = 0.0024 kg m^2
/// on the absolute wheel angle (as the report's MATLAB model has it: gear ratio 1
/// puts the rotors there), and the seed robot's per-side motors.
Sections table_iv() {
  Sections c;
  c.robot.wheel_radius_m = 0.04;
  c.robot.gear_ratio = 1.0;
  return c;
}

TEST(PlanarModel, TheRotorsTurningWithTheMotorsHalveTheDutyToPitchGain) {
  // Table IV's robot with its rotors placed (large-ratio limit): the mass
  // matrix at upright is [[a, c - J_rot], [c - J_rot, d + J_rot]], and
  // B(theta_dot) = -(a + c - J_rot) g / det. Closed form, evaluated by hand:
  Sections c = table_iv();
  c.robot.gear_ratio = 1.0e6;
  const double r = 0.04, mb = 1.062, mw = 0.022, L = 0.14, jrot = 0.0024 - 2 * c.robot.wheel_inertia_kgm2;
  const double a = 0.0024 + (mb + mw) * r * r, c0 = mb * r * L - jrot * (1 - 1e-6);
  const double d = 0.00376 + mb * L * L + jrot * (1 - 1e-6) * (1 - 1e-6);
  const double g = (0.56 / 12.0 + 0.54 / 12.0) * 12.0;
  const LinearModel lin = linearize_upright(c.robot, c.motors);
  EXPECT_NEAR(lin.B[kThetaDot], -(a + c0) * g / (a * d - c0 * c0), 1e-9);
  EXPECT_NEAR(lin.A(kThetaDot, kTheta), a * mb * 9.81 * L / (a * d - c0 * c0), 1e-9);
  // Against the rotor on the wheel (Table IV's reading), the duty moves the body about half as hard.
  const LinearModel old = linearize_upright(table_iv().robot, table_iv().motors);
  EXPECT_LT(std::abs(lin.B[kThetaDot]), 0.6 * std::abs(old.B[kThetaDot]));
}

TEST(PlanarModel, AnalyticLinearisationMatchesFiniteDifferences) {
  const Sections cfg;
  const PlanarCoefficients k = planar_coefficients(cfg.robot, cfg.motors);
  const double v = nominal_voltage(cfg.motors);
  const LinearModel lin = linearize_upright(k, v);
  const double h = 1e-6;
  for (int j = 0; j < 4; ++j) {
    State4 dx = State4::Zero();
    dx[j] = h;
    const State4 col = (planar_dynamics(k, dx, 0.0, v) - planar_dynamics(k, -dx, 0.0, v)) / (2 * h);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(lin.A(i, j), col[i], 1e-6 * (1 + std::abs(col[i]))) << i << "," << j;
  }
  const State4 bcol = (planar_dynamics(k, State4::Zero(), h, v) - planar_dynamics(k, State4::Zero(), -h, v)) / (2 * h);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(lin.B[i], bcol[i], 1e-6 * (1 + std::abs(bcol[i])));
}

TEST(PlanarModel, UprightAtRestIsAnEquilibrium) {
  const Sections cfg;
  const State4 f = planar_dynamics(planar_coefficients(cfg.robot, cfg.motors), State4::Zero(), 0.0, 12.0);
  EXPECT_EQ(f.norm(), 0.0);
}

TEST(PlanarModel, FallsForwardWhenLeaningForward) {
  const Sections cfg;
  State4 x = State4::Zero();
  x[kTheta] = 0.1;
  const State4 f = planar_dynamics(planar_coefficients(cfg.robot, cfg.motors), x, 0.0, 12.0);
  EXPECT_GT(f[kThetaDot], 0.0);  // gravity tips it further
  EXPECT_LT(f[kPhiDot], 0.0);    // the wheels roll back under a falling body
}

TEST(PlanarModel, PositiveDutyDrivesTheWheelsForward) {
  const Sections cfg;
  const State4 f = planar_dynamics(planar_coefficients(cfg.robot, cfg.motors), State4::Zero(), 0.5, 12.0);
  EXPECT_GT(f[kPhiDot], 0.0);
  EXPECT_LT(f[kThetaDot], 0.0);  // reaction torque pitches the body back
}

TEST(TransferFunctions, G1MatchesTheReadingNotesForTableIV) {
  // Reading notes, eq. 16: -170.5 s / (s^3 + 16.06 s^2 - 91.04 s - 576.8), up to the sign of u.
  // Table III's motors (left tau_s 0.56, right 0.54) differ slightly from Table IV's
  // single motor; use Table IV's motor on both sides for this check.
  Sections c = table_iv();
  for (MotorParams* m : {&c.motors.left, &c.motors.right}) {
    m->stall_torque_nm = 0.56;
    m->no_load_speed_radps = 42.76;
    m->nominal_voltage_v = 12.0;
  }
  const TransferFunction g1 = g1_theta_per_duty(linearize_upright(c.robot, c.motors));
  ASSERT_EQ(g1.den.size(), 4u);
  ASSERT_EQ(g1.num.size(), 2u);
  EXPECT_NEAR(std::abs(g1.num[0]), 170.5, 0.5);
  EXPECT_NEAR(g1.num[1], 0.0, 1e-9);
  EXPECT_NEAR(g1.den[1], 16.06, 0.01);
  EXPECT_NEAR(g1.den[2], -91.04, 0.05);
  EXPECT_NEAR(g1.den[3], -576.8, 0.5);
}

TEST(TransferFunctions, G2MatchesReportEq20) {
  // Report eq. 20: G2 = (-3.03 s^2 + 144.8) / s^2.
  const TransferFunction g2 = g2_phi_per_theta(planar_coefficients(table_iv().robot, table_iv().motors));
  EXPECT_NEAR(g2.num[0], -3.03, 0.015);
  EXPECT_NEAR(g2.num[2], 144.8, 0.2);
}

TEST(TransferFunctions, G1TimesG2IsPhiPerDuty) {
  const Sections cfg;
  const LinearModel lin = linearize_upright(cfg.robot, cfg.motors);
  const TransferFunction g1 = g1_theta_per_duty(lin);
  const TransferFunction g2 = g2_phi_per_theta(planar_coefficients(cfg.robot, cfg.motors));
  const TransferFunction pu = phi_per_duty(lin);
  for (double w : {0.3, 1.0, 7.0, 40.0}) {
    const std::complex<double> s(0.0, w);
    const auto lhs = tf_eval(g1, s) * tf_eval(g2, s);
    const auto rhs = tf_eval(pu, s);
    EXPECT_NEAR(std::abs(lhs - rhs), 0.0, 1e-9 * std::abs(rhs)) << "w=" << w;
  }
}

}  // namespace
}  // namespace bb
