#include "balancebot/sim/plant.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

namespace {
constexpr double kCoulombSmoothingRadps = 0.05;

/// Solves the 3x3 system M q = f with M symmetric, M23 = 0 (Cramer's rule).
void solve_mass(double m11, double m12, double m13, double m22, double m33, const double f[3], double q[3]) {
  // M = [[m11, m12, m13], [m12, m22, 0], [m13, 0, m33]]
  const double det = m11 * m22 * m33 - m12 * m12 * m33 - m13 * m13 * m22;
  const double c11 = m22 * m33, c12 = -m12 * m33, c13 = -m13 * m22;
  const double c22 = m11 * m33 - m13 * m13, c23 = m12 * m13, c33 = m11 * m22 - m12 * m12;
  q[0] = (c11 * f[0] + c12 * f[1] + c13 * f[2]) / det;
  q[1] = (c12 * f[0] + c22 * f[1] + c23 * f[2]) / det;
  q[2] = (c13 * f[0] + c23 * f[1] + c33 * f[2]) / det;
}

PlantState axpy(const PlantState& a, double h, const PlantState& d) {
  PlantState o;
  o.x_m = a.x_m + h * d.x_m;
  o.y_m = a.y_m + h * d.y_m;
  o.psi_rad = a.psi_rad + h * d.psi_rad;
  o.theta_rad = a.theta_rad + h * d.theta_rad;
  o.phi_left_rad = a.phi_left_rad + h * d.phi_left_rad;
  o.phi_right_rad = a.phi_right_rad + h * d.phi_right_rad;
  o.theta_dot_radps = a.theta_dot_radps + h * d.theta_dot_radps;
  o.phi_left_dot_radps = a.phi_left_dot_radps + h * d.phi_left_dot_radps;
  o.phi_right_dot_radps = a.phi_right_dot_radps + h * d.phi_right_dot_radps;
  return o;
}
}  // namespace

Plant::Plant(const Config& c) : cfg_(c) {
  const auto& rb = c.robot;
  mb_ = rb.body_mass_kg;
  mw_ = rb.wheel_mass_kg;
  r_ = rb.wheel_radius_m;
  rl_ = c.sim.wheel_radius_left_m > 0.0 ? c.sim.wheel_radius_left_m : r_;
  rr_ = c.sim.wheel_radius_right_m > 0.0 ? c.sim.wheel_radius_right_m : r_;
  b_ = rb.baseline_m;
  L_ = rb.com_height_m;
  g_ = rb.gravity_mps2;
  Ixx_ = c.sim.body_roll_inertia_kgm2;
  Iyy_ = rb.body_pitch_inertia_kgm2;
  Izz_ = rb.body_yaw_inertia_kgm2;
  Jl_ = c.motors.left.inertia_kgm2;
  Jr_ = c.motors.right.inertia_kgm2;
  const MotorParams* m[2] = {&c.motors.left, &c.motors.right};
  for (int i = 0; i < 2; ++i) {
    gain_[i] = m[i]->stall_torque_nm / m[i]->nominal_voltage_v;
    visc_[i] = m[i]->friction_nms_per_rad;
    damp_e_[i] = std::max(0.0, m[i]->stall_torque_nm / m[i]->no_load_speed_radps - visc_[i]);
    kt_[i] = m[i]->torque_constant_nm_per_a;
    pol_[i] = m[i]->motor_polarity;
  }
  coulomb_ = c.sim.drive.coulomb_friction_nm;
  deadband_ = c.sim.drive.deadband_duty;
}

double Plant::motor_torque(int side, double duty, double w, const DriveInput& in, double* current_a) const {
  const auto i = static_cast<std::size_t>(side);
  double tau_e = 0.0;
  double current = 0.0;
  const double k = side == 0 ? in.strength_left : in.strength_right;
  if (in.enabled && k > 0.0) {
    double d = std::clamp(std::isfinite(duty) ? duty : 0.0, -1.0, 1.0);
    if (std::abs(d) < deadband_) d = 0.0;
    const double volts = side == 0 ? in.voltage_left_v : in.voltage_right_v;
    tau_e = k * gain_[i] * pol_[i] * d * volts - k * k * damp_e_[i] * w;
    current = tau_e / (k * kt_[i]);
  }
  if (current_a) *current_a = current;
  double tau = tau_e - visc_[i] * w;
  if (coulomb_ > 0.0) tau -= coulomb_ * std::tanh(w / kCoulombSmoothingRadps);
  return tau;
}

PlantRates Plant::rates(const PlantState& s, const DriveInput& in) const {
  PlantRates o;
  const double th = s.theta_rad, thd = s.theta_dot_radps;
  const double sn = std::sin(th), cs = std::cos(th);
  const double v = 0.5 * (rl_ * s.phi_left_dot_radps + rr_ * s.phi_right_dot_radps);
  const double psid = (rr_ * s.phi_right_dot_radps - rl_ * s.phi_left_dot_radps) / b_;
  o.v_mps = v;
  o.psi_dot_radps = psid;
  o.tau_left_nm = motor_torque(0, in.duty_left, s.phi_left_dot_radps - thd, in, &o.current_left_a);
  o.tau_right_nm = motor_torque(1, in.duty_right, s.phi_right_dot_radps - thd, in, &o.current_right_a);
  const double tau = o.tau_left_nm + o.tau_right_nm;
  // Wheel inertia reflected to the axle per side, g_i = J_i / r_i^2 (equal radii: J / r^2).
  const double gl = Jl_ / (rl_ * rl_), gr = Jr_ / (rr_ * rr_);
  const double lean = Ixx_ - Izz_ + mb_ * L_ * L_;
  const double m11 = mb_ + mw_ + gl + gr;
  const double m12 = (gr - gl) * b_ / 2.0;
  const double m13 = mb_ * L_ * cs;
  const double m22 = (Ixx_ + mb_ * L_ * L_) * sn * sn + Izz_ * cs * cs + mw_ * b_ * b_ / 4.0 + (gl + gr) * b_ * b_ / 4.0;
  const double m33 = Iyy_ + mb_ * L_ * L_;
  const double fl = o.tau_left_nm / rl_, fr = o.tau_right_nm / rr_;  // wheel torques as axle forces
  const double f[3] = {fl + fr + mb_ * L_ * sn * (thd * thd + psid * psid),
                       b_ * (fr - fl) / 2.0 - 2.0 * lean * sn * cs * thd * psid -
                           mb_ * L_ * sn * v * psid,
                       mb_ * g_ * L_ * sn - tau + lean * sn * cs * psid * psid};
  double q[3];
  solve_mass(m11, m12, m13, m22, m33, f, q);
  o.v_dot_mps2 = q[0];
  o.psi_ddot_radps2 = q[1];
  o.theta_ddot_radps2 = q[2];
  return o;
}

PlantState Plant::derivative(const PlantState& s, const DriveInput& in) const {
  const PlantRates k = rates(s, in);
  PlantState d;
  d.x_m = k.v_mps * std::cos(s.psi_rad);
  d.y_m = k.v_mps * std::sin(s.psi_rad);
  d.psi_rad = k.psi_dot_radps;
  d.theta_rad = s.theta_dot_radps;
  d.phi_left_rad = s.phi_left_dot_radps;
  d.phi_right_rad = s.phi_right_dot_radps;
  d.theta_dot_radps = k.theta_ddot_radps2;
  d.phi_left_dot_radps = (k.v_dot_mps2 - 0.5 * b_ * k.psi_ddot_radps2) / rl_;
  d.phi_right_dot_radps = (k.v_dot_mps2 + 0.5 * b_ * k.psi_ddot_radps2) / rr_;
  return d;
}

void Plant::rk4_step(PlantState& s, const DriveInput& in, double h) const {
  const PlantState k1 = derivative(s, in);
  const PlantState k2 = derivative(axpy(s, 0.5 * h, k1), in);
  const PlantState k3 = derivative(axpy(s, 0.5 * h, k2), in);
  const PlantState k4 = derivative(axpy(s, h, k3), in);
  PlantState sum = axpy(axpy(axpy(k1, 2.0, k2), 2.0, k3), 1.0, k4);
  s = axpy(s, h / 6.0, sum);
}

double Plant::energy(const PlantState& s) const {
  const double th = s.theta_rad, thd = s.theta_dot_radps;
  const double sn = std::sin(th), cs = std::cos(th);
  const double v = 0.5 * (rl_ * s.phi_left_dot_radps + rr_ * s.phi_right_dot_radps);
  const double psid = (rr_ * s.phi_right_dot_radps - rl_ * s.phi_left_dot_radps) / b_;
  // Body: translation of the centre of mass and rotation; wheels: translation and spin.
  const double vg2 = v * v + 2.0 * v * L_ * cs * thd + L_ * L_ * thd * thd + L_ * L_ * sn * sn * psid * psid;
  const double body = 0.5 * mb_ * vg2 + 0.5 * (Ixx_ * sn * sn * psid * psid + Iyy_ * thd * thd + Izz_ * cs * cs * psid * psid);
  const double vl = v - 0.5 * b_ * psid, vr = v + 0.5 * b_ * psid;
  const double wheels = 0.25 * mw_ * (vl * vl + vr * vr) +
                        0.5 * (Jl_ * s.phi_left_dot_radps * s.phi_left_dot_radps + Jr_ * s.phi_right_dot_radps * s.phi_right_dot_radps);
  return body + wheels + mb_ * g_ * L_ * cs;
}

void Plant::apply_impulse(PlantState& s, double p, double h) const {
  const double th = s.theta_rad;
  const double sn = std::sin(th), cs = std::cos(th);
  const double gl = Jl_ / (rl_ * rl_), gr = Jr_ / (rr_ * rr_);
  const double m11 = mb_ + mw_ + gl + gr;
  const double m12 = (gr - gl) * b_ / 2.0;
  const double m13 = mb_ * L_ * cs;
  const double m22 = (Ixx_ + mb_ * L_ * L_) * sn * sn + Izz_ * cs * cs + mw_ * b_ * b_ / 4.0 + (gl + gr) * b_ * b_ / 4.0;
  const double m33 = Iyy_ + mb_ * L_ * L_;
  const double f[3] = {p, 0.0, p * h * cs};
  double dq[3];
  solve_mass(m11, m12, m13, m22, m33, f, dq);
  s.theta_dot_radps += dq[2];
  s.phi_left_dot_radps += (dq[0] - 0.5 * b_ * dq[1]) / rl_;
  s.phi_right_dot_radps += (dq[0] + 0.5 * b_ * dq[1]) / rr_;
}

}  // namespace bb
