#include "balancebot/scenarios/bench.hpp"

#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/bifilar_pendulum.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

namespace bb {

std::vector<std::pair<double, double>> motor_bench_schedule(const MotorBenchParams& p) {
  std::vector<std::pair<double, double>> s;
  if (p.rest_s > 0.0) s.emplace_back(0.0, p.rest_s);
  for (int dir : {1, -1}) {
    for (int k = 1; k <= p.levels; ++k) s.emplace_back(dir * p.max_duty * k / p.levels, p.hold_s);
    s.emplace_back(dir * p.max_duty / 2.0, p.hold_s);
    if (p.rest_s > 0.0) s.emplace_back(0.0, p.rest_s);
  }
  return s;
}

MotorBenchTruth motor_bench_truth(const MotorParams& m) {
  MotorBenchTruth t;
  t.K = m.torque_constant_nm_per_a;
  t.R = m.resistance_ohm;
  t.b = m.friction_nms_per_rad;
  t.I = m.inertia_kgm2;
  const MotorDerived d = motor_derived(t.K, t.R, t.b, m.nominal_voltage_v);
  t.tau_m_s = t.I / d.damping_nms_per_rad;
  t.stall_torque_nm = d.stall_torque_nm;
  t.no_load_speed_radps = d.no_load_speed_radps;
  return t;
}

MotorLog simulate_motor_bench(const Config& plant, int side, SimRandom& rng, double max_duration_s) {
  const MotorParams& m = side == 0 ? plant.motors.left : plant.motors.right;
  const MotorBenchParams& p = plant.bench.motor;
  const SimBatteryParams& batt = plant.sim.battery;
  const double K = m.torque_constant_nm_per_a, R = m.resistance_ohm, b = m.friction_nms_per_rad, I = m.inertia_kgm2;
  const double Lh = p.inductance_h, dt = p.sample_period_s;
  const double tau_c = plant.sim.drive.coulomb_friction_nm, deadband = plant.sim.drive.deadband_duty;
  const int pol = m.motor_polarity * m.encoder_polarity;
  const double to_counts = plant.robot.encoder_counts_per_rev / (2.0 * std::numbers::pi);

  // x = [theta, omega(, i)], u = [V, tau_c sgn(omega)].
  const bool with_l = Lh > 0.0;
  const int n = with_l ? 3 : 2;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n), B = Eigen::MatrixXd::Zero(n, 2);
  A(0, 1) = 1.0;
  if (with_l) {
    A(1, 1) = -b / I, A(1, 2) = K / I;
    A(2, 1) = -K / Lh, A(2, 2) = -R / Lh;
    B(1, 1) = -1.0 / I, B(2, 0) = 1.0 / Lh;
  } else {
    A(1, 1) = -(b + K * K / R) / I;
    B(1, 0) = K / (R * I), B(1, 1) = -1.0 / I;
  }
  const DiscreteSystem d = c2d_zoh(A, B, dt);

  MotorLog log;
  log.source = side == 0 ? "motor_left.csv" : "motor_right.csv";
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  double t = 0.0, i_prev = 0.0;
  int line = 2;
  for (const auto& [duty, dur] : motor_bench_schedule(p)) {
    const auto steps = static_cast<long>(std::lround(dur / dt));
    for (long k = 0; k < steps; ++k) {
      if (t > max_duration_s + 1e-9) return log;
      const double v_term = batt.voltage_v - batt.internal_resistance_ohm * std::abs(duty * i_prev);
      const double u_eff = std::abs(duty) < deadband ? 0.0 : duty;
      const double volts = u_eff * v_term;
      const double i_now = with_l ? x[2] : (volts - K * x[1]) / R;
      double i_meas = i_now + rng.normal(p.current_noise_a);
      if (p.current_resolution_a > 0.0) i_meas = std::round(i_meas / p.current_resolution_a) * p.current_resolution_a + 0.0;  // no -0
      log.t_s.push_back(t);
      log.duty.push_back(duty);
      log.voltage_v.push_back(v_term + rng.normal(batt.sensor_noise_v));
      log.current_a.push_back(i_meas);
      log.encoder_counts.push_back(std::floor(pol * x[0] * to_counts));
      log.line.push_back(line++);
      const double sgn = x[1] > 0.0 ? 1.0 : (x[1] < 0.0 ? -1.0 : 0.0);
      Eigen::Vector2d u(volts, tau_c * sgn);
      Eigen::VectorXd xn = d.Ad * x + d.Bd * u;
      if (tau_c > 0.0 && sgn != 0.0 && xn[1] * sgn < 0.0) xn[1] = 0.0;  // dry friction stops, does not reverse
      x = xn;
      i_prev = i_now;
      t = static_cast<double>(line - 2) * dt;
    }
  }
  return log;
}

BifilarBenchRun simulate_bifilar_bench(const Config& plant, SimRandom& rng, double duration_s) {
  const BifilarBenchParams& p = plant.bench.bifilar;
  BifilarBenchRun run;
  run.mass_kg = p.mass_kg > 0.0 ? p.mass_kg : plant.robot.body_mass_kg;
  std::size_t axis = 1;
  switch (p.axis) {
    case BenchAxis::pitch: run.true_inertia_kgm2 = plant.robot.body_pitch_inertia_kgm2, axis = 1; break;
    case BenchAxis::roll: run.true_inertia_kgm2 = plant.sim.body_roll_inertia_kgm2, axis = 0; break;
    case BenchAxis::yaw: run.true_inertia_kgm2 = plant.robot.body_yaw_inertia_kgm2, axis = 2; break;
  }
  const BifilarPendulum pend{run.mass_kg, run.true_inertia_kgm2, p.string_length_m, p.separation_m,
                             plant.robot.gravity_mps2, p.damping_ratio};
  run.gyro_radps = bifilar_rate_trace(pend, p.amplitude_rad, duration_s, p.sample_period_s);
  const SimImuParams& imu = plant.sim.imu;
  const double bw = imu.bandwidth_hz > 0.0 ? imu.bandwidth_hz : 0.5 / p.sample_period_s;
  const double sigma = imu.gyro_noise_density_radps_rthz * std::sqrt(bw);
  const double bias_sign[3] = {1.0, -1.0, 1.0};  // as the simulator's IMU: +b, -b, +b on x, y, z
  double bias = bias_sign[axis] * imu.gyro_bias_radps;
  const double walk = imu.gyro_bias_walk_radps_rts * std::sqrt(p.sample_period_s);
  const double fs = imu.gyro_full_scale_radps, lsb = fs / 32768.0;
  run.t_s.resize(run.gyro_radps.size());
  for (std::size_t k = 0; k < run.gyro_radps.size(); ++k) {
    run.t_s[k] = static_cast<double>(k) * p.sample_period_s;
    double g = run.gyro_radps[k] + bias + rng.normal(sigma);
    bias += rng.normal(walk);
    g = std::clamp(g, -fs, fs);
    if (imu.quantize) g = std::round(g / lsb) * lsb;
    run.gyro_radps[k] = g;
  }
  return run;
}

namespace {

std::string out_path(const ScenarioContext& ctx, const char* name) {
  return (std::filesystem::path(ctx.options.out_dir) / name).string();
}

nlohmann::json truth_json(const MotorBenchTruth& t, const MotorParams& m) {
  return {{"torque_constant_nm_per_a", t.K}, {"resistance_ohm", t.R},   {"friction_nms_per_rad", t.b},
          {"inertia_kgm2", t.I},             {"tau_m_s", t.tau_m_s},   {"stall_torque_nm", t.stall_torque_nm},
          {"no_load_speed_radps", t.no_load_speed_radps},             {"nominal_voltage_v", m.nominal_voltage_v}};
}

}  // namespace

ScenarioOutcome run_motor_test(ScenarioContext& ctx) {
  SimRandom rng(ctx.options.seed);
  const double cap = ctx.options.duration_s.value_or(1e300);
  ScenarioOutcome out;
  nlohmann::json motors = nlohmann::json::object();
  for (int side = 0; side < 2; ++side) {
    const MotorParams& m = side == 0 ? ctx.plant.motors.left : ctx.plant.motors.right;
    const MotorLog log = simulate_motor_bench(ctx.plant, side, rng, cap);
    const char* name = side == 0 ? "motor_left.csv" : "motor_right.csv";
    nlohmann::json j = {{"true", truth_json(motor_bench_truth(m), m)}, {"samples", log.size()}};
    if (ctx.sink) {
      write_motor_log_csv(out_path(ctx, name), log);
      j["csv"] = out_path(ctx, name);
    }
    motors[side == 0 ? "left" : "right"] = j;
    out.run.ticks = static_cast<std::int64_t>(log.size());
    out.run.end_time_s = log.size() ? log.t_s.back() : 0.0;
  }
  const MotorBenchParams& p = ctx.plant.bench.motor;
  out.metrics["motor_test"] = {{"motors", motors},
                               {"sample_period_s", p.sample_period_s},
                               {"current_noise_a", p.current_noise_a},
                               {"voltage_noise_v", ctx.plant.sim.battery.sensor_noise_v},
                               {"battery_voltage_v", ctx.plant.sim.battery.voltage_v}};
  return out;
}

ScenarioOutcome run_bifilar(ScenarioContext& ctx) {
  SimRandom rng(ctx.options.seed);
  const BifilarBenchRun run = simulate_bifilar_bench(ctx.plant, rng, ctx.duration_s());
  const BifilarBenchParams& p = ctx.plant.bench.bifilar;
  const char* axis = p.axis == BenchAxis::pitch ? "pitch" : (p.axis == BenchAxis::roll ? "roll" : "yaw");
  ScenarioOutcome out;
  out.run.ticks = static_cast<std::int64_t>(run.t_s.size());
  out.run.end_time_s = run.t_s.empty() ? 0.0 : run.t_s.back();
  const double r = p.separation_m / 2.0;
  const double T0 = 2.0 * std::numbers::pi *
                    std::sqrt(run.true_inertia_kgm2 * p.string_length_m / (run.mass_kg * ctx.plant.robot.gravity_mps2 * r * r));
  nlohmann::json j = {{"axis", axis},
                      {"config_key", inertia_config_key(p.axis)},
                      {"true_inertia_kgm2", run.true_inertia_kgm2},
                      {"mass_kg", run.mass_kg},
                      {"string_length_m", p.string_length_m},
                      {"separation_m", p.separation_m},
                      {"amplitude_rad", p.amplitude_rad},
                      {"small_angle_period_s", T0}};
  if (ctx.sink) {
    const std::string path = out_path(ctx, "bifilar.csv");
    std::ofstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error("cannot create " + path);
    f << "t,gyro\n";
    char buf[64];
    for (std::size_t k = 0; k < run.t_s.size(); ++k) {
      auto [e1, ec1] = std::to_chars(buf, buf + sizeof buf, run.t_s[k]);
      f.write(buf, e1 - buf);
      f << ',';
      auto [e2, ec2] = std::to_chars(buf, buf + sizeof buf, run.gyro_radps[k]);
      f.write(buf, e2 - buf);
      f << '\n';
    }
    f.close();
    if (!f) throw std::runtime_error("cannot write " + path);
    j["csv"] = path;
  }
  out.metrics["bifilar"] = j;
  return out;
}

}  // namespace bb
