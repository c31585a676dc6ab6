#include "balancebot/control/fault_detect.hpp"

#include "balancebot/control/safety_params.hpp"
#include "balancebot/hal/backend.hpp"
#include "balancebot/model/robot_params.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bb {

FaultDetectConstants make_fault_detect_constants(const SafetyParams& p, const RobotParams& robot, const MotorPair& motors,
                                                 double dt) {
  FaultDetectConstants c;
  c.dt_s = dt;
  c.wheel_radius_m = robot.wheel_radius_m;
  c.baseline_m = robot.baseline_m;
  const double cpr = robot.encoder_counts_per_rev;
  c.rad_per_count = {2.0 * std::numbers::pi * motors.left.encoder_polarity / cpr,
                     2.0 * std::numbers::pi * motors.right.encoder_polarity / cpr};
  c.count_rad = 2.0 * std::numbers::pi / cpr;
  // A jump of N counts of one wheel turns the encoders' yaw by r N count / b.
  c.enc_jump_yaw_rad = p.encoder_jump_counts * c.count_rad * robot.wheel_radius_m / robot.baseline_m;
  c.enc_speed_margin = p.encoder_speed_margin;
  c.no_load_radps = {motors.left.no_load_speed_radps, motors.right.no_load_speed_radps};
  c.nominal_v = {motors.left.nominal_voltage_v, motors.right.nominal_voltage_v};
  c.enc_stuck_yaw_rad = p.encoder_stuck_yaw_rad;
  c.enc_stuck_keep = std::exp(-dt / p.encoder_stuck_leak_s);

  const double r = robot.wheel_radius_m, b = robot.baseline_m;
  const double gl = motors.left.inertia_kgm2 / (r * r), gr = motors.right.inertia_kgm2 / (r * r);
  c.m11 = robot.body_mass_kg + robot.wheel_mass_kg + gl + gr;
  c.m12 = (gr - gl) * b / 2.0;
  c.mbl = robot.body_mass_kg * robot.com_height_m;
  c.mbl2 = c.mbl * robot.com_height_m;
  c.jzz = robot.body_yaw_inertia_kgm2;
  c.m22_const = robot.wheel_mass_kg * b * b / 4.0 + (gl + gr) * b * b / 4.0;
  // The rotors turn with the motors relative to the body (docs/model.md):
  // M13 = m_b L cos(theta) - kappa J_rot / r, M23 = -kappa dJ_rot b / (2 r).
  const double kappa = rotor_coupling(robot);
  const double jl = rotor_inertia(robot, motors.left), jr = rotor_inertia(robot, motors.right);
  c.m13_rotor = -kappa * (jl + jr) / r;
  c.m23 = -kappa * (jr - jl) * b / (2.0 * r);
  const MotorParams* m[2] = {&motors.left, &motors.right};
  for (std::size_t i = 0; i < 2; ++i) {
    c.gain[i] = m[i]->stall_torque_nm / m[i]->nominal_voltage_v;
    c.visc[i] = m[i]->friction_nms_per_rad;
    c.damp_e[i] = std::max(0.0, m[i]->stall_torque_nm / m[i]->no_load_speed_radps - c.visc[i]);
  }
  c.observer_gain = p.motor_observer_gain;
  c.forget = std::exp(-dt / p.motor_window_s);
  c.min_information = p.motor_min_information;
  c.weak_strength = p.motor_weak_strength;
  c.dead_strength = p.motor_dead_strength;
  c.motor_persist_ticks = seconds_to_ticks(p.motor_persist_s, dt, "safety.motor_persist_s");
  c.battery_keep = std::exp(-dt / p.battery_filter_s);
  return c;
}

void fault_detect_reset(FaultDetectState& s) noexcept {
  const double v = s.battery_v;
  const bool vi = s.battery_init;
  s = FaultDetectState{};
  s.battery_v = v;
  s.battery_init = vi;
}

namespace {

void motor_observer(const FaultDetectConstants& c, FaultDetectState& s, const FaultDetectInputs& in,
                    const std::array<double, 2>& delta, double gy, double gz) noexcept {
  const SensorSample& x = *in.sample;
  const double dt = c.dt_s, r = c.wheel_radius_m, b = c.baseline_m;
  const double sn = std::sin(in.theta_rad), cs = std::cos(in.theta_rad);
  const double thd = 0.5 * (gy + s.gyro_prev[1]);
  const double psid = 0.5 * (gz + s.gyro_prev[2]) / cs;
  const double v = r * (0.5 * (delta[0] + delta[1]) / dt + thd);
  const double m22 = c.jzz * cs * cs + c.mbl2 * sn * sn + c.m22_const;
  const std::array<double, 2> p{c.m11 * v + c.m12 * psid + (c.mbl * cs + c.m13_rotor) * thd,
                                (2.0 / b) * (c.m12 * v + m22 * psid + c.m23 * thd)};
  std::array<double, 2> e{}, tau{};
  for (std::size_t i = 0; i < 2; ++i) {
    const double w = delta[i] / dt;
    e[i] = in.motors_were_enabled ? c.gain[i] * in.duty_forward[i] * x.battery_v - c.damp_e[i] * w : 0.0;
    tau[i] = e[i] - c.visc[i] * w;
  }
  const std::array<double, 2> force{(tau[0] + tau[1]) / r + c.mbl * sn * psid * psid,
                                    (tau[1] - tau[0]) / r - (2.0 / b) * c.mbl * sn * v * psid};
  const std::array<std::array<double, 2>, 2> phi{{{e[0] / r, e[1] / r}, {-e[0] / r, e[1] / r}}};
  if (!s.obs_init) {
    s.p0 = p;
    s.integral = {0.0, 0.0};
    s.rho = {0.0, 0.0};
    s.force_prev = force;
    s.phi_prev = phi;
    s.phi_f = {};
    s.obs_init = true;
    return;
  }
  const double k = c.observer_gain;
  for (std::size_t j = 0; j < 2; ++j) {
    s.integral[j] += dt * (0.5 * (force[j] + s.force_prev[j]) + s.rho[j]);
    s.rho[j] = k * (p[j] - s.p0[j] - s.integral[j]);
    for (std::size_t i = 0; i < 2; ++i) s.phi_f[j][i] += k * dt * (0.5 * (phi[j][i] + s.phi_prev[j][i]) - s.phi_f[j][i]);
  }
  s.force_prev = force;
  s.phi_prev = phi;
  const double wy = c.yaw_weight;
  const double lam = c.forget;
  s.a_ll = lam * s.a_ll + s.phi_f[0][0] * s.phi_f[0][0] + wy * s.phi_f[1][0] * s.phi_f[1][0];
  s.a_rr = lam * s.a_rr + s.phi_f[0][1] * s.phi_f[0][1] + wy * s.phi_f[1][1] * s.phi_f[1][1];
  s.c_l = lam * s.c_l + s.phi_f[0][0] * s.rho[0] + wy * s.phi_f[1][0] * s.rho[1];
  s.c_r = lam * s.c_r + s.phi_f[0][1] * s.rho[0] + wy * s.phi_f[1][1] * s.rho[1];
  // One motor at fault: the hypothesis that explains more of the residual.
  const bool ok_l = s.a_ll >= c.min_information, ok_r = s.a_rr >= c.min_information;
  const double kl = ok_l ? 1.0 + s.c_l / s.a_ll : 1.0;
  const double kr = ok_r ? 1.0 + s.c_r / s.a_rr : 1.0;
  const double gain_l = ok_l ? s.c_l * s.c_l / s.a_ll : 0.0;
  const double gain_r = ok_r ? s.c_r * s.c_r / s.a_rr : 0.0;
  std::size_t h = 2;
  if (ok_l || ok_r) h = gain_l >= gain_r ? 0 : 1;
  s.strength = {1.0, 1.0};
  for (std::size_t i = 0; i < 2; ++i) {
    const bool suspect = i == h && (i == 0 ? kl : kr) < c.weak_strength;
    const double ki = i == 0 ? kl : kr;
    if (i == h) s.strength[i] = ki;
    s.weak_ticks[i] = suspect ? s.weak_ticks[i] + 1 : 0;
    s.dead_ticks[i] = suspect && ki < c.dead_strength ? s.dead_ticks[i] + 1 : 0;
    if (s.weak_ticks[i] >= c.motor_persist_ticks) s.motor_weak[i] = true;
    if (s.dead_ticks[i] >= c.motor_persist_ticks) s.motor_dead[i] = true;
  }
}

}  // namespace

void fault_detect_update(const FaultDetectConstants& c, FaultDetectState& s, const FaultDetectInputs& in) noexcept {
  const SensorSample& x = *in.sample;
  if (std::isfinite(x.battery_v)) {
    if (!s.battery_init) {
      s.battery_v = x.battery_v;
      s.battery_init = true;
    } else {
      s.battery_v = c.battery_keep * s.battery_v + (1.0 - c.battery_keep) * x.battery_v;
    }
  }
  if (!in.active) {
    s.have_prev = false;
    s.obs_init = false;
    return;
  }
  const double gy = x.gyro_radps[1] - in.gyro_bias[1];
  const double gz = x.gyro_radps[2] - in.gyro_bias[2];
  const std::array<std::int64_t, 2> cnt{x.enc_left, x.enc_right};
  // An encoder that could not be read is lost: its count (the last good one)
  // is stuck by construction. Latched before the checks below, so the yaw
  // disagreement it causes is not blamed on the other wheel.
  for (std::size_t i = 0; i < 2; ++i)
    if (!x.enc_valid[i]) s.enc_stuck[i] = true;
  if (!s.have_prev) {
    s.enc_prev = cnt;
    s.delta_prev = {0.0, 0.0};
    s.stuck_sum = {0.0, 0.0};
    s.gyro_prev = {x.gyro_radps[0] - in.gyro_bias[0], gy, gz};
    s.have_prev = true;
    return;
  }
  std::array<double, 2> delta{};
  for (std::size_t i = 0; i < 2; ++i) {
    // Count differences in floating point: a corrupt count cannot overflow them.
    delta[i] = c.rad_per_count[i] * (static_cast<double>(cnt[i]) - static_cast<double>(s.enc_prev[i]));
  }
  const double cs = std::cos(in.theta_rad);
  const double yaw_gyro = c.dt_s * 0.5 * (gz + s.gyro_prev[2]) / cs;
  const double yaw_enc = c.wheel_radius_m * (delta[1] - delta[0]) / c.baseline_m;
  const double d = yaw_enc - yaw_gyro;

  // With one encoder already at fault the yaw disagreement is its doing: only
  // the speed bound still judges the other.
  bool one_bad = s.enc_jump[0] || s.enc_jump[1] || s.enc_stuck[0] || s.enc_stuck[1];
  // Jumps: yaw disagreement in one tick, or faster than the motor can turn. The
  // wheel whose count change departs more from its last one is at fault; a
  // count that stopped dead is stuck rather than jumping.
  if (!one_bad && std::abs(d) > c.enc_jump_yaw_rad) {
    const double dl = std::abs(delta[0] - s.delta_prev[0]), dr = std::abs(delta[1] - s.delta_prev[1]);
    const std::size_t w = dl >= dr ? 0 : 1;
    if (cnt[w] == s.enc_prev[w]) {
      s.enc_stuck[w] = true;
    } else {
      s.enc_jump[w] = true;
    }
  }
  const double thd = std::abs(0.5 * (gy + s.gyro_prev[1]));
  for (std::size_t i = 0; i < 2; ++i) {
    const double volts = std::max(std::isfinite(x.battery_v) ? x.battery_v : 0.0, c.nominal_v[i]);
    const double bound = c.enc_speed_margin * c.no_load_radps[i] * volts / c.nominal_v[i] + thd;
    if (std::abs(delta[i]) > bound * c.dt_s) s.enc_jump[i] = true;
  }
  one_bad = s.enc_jump[0] || s.enc_jump[1] || s.enc_stuck[0] || s.enc_stuck[1];
  // Stuck: a still count while the gyro and the other wheel say it turned.
  for (std::size_t i = 0; i < 2; ++i) {
    if (cnt[i] == s.enc_prev[i]) {
      s.stuck_sum[i] = c.enc_stuck_keep * s.stuck_sum[i] + d;
      if (!one_bad && std::abs(s.stuck_sum[i]) > c.enc_stuck_yaw_rad && !s.enc_jump[i]) s.enc_stuck[i] = true;
    } else {
      s.stuck_sum[i] = 0.0;
    }
  }
  const bool enc_fault = s.enc_jump[0] || s.enc_jump[1] || s.enc_stuck[0] || s.enc_stuck[1];
  if (!enc_fault) motor_observer(c, s, in, delta, gy, gz);
  s.enc_prev = cnt;
  s.delta_prev = delta;
  s.gyro_prev = {x.gyro_radps[0] - in.gyro_bias[0], gy, gz};
}

}  // namespace bb
