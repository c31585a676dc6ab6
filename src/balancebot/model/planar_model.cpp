#include "balancebot/model/planar_model.hpp"

#include <cmath>

namespace bb {

PlanarCoefficients planar_coefficients(const RobotParams& r, const MotorPair& motors) {
  const double wheel_inertia = motors.left.inertia_kgm2 + motors.right.inertia_kgm2;
  PlanarCoefficients k;
  k.a = wheel_inertia + (r.wheel_mass_kg + r.body_mass_kg) * r.wheel_radius_m * r.wheel_radius_m;
  k.c = r.body_mass_kg * r.wheel_radius_m * r.com_height_m;
  const double kappa = rotor_coupling(r);
  const double rotors = rotor_inertia(r, motors.left) + rotor_inertia(r, motors.right);
  k.e = kappa * rotors;
  k.d = r.body_pitch_inertia_kgm2 + r.body_mass_kg * r.com_height_m * r.com_height_m + kappa * kappa * rotors;
  k.mgl = r.body_mass_kg * r.gravity_mps2 * r.com_height_m;
  for (const MotorParams* m : {&motors.left, &motors.right}) {
    k.torque_gain += m->stall_torque_nm / m->nominal_voltage_v;
    k.damping += m->stall_torque_nm / m->no_load_speed_radps;
  }
  return k;
}

double planar_motor_torque(const PlanarCoefficients& k, double u, double battery_v, double relative_speed_radps) {
  return k.torque_gain * u * battery_v - k.damping * relative_speed_radps;
}

State4 planar_dynamics(const PlanarCoefficients& k, const State4& x, double u, double battery_v) {
  const double th = x[kTheta], thd = x[kThetaDot], phd = x[kPhiDot];
  const double tau = planar_motor_torque(k, u, battery_v, phd - thd);
  const double cth = std::cos(th), sth = std::sin(th);
  // Mass matrix [[a, c cos - e], [c cos - e, d]] acting on [phi_dd, theta_dd].
  const double m11 = k.a, m12 = k.c * cth - k.e, m22 = k.d;
  const double rhs1 = tau + k.c * sth * thd * thd;
  const double rhs2 = -tau + k.mgl * sth;
  const double det = m11 * m22 - m12 * m12;
  const double phi_dd = (m22 * rhs1 - m12 * rhs2) / det;
  const double theta_dd = (-m12 * rhs1 + m11 * rhs2) / det;
  return {thd, theta_dd, phd, phi_dd};
}

double nominal_voltage(const MotorPair& motors) {
  return 0.5 * (motors.left.nominal_voltage_v + motors.right.nominal_voltage_v);
}

PlanarCoefficients upright_coefficients(const PlanarCoefficients& k) {
  PlanarCoefficients o = k;
  o.c = k.c - k.e;
  o.e = 0.0;
  return o;
}

LinearModel linearize_upright(const PlanarCoefficients& k_in, double battery_v) {
  // At theta = 0: [phi_dd; theta_dd] = M0^-1 [tau; -tau + mgl theta],
  // M0^-1 = [[d, -c0], [-c0, a]] / (a d - c0^2) with c0 = c - e,
  // tau = g u - beta (phi_d - theta_d).
  const PlanarCoefficients k = upright_coefficients(k_in);
  const double det = k.a * k.d - k.c * k.c;
  const double g = k.torque_gain * battery_v;
  const double beta = k.damping;
  LinearModel m;
  m.A.setZero();
  m.B.setZero();
  m.A(kTheta, kThetaDot) = 1.0;
  m.A(kThetaDot, kTheta) = k.a * k.mgl / det;
  m.A(kThetaDot, kThetaDot) = -(k.a + k.c) * beta / det;
  m.A(kThetaDot, kPhiDot) = (k.a + k.c) * beta / det;
  m.B(kThetaDot) = -(k.a + k.c) * g / det;
  m.A(kPhi, kPhiDot) = 1.0;
  m.A(kPhiDot, kTheta) = -k.c * k.mgl / det;
  m.A(kPhiDot, kThetaDot) = (k.d + k.c) * beta / det;
  m.A(kPhiDot, kPhiDot) = -(k.d + k.c) * beta / det;
  m.B(kPhiDot) = (k.d + k.c) * g / det;
  return m;
}

LinearModel linearize_upright(const RobotParams& robot, const MotorPair& motors) {
  return linearize_upright(planar_coefficients(robot, motors), nominal_voltage(motors));
}

}  // namespace bb
