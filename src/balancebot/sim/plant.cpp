#include "balancebot/sim/plant.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace bb {

namespace {
constexpr double kCoulombSmoothingRadps = 0.05;

/// Solves the 3x3 system M q = f with M symmetric (cofactors, Cramer's rule).
void solve_mass(double m11, double m12, double m13, double m22, double m23, double m33, const double f[3], double q[3]) {
  const double c11 = m22 * m33 - m23 * m23, c12 = m13 * m23 - m12 * m33, c13 = m12 * m23 - m13 * m22;
  const double c22 = m11 * m33 - m13 * m13, c23 = m12 * m13 - m11 * m23, c33 = m11 * m22 - m12 * m12;
  const double inv_det = 1.0 / (m11 * c11 + m12 * c12 + m13 * c13);
  q[0] = (c11 * f[0] + c12 * f[1] + c13 * f[2]) * inv_det;
  q[1] = (c12 * f[0] + c22 * f[1] + c23 * f[2]) * inv_det;
  q[2] = (c13 * f[0] + c23 * f[1] + c33 * f[2]) * inv_det;
}

/// sin and cos of a + d from sin a, cos a and Taylor series of sin d, cos d:
/// to d^5 and d^6 for |d| < 0.002 (truncation below 1e-21), to d^9 and d^8
/// for |d| < 0.2 (below 1e-16); direct otherwise.
void rotate(double sa, double ca, double d, double a_plus_d, double& s_out, double& c_out) {
  const double ad = std::abs(d);
  double sd = 0.0, cd = 0.0;
  const double d2 = d * d;
  if (ad < 0.002) {
    sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0)));
    cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
  } else if (ad < 0.2) {
    sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0) * (1.0 - d2 * (1.0 / 72.0)))));
    cd = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
  } else {
    s_out = std::sin(a_plus_d);
    c_out = std::cos(a_plus_d);
    return;
  }
  s_out = sa * cd + ca * sd;
  c_out = ca * cd - sa * sd;
}

/// The nine rigid-body members of PlantState: what RK4 integrates without backlash.
struct RigidState {
  double x_m = 0.0, y_m = 0.0, psi_rad = 0.0, theta_rad = 0.0, phi_left_rad = 0.0, phi_right_rad = 0.0;
  double theta_dot_radps = 0.0, phi_left_dot_radps = 0.0, phi_right_dot_radps = 0.0;
};

template <class S>
constexpr bool kHasGear = requires(const S& s) { s.gear_left_rad; };
template <class S>
constexpr bool kHasSlip = requires(const S& s) { s.slip_left_mps; };

template <class S>
S axpy(const S& a, double h, const S& d) {
  S o;
  o.x_m = a.x_m + h * d.x_m;
  o.y_m = a.y_m + h * d.y_m;
  o.psi_rad = a.psi_rad + h * d.psi_rad;
  o.theta_rad = a.theta_rad + h * d.theta_rad;
  o.phi_left_rad = a.phi_left_rad + h * d.phi_left_rad;
  o.phi_right_rad = a.phi_right_rad + h * d.phi_right_rad;
  o.theta_dot_radps = a.theta_dot_radps + h * d.theta_dot_radps;
  o.phi_left_dot_radps = a.phi_left_dot_radps + h * d.phi_left_dot_radps;
  o.phi_right_dot_radps = a.phi_right_dot_radps + h * d.phi_right_dot_radps;
  if constexpr (kHasGear<S>) {
    o.gear_left_rad = a.gear_left_rad + h * d.gear_left_rad;
    o.gear_right_rad = a.gear_right_rad + h * d.gear_right_rad;
    o.gear_left_dot_radps = a.gear_left_dot_radps + h * d.gear_left_dot_radps;
    o.gear_right_dot_radps = a.gear_right_dot_radps + h * d.gear_right_dot_radps;
  }
  if constexpr (kHasSlip<S>) {
    o.slip_left_mps = a.slip_left_mps + h * d.slip_left_mps;
    o.slip_right_mps = a.slip_right_mps + h * d.slip_right_mps;
    o.slide_left = a.slide_left;
    o.slide_right = a.slide_right;
  }
  return o;
}
}  // namespace

Plant::Plant(const PlantConfig& c) : cfg_(c) {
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
  kappa_ = rotor_coupling(rb);
  const MotorParams* m[2] = {&c.motors.left, &c.motors.right};
  for (std::size_t i = 0; i < 2; ++i) {
    gain_[i] = m[i]->stall_torque_nm / m[i]->nominal_voltage_v;
    visc_[i] = m[i]->friction_nms_per_rad;
    damp_e_[i] = std::max(0.0, m[i]->stall_torque_nm / m[i]->no_load_speed_radps - visc_[i]);
    kt_[i] = m[i]->torque_constant_nm_per_a;
    pol_[i] = m[i]->motor_polarity;
    jrot_[i] = rotor_inertia(rb, *m[i]);
    jw_[i] = m[i]->inertia_kgm2 - jrot_[i];
    tmax_[i] = c.sim.drive.current_limit_a > 0.0 ? kt_[i] * c.sim.drive.current_limit_a : 0.0;
  }
  coulomb_ = c.sim.drive.coulomb_friction_nm;
  deadband_ = c.sim.drive.deadband_duty;
  // Rigid gearbox: the rotor is part of the rigid system (its kinetic energy
  // 1/2 J_r (phi_dot - kappa theta_dot)^2 adds J_r to the wheel's inertia and
  // the cross and pitch terms below). With play it is a body of its own.
  double jl = jw_[0] + jrot_[0], jr = jw_[1] + jrot_[1];
  double rot_l = jrot_[0], rot_r = jrot_[1];
  if (c.sim.drive.backlash_rad > 0.0 && jrot_[0] > 0.0 && jrot_[1] > 0.0) {
    backlash_half_ = 0.5 * c.sim.drive.backlash_rad;
    const double rate = c.sim.physics_rate_hz;
    // The contact (stiffness J_r (rate / 3)^2) joins the rotor to the wheel
    // side, whose lightest mode rolling is the turn (J_w, the wheel's mass
    // and its share of the yaw inertia, 2 J_zz r^2 / b^2) and sliding the
    // wheel alone (J_w). Each mode's reduced inertia with J_r sets the
    // contact's rate and, at damping ratio 0.7, its damping; the step is cut
    // into sub-steps of h omega <= 1 for the fastest mode in use.
    const double radius[2] = {rl_, rr_};
    for (std::size_t i = 0; i < 2; ++i) {
      jm_[i] = jrot_[i];
      kc_[i] = jm_[i] * (rate / 3.0) * (rate / 3.0);
      const double r2 = radius[i] * radius[i];
      const double rolling = jw_[i] + 0.5 * mw_ * r2 + 2.0 * Izz_ * r2 / (b_ * b_);
      const double reduced_roll = jm_[i] * rolling / (jm_[i] + rolling);
      const double reduced_slide = jm_[i] * jw_[i] / (jm_[i] + jw_[i]);
      cc_[i] = 2.0 * 0.7 * std::sqrt(kc_[i] * reduced_roll);
      cc_slide_[i] = 2.0 * 0.7 * std::sqrt(kc_[i] * reduced_slide);
      roll_contact_omega_ = std::max(roll_contact_omega_, std::sqrt(kc_[i] / reduced_roll));
      slide_contact_omega_ = std::max(slide_contact_omega_, std::sqrt(kc_[i] / reduced_slide));
    }
    jl = jw_[0];
    jr = jw_[1];
    rot_l = rot_r = 0.0;
  }
  Jl_ = jl;
  Jr_ = jr;
  rot_ = {rot_l, rot_r};
  mu_ = c.sim.ground.friction_coefficient;
  // Wheel inertia reflected to the axle per side, g_i = J_i / r_i^2 (equal radii: J / r^2).
  const double gl = Jl_ / (rl_ * rl_), gr = Jr_ / (rr_ * rr_);
  inv_b_ = 1.0 / b_;
  inv_rl_ = 1.0 / rl_;
  inv_rr_ = 1.0 / rr_;
  mbL_ = mb_ * L_;
  mbgL_ = mb_ * g_ * L_;
  lean_ = Ixx_ - Izz_ + mb_ * L_ * L_;
  m11_ = mb_ + mw_ + gl + gr;
  m12_ = (gr - gl) * b_ / 2.0;
  m13_rotor_ = -kappa_ * (rot_l * inv_rl_ + rot_r * inv_rr_);
  m23_ = -kappa_ * 0.5 * b_ * (rot_r * inv_rr_ - rot_l * inv_rl_);
  m33_ = Iyy_ + mb_ * L_ * L_ + kappa_ * kappa_ * (rot_l + rot_r);
  m22_lean_ = Ixx_ + mb_ * L_ * L_;
  m22_const_ = mw_ * b_ * b_ / 4.0 + (gl + gr) * b_ * b_ / 4.0;
}

double Plant::electrical(std::size_t i, double tau0, double damp_e, double w) const {
  const double e = tau0 - damp_e * w;
  return tmax_[i] > 0.0 ? std::clamp(e, -tmax_[i], tmax_[i]) : e;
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
    tau_e = electrical(i, k * gain_[i] * pol_[i] * d * volts, k * damp_e_[i], w);
    current = tau_e / kt_[i];
  }
  if (current_a) *current_a = current;
  double tau = tau_e - visc_[i] * w;
  if (coulomb_ > 0.0) tau -= coulomb_ * std::tanh(w / kCoulombSmoothingRadps);
  return tau;
}

PlantRates Plant::rates(const PlantState& s, const DriveInput& in) const {
  return rates(s, in, Trig{std::sin(s.theta_rad), std::cos(s.theta_rad), std::sin(s.psi_rad), std::cos(s.psi_rad)});
}

Plant::Drive Plant::prepare(const DriveInput& in) const {
  Drive d;
  const double k[2] = {in.strength_left, in.strength_right};
  const double duty[2] = {in.duty_left, in.duty_right};
  const double volts[2] = {in.voltage_left_v, in.voltage_right_v};
  for (std::size_t i = 0; i < 2; ++i) {
    d.tau0[i] = 0.0;
    d.damp_e[i] = 0.0;
    if (in.enabled && k[i] > 0.0) {
      double u = std::clamp(std::isfinite(duty[i]) ? duty[i] : 0.0, -1.0, 1.0);
      if (std::abs(u) < deadband_) u = 0.0;
      d.tau0[i] = k[i] * gain_[i] * pol_[i] * u * volts[i];
      d.damp_e[i] = k[i] * damp_e_[i];
    }
    d.damp[i] = d.damp_e[i] + visc_[i];
  }
  return d;
}

PlantRates Plant::rates(const PlantState& s, const DriveInput& in, const Trig& t) const {
  const Drive d = prepare(in);
  PlantRates o = rates(s, d, t);
  const double w[2] = {s.phi_left_dot_radps + s.gear_left_dot_radps - s.theta_dot_radps,
                       s.phi_right_dot_radps + s.gear_right_dot_radps - s.theta_dot_radps};
  o.current_left_a = electrical(0, d.tau0[0], d.damp_e[0], w[0]) / kt_[0];
  o.current_right_a = electrical(1, d.tau0[1], d.damp_e[1], w[1]) / kt_[1];
  return o;
}

PlantRates Plant::rates(const PlantState& s, const Drive& d, const Trig& t) const { return rates_t(s, d, t); }

template <class S>
PlantRates Plant::rates_t(const S& s, const Drive& d, const Trig& t) const {
  PlantRates o;
  const double thd = s.theta_dot_radps;
  const double sn = t.s_th, cs = t.c_th;
  double vl = rl_ * s.phi_left_dot_radps, vr = rr_ * s.phi_right_dot_radps;  // wheel centres' ground speeds
  bool sliding = false;
  if constexpr (kHasSlip<S>) {
    vl += s.slip_left_mps;
    vr += s.slip_right_mps;
    sliding = s.slide_left != 0 || s.slide_right != 0;
  }
  const double v = 0.5 * (vl + vr);
  const double psid = (vr - vl) * inv_b_;
  o.v_mps = v;
  o.psi_dot_radps = psid;
  const bool play = kHasGear<S> && backlash_half_ > 0.0;
  // Motor side speed relative to the body (the wheel's without backlash).
  double wl = s.phi_left_dot_radps - thd, wr = s.phi_right_dot_radps - thd;
  if constexpr (kHasGear<S>) {
    wl += s.gear_left_dot_radps;
    wr += s.gear_right_dot_radps;
  }
  double ml = 0.0, mr = 0.0;  // motor torques
  if (tmax_[0] > 0.0 || tmax_[1] > 0.0) {
    ml = electrical(0, d.tau0[0], d.damp_e[0], wl) - visc_[0] * wl;
    mr = electrical(1, d.tau0[1], d.damp_e[1], wr) - visc_[1] * wr;
  } else {
    ml = d.tau0[0] - d.damp[0] * wl;
    mr = d.tau0[1] - d.damp[1] * wr;
  }
  if (coulomb_ > 0.0) {
    ml -= coulomb_ * std::tanh(wl / kCoulombSmoothingRadps);
    mr -= coulomb_ * std::tanh(wr / kCoulombSmoothingRadps);
  }
  double tl = ml, tr = mr;  // torques on the wheels
  if constexpr (kHasGear<S>) {
    if (play) {
      bool slide_l = false, slide_r = false;
      if constexpr (kHasSlip<S>) {
        slide_l = s.slide_left != 0;
        slide_r = s.slide_right != 0;
      }
      tl = gear_torque(s.gear_left_rad, s.gear_left_dot_radps, 0, slide_l);
      tr = gear_torque(s.gear_right_rad, s.gear_right_dot_radps, 1, slide_r);
    }
  }
  o.tau_left_nm = tl;
  o.tau_right_nm = tr;
  // Reaction on the body: the motors' torques; with play, the rotor's share
  // kappa of them reaches the body through the gear contact instead.
  const double tau_body = play ? -(1.0 - kappa_) * (ml + mr) - kappa_ * (tl + tr) : -(ml + mr);
  // Mass matrix (see the header): constants precomputed in the constructor.
  const double m13 = mbL_ * cs + m13_rotor_;
  const double m22 = m22_lean_ * sn * sn + Izz_ * cs * cs + m22_const_;
  const double sc = sn * cs;
  const double fl = tl * inv_rl_, fr = tr * inv_rr_;  // wheel torques as axle forces
  const double f0 = fl + fr + mbL_ * sn * (thd * thd + psid * psid);
  const double f1 = 0.5 * b_ * (fr - fl) - 2.0 * lean_ * sc * thd * psid - mbL_ * sn * v * psid;
  const double f2 = mbgL_ * sn + tau_body + lean_ * sc * psid * psid;
  if (sliding) {
    if constexpr (kHasSlip<S>) {
      const double f[3] = {f0 - fl - fr, f1 - 0.5 * b_ * (fr - fl), f2};
      slide_rates(s.slide_left, s.slide_right, tl, tr, f, sn, cs, thd, o);
    }
  } else {
    // Cramer's rule for M = [[m11, m12, m13], [m12, m22, m23], [m13, m23, m33]].
    const double m11 = m11_, m12 = m12_, m23 = m23_, m33 = m33_;
    const double c11 = m22 * m33 - m23 * m23, c12 = m13 * m23 - m12 * m33, c13 = m12 * m23 - m13 * m22;
    const double c22 = m11 * m33 - m13 * m13, c23 = m12 * m13 - m11 * m23, c33 = m11 * m22 - m12 * m12;
    const double inv_det = 1.0 / (m11 * c11 + m12 * c12 + m13 * c13);
    o.v_dot_mps2 = (c11 * f0 + c12 * f1 + c13 * f2) * inv_det;
    o.psi_ddot_radps2 = (c12 * f0 + c22 * f1 + c23 * f2) * inv_det;
    o.theta_ddot_radps2 = (c13 * f0 + c23 * f1 + c33 * f2) * inv_det;
    o.phi_left_ddot_radps2 = (o.v_dot_mps2 - 0.5 * b_ * o.psi_ddot_radps2) * inv_rl_;
    o.phi_right_ddot_radps2 = (o.v_dot_mps2 + 0.5 * b_ * o.psi_ddot_radps2) * inv_rr_;
    if (mu_ > 0.0) {  // what rolling needs of the floor (docs/model.md)
      o.traction_left_n = (tl - Jl_ * o.phi_left_ddot_radps2 + kappa_ * rot_[0] * o.theta_ddot_radps2) * inv_rl_;
      o.traction_right_n = (tr - Jr_ * o.phi_right_ddot_radps2 + kappa_ * rot_[1] * o.theta_ddot_radps2) * inv_rr_;
      o.normal_n = (mb_ + mw_) * g_ - mbL_ * (o.theta_ddot_radps2 * sn + thd * thd * cs);
    }
  }
  if (play) {
    const double pl = o.phi_left_ddot_radps2, pr = o.phi_right_ddot_radps2;
    // J_r (alpha_dd - kappa theta_dd) = tau_m - tau_g, alpha = phi + delta.
    o.gear_left_ddot_radps2 = (ml - tl) / jm_[0] + kappa_ * o.theta_ddot_radps2 - pl;
    o.gear_right_ddot_radps2 = (mr - tr) / jm_[1] + kappa_ * o.theta_ddot_radps2 - pr;
  }
  return o;
}

void Plant::slide_rates(int slide_l, int slide_r, double tl, double tr, const double f[3], double sn, double cs, double thd,
                        PlantRates& o) const {
  // Unknowns [v_dot, psi_dd, theta_dd, phi_L_dd, phi_R_dd, F_L, F_R]: the five
  // speeds' equations with the floor forces F_i, and one row per wheel.
  Eigen::Matrix<double, 7, 7> a = Eigen::Matrix<double, 7, 7>::Zero();
  Eigen::Matrix<double, 7, 1> rhs;
  const double m13 = mbL_ * cs, hb = 0.5 * b_;
  a(0, 0) = mb_ + mw_;
  a(0, 2) = m13;
  a(0, 5) = -1.0;
  a(0, 6) = -1.0;
  rhs(0) = f[0];
  a(1, 1) = m22_lean_ * sn * sn + Izz_ * cs * cs + mw_ * b_ * b_ / 4.0;
  a(1, 5) = hb;
  a(1, 6) = -hb;
  rhs(1) = f[1];
  a(2, 0) = m13;
  a(2, 2) = m33_;
  a(2, 3) = a(3, 2) = -kappa_ * rot_[0];
  a(2, 4) = a(4, 2) = -kappa_ * rot_[1];
  rhs(2) = f[2];
  a(3, 3) = Jl_;
  a(3, 5) = rl_;
  rhs(3) = tl;
  a(4, 4) = Jr_;
  a(4, 6) = rr_;
  rhs(4) = tr;
  const double n0 = (mb_ + mw_) * g_ - mbL_ * thd * thd * cs;  // N = n0 - m_b L s theta_dd
  const int slide[2] = {slide_l, slide_r};
  const double side[2] = {-hb, hb}, radius[2] = {rl_, rr_};
  // A sliding wheel's row: F_i = -mu sign(sigma_i) N / 2, or with `lifted`
  // F_i = 0. The model has no flight phase: when the body's turn would lift
  // the wheels (N < 0, e.g. theta_dot^2 L > g after a hard push) Coulomb's law
  // with that N would push along the slip and blow the state up; there the
  // floor gives no grip instead (docs/model.md).
  const auto sliding_rows = [&](bool lifted) {
    for (int i = 0; i < 2; ++i) {
      const int row = 5 + i;
      if (slide[i] == 0) {  // rolling: v_dot -+ b/2 psi_dd = r_i phi_i_dd
        a(row, 0) = 1.0;
        a(row, 1) = side[i];
        a(row, 3 + i) = -radius[i];
        rhs(row) = 0.0;
      } else {
        const double k = lifted ? 0.0 : 0.5 * mu_ * slide[i];
        a(row, 5 + i) = 1.0;
        a(row, 2) = -k * mbL_ * sn;
        rhs(row) = -k * n0;
      }
    }
  };
  sliding_rows(false);
  Eigen::Matrix<double, 7, 1> q = a.partialPivLu().solve(rhs);
  if (n0 - mbL_ * sn * q(2) < 0.0) {
    sliding_rows(true);
    q = a.partialPivLu().solve(rhs);
  }
  o.v_dot_mps2 = q(0);
  o.psi_ddot_radps2 = q(1);
  o.theta_ddot_radps2 = q(2);
  o.phi_left_ddot_radps2 = q(3);
  o.phi_right_ddot_radps2 = q(4);
  o.traction_left_n = q(5);
  o.traction_right_n = q(6);
  o.normal_n = n0 - mbL_ * sn * q(2);
}

double Plant::gear_torque(double delta, double delta_dot, std::size_t side, bool sliding) const {
  double pen = 0.0;
  if (delta > backlash_half_) {
    pen = delta - backlash_half_;
  } else if (delta < -backlash_half_) {
    pen = delta + backlash_half_;
  } else {
    return 0.0;
  }
  const double t = kc_[side] * pen + (sliding ? cc_slide_[side] : cc_[side]) * delta_dot;
  return (t > 0.0) == (pen > 0.0) ? t : 0.0;  // contact pushes, never pulls
}

PlantState Plant::derivative(const PlantState& s, const DriveInput& in) const {
  return derivative(s, in, Trig{std::sin(s.theta_rad), std::cos(s.theta_rad), std::sin(s.psi_rad), std::cos(s.psi_rad)});
}

PlantState Plant::derivative(const PlantState& s, const DriveInput& in, const Trig& t) const {
  return derivative(s, prepare(in), t);
}

PlantState Plant::derivative(const PlantState& s, const Drive& dr, const Trig& t) const { return derivative_t(s, dr, t); }

template <class S>
S Plant::derivative_t(const S& s, const Drive& dr, const Trig& t) const {
  return derivative_of(s, rates_t(s, dr, t), t);
}

template <class S>
S Plant::derivative_of(const S& s, const PlantRates& k, const Trig& t) const {
  S d;
  d.x_m = k.v_mps * t.c_psi;
  d.y_m = k.v_mps * t.s_psi;
  d.psi_rad = k.psi_dot_radps;
  d.theta_rad = s.theta_dot_radps;
  d.phi_left_rad = s.phi_left_dot_radps;
  d.phi_right_rad = s.phi_right_dot_radps;
  d.theta_dot_radps = k.theta_ddot_radps2;
  d.phi_left_dot_radps = k.phi_left_ddot_radps2;
  d.phi_right_dot_radps = k.phi_right_ddot_radps2;
  if constexpr (kHasGear<S>) {
    d.gear_left_rad = s.gear_left_dot_radps;
    d.gear_right_rad = s.gear_right_dot_radps;
    d.gear_left_dot_radps = k.gear_left_ddot_radps2;
    d.gear_right_dot_radps = k.gear_right_ddot_radps2;
  }
  if constexpr (kHasSlip<S>) {
    // sigma_i = v_i - r_i phi_i_dot; 0 for a rolling wheel (to rounding).
    d.slip_left_mps = s.slide_left != 0 ? k.v_dot_mps2 - 0.5 * b_ * k.psi_ddot_radps2 - rl_ * k.phi_left_ddot_radps2 : 0.0;
    d.slip_right_mps = s.slide_right != 0 ? k.v_dot_mps2 + 0.5 * b_ * k.psi_ddot_radps2 - rr_ * k.phi_right_ddot_radps2 : 0.0;
    d.slide_left = s.slide_left;
    d.slide_right = s.slide_right;
  }
  return d;
}

void Plant::rk4_step(PlantState& s, const DriveInput& in, double h) const { rk4_step(s, prepare(in), h); }

Plant::Trig Plant::trig_of(const PlantState& s) {
  return Trig{std::sin(s.theta_rad), std::cos(s.theta_rad), std::sin(s.psi_rad), std::cos(s.psi_rad)};
}

void Plant::rk4_step(PlantState& s, const Drive& dr, double h) const {
  Trig t = trig_of(s);
  rk4_step(s, dr, h, t);
}

bool Plant::update_contact(PlantState& s, const Drive& dr, const Trig& t, PlantRates& rates) const {
  double* slip[2] = {&s.slip_left_mps, &s.slip_right_mps};
  int* slide[2] = {&s.slide_left, &s.slide_right};
  for (std::size_t i = 0; i < 2; ++i) {
    if (*slide[i] != 0 && *slip[i] * *slide[i] <= 0.0) {  // the slip came back through 0: rolling again
      *slide[i] = 0;
      *slip[i] = 0.0;
    }
  }
  if (s.slide_left != 0 && s.slide_right != 0) return false;
  rates = rates_t(s, dr, t);  // one wheel sliding: the other's need from the sliding system
  const double grip = 0.5 * mu_ * std::max(0.0, rates.normal_n);
  const double f[2] = {rates.traction_left_n, rates.traction_right_n};
  bool changed = false;
  for (std::size_t i = 0; i < 2; ++i) {
    if (*slide[i] == 0 && std::abs(f[i]) > grip) {
      *slide[i] = f[i] > 0.0 ? -1 : 1;
      changed = true;
    }
  }
  return !changed;
}

void Plant::rk4_step(PlantState& s, const Drive& dr, double h, Trig& trig) const {
  if (mu_ > 0.0 && backlash_half_ > 0.0) {
    // With play, a wheel off the gear contact is a light body of its own (J_w):
    // a contact closing on it asks the floor for a short, large force, and a
    // sliding wheel rings on the contact's stiffness. Sub-steps short enough
    // for it (h omega <= 1), the contact decided at each.
    const int n = std::max(1, static_cast<int>(std::ceil(h * slide_contact_omega_)));
    for (int i = 0; i < n; ++i) {
      PlantRates r1;
      const bool fresh = update_contact(s, dr, trig, r1);
      rk4_impl(s, dr, h / n, trig, fresh ? &r1 : nullptr);
    }
    return;
  }
  if (backlash_half_ > 0.0) {
    const int n = std::max(1, static_cast<int>(std::ceil(h * roll_contact_omega_)));
    for (int i = 0; i < n; ++i) rk4_impl(s, dr, h / n, trig);
    return;
  }
  // The contact check's rates are the step's first stage when it changed
  // nothing (rolling, no play: the rigid state's rates are the same numbers).
  PlantRates r1;
  const bool fresh = mu_ > 0.0 && update_contact(s, dr, trig, r1);
  if (s.slide_left != 0 || s.slide_right != 0) {
    rk4_impl(s, dr, h, trig, fresh ? &r1 : nullptr);
    return;
  }
  RigidState q{s.x_m, s.y_m, s.psi_rad, s.theta_rad, s.phi_left_rad, s.phi_right_rad,
               s.theta_dot_radps, s.phi_left_dot_radps, s.phi_right_dot_radps};
  rk4_impl(q, dr, h, trig, fresh ? &r1 : nullptr);
  s.x_m = q.x_m;
  s.y_m = q.y_m;
  s.psi_rad = q.psi_rad;
  s.theta_rad = q.theta_rad;
  s.phi_left_rad = q.phi_left_rad;
  s.phi_right_rad = q.phi_right_rad;
  s.theta_dot_radps = q.theta_dot_radps;
  s.phi_left_dot_radps = q.phi_left_dot_radps;
  s.phi_right_dot_radps = q.phi_right_dot_radps;
}

template <class S>
void Plant::rk4_impl(S& s, const Drive& dr, double h, Trig& trig, const PlantRates* first) const {
  const Trig t0 = trig;
  auto at = [&](const S& x) {
    Trig t;
    rotate(t0.s_th, t0.c_th, x.theta_rad - s.theta_rad, x.theta_rad, t.s_th, t.c_th);
    rotate(t0.s_psi, t0.c_psi, x.psi_rad - s.psi_rad, x.psi_rad, t.s_psi, t.c_psi);
    return t;
  };
  const S k1 = first ? derivative_of(s, *first, t0) : derivative_t(s, dr, t0);
  const S s2 = axpy(s, 0.5 * h, k1);
  const S k2 = derivative_t(s2, dr, at(s2));
  const S s3 = axpy(s, 0.5 * h, k2);
  const S k3 = derivative_t(s3, dr, at(s3));
  const S s4 = axpy(s, h, k3);
  const S k4 = derivative_t(s4, dr, at(s4));
  S sum = axpy(axpy(axpy(k1, 2.0, k2), 2.0, k3), 1.0, k4);
  const S start = s;
  s = axpy(s, h * (1.0 / 6.0), sum);
  const S& end = s;
  rotate(t0.s_th, t0.c_th, end.theta_rad - start.theta_rad, end.theta_rad, trig.s_th, trig.c_th);
  rotate(t0.s_psi, t0.c_psi, end.psi_rad - start.psi_rad, end.psi_rad, trig.s_psi, trig.c_psi);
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
  const double wheels = 0.25 * mw_ * (vl * vl + vr * vr) + 0.5 * (jw_[0] * s.phi_left_dot_radps * s.phi_left_dot_radps +
                                                                  jw_[1] * s.phi_right_dot_radps * s.phi_right_dot_radps);
  // Rotors: 1/2 J_r (alpha_dot - kappa theta_dot)^2, alpha the motor side (the wheel without play).
  const double al = s.phi_left_dot_radps + s.gear_left_dot_radps - kappa_ * thd;
  const double ar = s.phi_right_dot_radps + s.gear_right_dot_radps - kappa_ * thd;
  double gears = 0.5 * (jrot_[0] * al * al + jrot_[1] * ar * ar);
  if (backlash_half_ > 0.0) {
    const double d[2] = {s.gear_left_rad, s.gear_right_rad};
    for (std::size_t i = 0; i < 2; ++i) {
      const double pen = std::max(0.0, std::abs(d[i]) - backlash_half_);
      gears += 0.5 * kc_[i] * pen * pen;
    }
  }
  return body + wheels + gears + mb_ * g_ * L_ * cs;
}

void Plant::apply_impulse(PlantState& s, double p, double h) const {
  const double th = s.theta_rad;
  const double sn = std::sin(th), cs = std::cos(th);
  // The rates' mass matrix: with play the rotors are bodies of their own, on
  // which the push acts only through the pitch: J_r (d alpha_dot - kappa d theta_dot) = 0.
  const double m13 = mb_ * L_ * cs + m13_rotor_;
  const double m22 = m22_lean_ * sn * sn + Izz_ * cs * cs + m22_const_;
  const double f[3] = {p, 0.0, p * h * cs};
  double dq[3];
  solve_mass(m11_, m12_, m13, m22, m23_, m33_, f, dq);
  s.theta_dot_radps += dq[2];
  const double dl = (dq[0] - 0.5 * b_ * dq[1]) / rl_, dr = (dq[0] + 0.5 * b_ * dq[1]) / rr_;
  s.phi_left_dot_radps += dl;
  s.phi_right_dot_radps += dr;
  if (backlash_half_ > 0.0) {
    s.gear_left_dot_radps += kappa_ * dq[2] - dl;
    s.gear_right_dot_radps += kappa_ * dq[2] - dr;
  }
}

}  // namespace bb
