#include "balancebot/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bb {

namespace {
constexpr double kQuantumSteps = 32768.0;  // 16-bit signed full scale

double quantize(double v, double full_scale) {
  const double lsb = full_scale / kQuantumSteps;
  const double n = std::clamp(std::nearbyint(v / lsb), -kQuantumSteps, kQuantumSteps - 1.0);
  return n * lsb + 0.0;  // + 0.0: no negative zero
}

std::int64_t round_counts(double x) { return static_cast<std::int64_t>(std::floor(x + 0.5)); }
}  // namespace

Simulator::Simulator(const PlantConfig& plant_config, const SimOptions& options)
    : plant_(plant_config), sp_(plant_config.sim), opt_(options), rng_(options.seed) {
  const double gb = sp_.imu.gyro_bias_radps, ab = sp_.imu.accel_bias_mps2;
  gyro_bias_ = {gb, -gb, gb};
  accel_bias_ = {ab, -ab, ab};
  reset(PlantState{});
}

void Simulator::reset(const PlantState& initial) {
  state_ = initial;
  trig_age_ = kTrigRefresh;
  t_ = 0.0;
  last_sample_t_ = 0.0;
  sampled_ = false;
  fallen_ = false;
  fall_time_s_ = __builtin_nan("");
  enc_zero_rad_ = {initial.phi_left_rad + initial.gear_left_rad - initial.theta_rad,
                   initial.phi_right_rad + initial.gear_right_rad - initial.theta_rad};
  enc_jump_ = {0, 0};
  enc_last_ = {0, 0};
  charge_used_c_ = 0.0;
  battery_current_a_ = 0.0;
  stuck_captured_ = false;
  for (auto& f : faults_) f.fired = false;
}

void Simulator::command(const ActuatorCommand& cmd) { cmd_ = cmd; }

bool Simulator::active(const FaultEvent& e) const {
  // Faults are evaluated per control tick: a fault is on at tick time t when
  // start <= t < start + duration (duration 0: to the end).
  const double eps = 1e-9;
  if (t_ + eps < e.start_s) return false;
  if (fault_is_instant(e.kind)) return false;  // reported by the tick that fires it
  return e.duration_s <= 0.0 || t_ + eps < e.start_s + e.duration_s;
}

std::uint32_t Simulator::active_faults() const {
  std::uint32_t mask = 0;
  const double eps = 1e-9;
  for (const auto& f : faults_) {
    if (active(f.event)) mask |= fault_bit(f.event.kind);
    // An instantaneous event shows on the first tick at or after its time.
    if (fault_is_instant(f.event.kind) && t_ + eps >= f.event.start_s &&
        t_ + eps < f.event.start_s + std::max(opt_.control_dt_s, 1e-9))
      mask |= fault_bit(f.event.kind);
  }
  return mask;
}

void Simulator::schedule(const FaultEvent& event) { faults_.push_back({event, false}); }

void Simulator::set_rc(const std::array<double, kRcChannels>& channels, bool link_valid) {
  for (std::size_t i = 0; i < channels.size(); ++i) rc_[i] = std::clamp(channels[i], -1.0, 1.0);
  rc_valid_ = link_valid;
}

double Simulator::open_circuit_v() const {
  const auto& b = sp_.battery;
  double v = b.voltage_v;
  if (b.capacity_ah > 0.0) {
    const double frac = std::clamp(charge_used_c_ / (b.capacity_ah * 3600.0), 0.0, 1.0);
    v -= (b.voltage_v - b.empty_voltage_v) * frac;
  }
  for (const auto& f : faults_)
    if (f.event.kind == FaultKind::battery_sag && active(f.event)) v -= f.event.value;
  return std::max(0.0, v);
}

double Simulator::battery_voltage_v() const {
  return std::max(0.0, open_circuit_v() - sp_.battery.internal_resistance_ohm * battery_current_a_);
}

DriveInput Simulator::drive_input() const {
  DriveInput in;
  in.duty_left = cmd_.duty_left;
  in.duty_right = cmd_.duty_right;
  in.enabled = cmd_.motors_enabled;
  in.voltage_left_v = in.voltage_right_v = battery_voltage_v();
  for (const auto& f : faults_) {
    if (!active(f.event)) continue;
    switch (f.event.kind) {
      case FaultKind::motor_left_fail: in.strength_left = 0.0; break;
      case FaultKind::motor_right_fail: in.strength_right = 0.0; break;
      case FaultKind::motor_left_weak: in.strength_left = std::min(in.strength_left, f.event.value); break;
      case FaultKind::motor_right_weak: in.strength_right = std::min(in.strength_right, f.event.value); break;
      default: break;
    }
  }
  return in;
}

void Simulator::apply_impulse(double impulse_ns) { apply_impulse(impulse_ns, plant_.config().robot.com_height_m); }

void Simulator::apply_impulse(double impulse_ns, double height_m) {
  if (fallen_) return;
  plant_.apply_impulse(state_, impulse_ns, height_m);
}

void Simulator::advance(double dt_s) {
  if (!(dt_s > 0.0)) return;
  held_ = false;
  const double eps = 1e-9;
  for (auto& f : faults_) {
    if (f.event.kind == FaultKind::push && !f.fired && t_ + eps >= f.event.start_s) {
      apply_impulse(f.event.value);
      f.fired = true;
    }
  }
  const int n = std::max(1, static_cast<int>(std::lround(dt_s * sp_.physics_rate_hz)));
  const double h = dt_s / n;
  const DriveInput base = drive_input();
  const bool battery_dynamics = sp_.battery.internal_resistance_ohm > 0.0 || sp_.battery.capacity_ah > 0.0;
  Plant::Drive prepared = plant_.prepare(base);
  const double contact = sp_.ground_contact_angle_rad;
  for (int i = 0; i < n; ++i) {
    const double t0 = t_ + h * i;
    if (diverged_) break;  // the state means nothing any more: held as it is, the run ends
    if (fallen_) {
      lying_wheels_step(base, h);
      continue;
    }
    DriveInput in = base;
    if (battery_dynamics) {
      in.voltage_left_v = in.voltage_right_v = battery_voltage_v();
      prepared = plant_.prepare(in);
    }
    const double theta0 = state_.theta_rad;
    if (trig_age_ >= kTrigRefresh) {
      trig_ = Plant::trig_of(state_);
      trig_age_ = 0;
    }
    const double x0 = state_.x_m, y0 = state_.y_m;
    plant_.rk4_step(state_, prepared, h, trig_);
    ++trig_age_;
    if (breaks_down(x0, y0, state_, h)) {
      diverged_ = true;
      diverged_at_s_ = t0 + h;
      break;
    }
    // Battery current (PWM: duty times motor current), for the next sub-step.
    if (battery_dynamics) {
      const PlantRates r = plant_.rates(state_, in);
      const double dl = std::clamp(in.duty_left, -1.0, 1.0), dr = std::clamp(in.duty_right, -1.0, 1.0);
      battery_current_a_ = in.enabled ? dl * r.current_left_a + dr * r.current_right_a : 0.0;
      charge_used_c_ += battery_current_a_ * h;
    }
    if (std::abs(state_.theta_rad) >= contact) {
      const double side = state_.theta_rad > 0 ? 1.0 : -1.0;
      const double frac = std::clamp((contact - side * theta0) / (side * (state_.theta_rad - theta0)), 0.0, 1.0);
      fallen_ = true;
      fall_time_s_ = t0 + frac * h;
      state_.theta_rad = side * contact;
      trig_age_ = kTrigRefresh;
      state_.theta_dot_radps = 0.0;
      state_.phi_left_dot_radps = 0.0;
      state_.phi_right_dot_radps = 0.0;
      state_.gear_left_dot_radps = 0.0;
      state_.gear_right_dot_radps = 0.0;
      state_.slip_left_mps = state_.slip_right_mps = 0.0;
      state_.slide_left = state_.slide_right = 0;
      battery_current_a_ = 0.0;
    }
  }
  t_ += dt_s;
}

void Simulator::lying_wheels_step(const DriveInput& in, double h) {
  // The body lies still on the ground; each wheel, off the ground, spins on its
  // axle: J_i w_dot = motor torque at the wheel's speed relative to the body
  // (the body still, that is its own speed). Explicit Euler: J_i / damping is
  // about 0.1 s, a hundred physics sub-steps.
  const auto& m = plant_.config().motors;
  const double inertia[2] = {m.left.inertia_kgm2, m.right.inertia_kgm2};
  double* angle[2] = {&state_.phi_left_rad, &state_.phi_right_rad};
  double* speed[2] = {&state_.phi_left_dot_radps, &state_.phi_right_dot_radps};
  const double duty[2] = {in.duty_left, in.duty_right};
  for (int side = 0; side < 2; ++side) {
    const auto i = static_cast<std::size_t>(side);
    const double w = *speed[i];
    const double tau = plant_.motor_torque(side, duty[i], w, in);
    *angle[i] += w * h;
    *speed[i] = w + h * tau / inertia[i];
  }
}

bool Simulator::breaks_down(double x0_m, double y0_m, const PlantState& after, double h) {
  const double v[] = {after.x_m,          after.y_m,          after.psi_rad,           after.theta_rad,
                      after.phi_left_rad, after.phi_right_rad, after.theta_dot_radps, after.phi_left_dot_radps,
                      after.phi_right_dot_radps, after.gear_left_rad, after.gear_right_rad, after.gear_left_dot_radps,
                      after.gear_right_dot_radps, after.slip_left_mps, after.slip_right_mps};
  for (const double x : v)
    if (!std::isfinite(x)) return true;
  const double moved = std::hypot(after.x_m - x0_m, after.y_m - y0_m);
  return std::abs(after.theta_dot_radps) > kBreakdownBodyRateRadps ||
         std::abs(after.phi_left_dot_radps) > kBreakdownWheelRateRadps ||
         std::abs(after.phi_right_dot_radps) > kBreakdownWheelRateRadps || moved > kBreakdownSpeedMps * h;
}

GroundTruth Simulator::truth() const {
  GroundTruth g;
  const double b = plant_.baseline();
  g.t_s = t_;
  g.x_m = state_.x_m;
  g.y_m = state_.y_m;
  g.psi_rad = state_.psi_rad;
  g.theta_rad = state_.theta_rad;
  g.phi_rad = 0.5 * (state_.phi_left_rad + state_.phi_right_rad);
  g.theta_dot_radps = state_.theta_dot_radps;
  g.phi_dot_radps = 0.5 * (state_.phi_left_dot_radps + state_.phi_right_dot_radps);
  const double rl = plant_.wheel_radius_left(), rr = plant_.wheel_radius_right();
  // Lying on the ground the wheels spin in the air: the axle does not move.
  g.v_mps = fallen_ ? 0.0 : 0.5 * (rl * state_.phi_left_dot_radps + rr * state_.phi_right_dot_radps);
  g.psi_dot_radps = fallen_ ? 0.0 : (rr * state_.phi_right_dot_radps - rl * state_.phi_left_dot_radps) / b;
  g.fallen = fallen_;
  g.diverged = diverged_;
  g.faults = active_faults();
  return g;
}

double Simulator::imu_channel(double truth, double sigma, double& bias, double walk_sigma, double full_scale) {
  double v = truth;
  if (opt_.sensor_errors) {
    v += bias + rng_.normal(sigma);
    bias += rng_.normal(walk_sigma);
    v = std::clamp(v, -full_scale, full_scale);
    if (sp_.imu.quantize) v = quantize(v, full_scale);
  }
  return v;
}

void Simulator::imu_reading(SensorSample& s) {
  if (trig_age_ >= kTrigRefresh) {
    trig_ = Plant::trig_of(state_);
    trig_age_ = 0;
  }
  const PlantRates k = plant_.rates(state_, plant_.prepare(drive_input()), trig_);
  const double sn = trig_.s_th, cs = trig_.c_th;
  const double thd = state_.theta_dot_radps;
  // Lying: the wheels spin, the body is still. Held by hand: the axle is
  // still and the body turns at the hand's pitch acceleration.
  const bool still = fallen_ || held_;
  const double psid = still ? 0.0 : k.psi_dot_radps;
  const double thdd = fallen_ ? 0.0 : held_ ? held_theta_ddot_ : k.theta_ddot_radps2;
  const double psidd = still ? 0.0 : k.psi_ddot_radps2;
  const double vdot = still ? 0.0 : k.v_dot_mps2;
  // Everything in the heading frame H (e1 forward, e2 left, e3 up).
  const auto& imu = sp_.imu;
  const double b1[3] = {cs, 0.0, -sn}, b2[3] = {0.0, 1.0, 0.0}, b3[3] = {sn, 0.0, cs};
  double p[3];
  for (int i = 0; i < 3; ++i) p[i] = imu.offset_x_m * b1[i] + imu.offset_y_m * b2[i] + imu.offset_z_m * b3[i];
  const double w[3] = {0.0, thd, psid};
  const double al[3] = {-thd * psid, thdd, psidd};
  auto cross = [](const double a[3], const double c[3], double o[3]) {
    o[0] = a[1] * c[2] - a[2] * c[1];
    o[1] = a[2] * c[0] - a[0] * c[2];
    o[2] = a[0] * c[1] - a[1] * c[0];
  };
  double axp[3], wxp[3], wxwxp[3];
  cross(al, p, axp);
  cross(w, p, wxp);
  cross(w, wxp, wxwxp);
  const double g = plant_.config().robot.gravity_mps2;
  const double f[3] = {vdot + axp[0] + wxwxp[0], k.v_mps * psid + axp[1] + wxwxp[1], g + axp[2] + wxwxp[2]};
  const double accel[3] = {f[0] * b1[0] + f[1] * b1[1] + f[2] * b1[2], f[1], f[0] * b3[0] + f[1] * b3[1] + f[2] * b3[2]};
  const double gyro[3] = {-sn * psid, thd, cs * psid};

  double bw = imu.bandwidth_hz > 0.0 ? imu.bandwidth_hz : 0.5 / opt_.control_dt_s;
  const double sg = imu.gyro_noise_density_radps_rthz * std::sqrt(bw);
  const double sa = imu.accel_noise_density_mps2_rthz * std::sqrt(bw);
  const double dt = sampled_ ? std::max(0.0, t_ - last_sample_t_) : 0.0;
  const double wg = imu.gyro_bias_walk_radps_rts * std::sqrt(dt);
  const double wa = imu.accel_bias_walk_mps2_rts * std::sqrt(dt);
  for (std::size_t i = 0; i < 3; ++i) s.gyro_radps[i] = imu_channel(gyro[i], sg, gyro_bias_[i], wg, imu.gyro_full_scale_radps);
  for (std::size_t i = 0; i < 3; ++i) s.accel_mps2[i] = imu_channel(accel[i], sa, accel_bias_[i], wa, imu.accel_full_scale_mps2);
}

SensorSample Simulator::sample() {
  SensorSample s;
  s.t_s = t_;
  imu_reading(s);
  const double cpr = plant_.config().robot.encoder_counts_per_rev;
  const double to_counts = cpr / (2.0 * std::numbers::pi);
  const int pol[2] = {plant_.config().motors.left.encoder_polarity, plant_.config().motors.right.encoder_polarity};
  // Encoders sit on the motor shafts: with backlash they see the motor side.
  const double rel[2] = {state_.phi_left_rad + state_.gear_left_rad - state_.theta_rad - enc_zero_rad_[0],
                         state_.phi_right_rad + state_.gear_right_rad - state_.theta_rad - enc_zero_rad_[1]};
  std::array<std::int64_t, 2> enc{};
  bool enc_stuck[2] = {false, false};
  bool imu_dropout = false, imu_nan = false, imu_stuck = false;
  bool rc_loss = false;
  const double eps = 1e-9;
  for (auto& f : faults_) {
    const auto k = f.event.kind;
    if ((k == FaultKind::enc_left_jump || k == FaultKind::enc_right_jump) && !f.fired && t_ + eps >= f.event.start_s) {
      // parse_fault range-checks VALUE; an event built in code is clamped to the
      // same range (NaN: the default) so the count sums below cannot overflow.
      const double jump = std::isnan(f.event.value)
                              ? fault_default_value(k)
                              : std::clamp(f.event.value, -kFaultMaxEncoderJumpCounts, kFaultMaxEncoderJumpCounts);
      enc_jump_[k == FaultKind::enc_left_jump ? 0 : 1] += round_counts(jump);
      f.fired = true;
    }
    if (!active(f.event)) continue;
    switch (k) {
      case FaultKind::enc_left_stuck: enc_stuck[0] = true; break;
      case FaultKind::enc_right_stuck: enc_stuck[1] = true; break;
      case FaultKind::imu_dropout: imu_dropout = true; break;
      case FaultKind::imu_nan: imu_nan = true; break;
      case FaultKind::imu_stuck: imu_stuck = true; break;
      case FaultKind::rc_loss: rc_loss = true; break;
      default: break;
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    enc[i] = enc_stuck[i] ? enc_last_[i] : pol[i] * round_counts(rel[i] * to_counts) + enc_jump_[i];
    enc_last_[i] = enc[i];
  }
  s.enc_left = enc[0];
  s.enc_right = enc[1];

  // IMU faults (the noise draws above happen regardless, so a fault does not
  // shift the random sequence of the rest of the run).
  if (imu_stuck) {
    if (!stuck_captured_) {
      stuck_ = last_good_;
      stuck_captured_ = true;
    }
    s.gyro_radps = stuck_.gyro_radps;
    s.accel_mps2 = stuck_.accel_mps2;
  } else {
    stuck_captured_ = false;
  }
  if (imu_nan) {
    s.gyro_radps.fill(__builtin_nan(""));
    s.accel_mps2.fill(__builtin_nan(""));
  }
  if (imu_dropout) {
    s.imu_valid = false;
    s.gyro_radps = last_good_.gyro_radps;
    s.accel_mps2 = last_good_.accel_mps2;
  } else if (!imu_nan && !imu_stuck) {
    last_good_.gyro_radps = s.gyro_radps;
    last_good_.accel_mps2 = s.accel_mps2;
  }

  const double vnoise = opt_.sensor_errors ? rng_.normal(sp_.battery.sensor_noise_v) : 0.0;
  s.battery_v = battery_voltage_v() + vnoise;
  s.rc_valid = rc_valid_ && !rc_loss;
  if (s.rc_valid) s.rc = rc_;
  sampled_ = true;
  last_sample_t_ = t_;
  return s;
}

}  // namespace bb
