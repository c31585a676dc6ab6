// One control step (estimation, controller, safety, mixing, telemetry row) on a
// recorded-like stream of samples: the robot standing armed with sensor noise.
#include "balancebot/control/control_step.hpp"

#include "balancebot/control/controller_config.hpp"

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace {

std::vector<bb::SensorSample> samples() {
  std::vector<bb::SensorSample> v(1024);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double t = 0.01 * static_cast<double>(i);
    const double th = 0.01 * std::sin(3.0 * t);
    auto& s = v[i];
    s.t_s = t;
    s.gyro_radps = {1e-3 * std::sin(17.0 * t), 0.03 * std::cos(3.0 * t), 1e-3 * std::cos(13.0 * t)};
    s.accel_mps2 = {-9.81 * std::sin(th), 0.01, 9.81 * std::cos(th)};
    s.enc_left = static_cast<std::int64_t>(20.0 * std::sin(t));
    s.enc_right = s.enc_left + 1;
    s.battery_v = 12.1;
    s.rc_valid = true;
  }
  return v;
}

void run(benchmark::State& state, bb::ControllerKind kind) {
  bb::ControllerConfig cfg;
  cfg.control.controller = kind;
  // The stream is open loop (the command does not move the robot), so a PID
  // integrator may wind up to the limit: keep the saturation timer from disarming.
  cfg.safety.saturation_time_s = 1e6;  // 10^8 ticks: longer than any run here, within the tick counter
  const bb::ControlConstants c = bb::make_control_constants(cfg);
  bb::ControlState s = bb::make_control_state(c);
  bb::force_armed(c, s);
  const std::vector<bb::SensorSample> in = samples();
  bb::ControlReference ref;
  ref.turn = bb::TurnRef::heading;
  ref.heading_rad = 0.1;
  std::size_t i = 0;
  double t_offset = 0.0;
  for (auto _ : state) {
    bb::SensorSample smp = in[i];
    smp.t_s += t_offset;
    benchmark::DoNotOptimize(bb::control_step(c, s, smp, ref));
    benchmark::ClobberMemory();
    if (++i == in.size()) {
      i = 0;
      t_offset += 10.24;
    }
  }
  if (!bb::is_armed(s.safety.mode)) state.SkipWithError((std::string("disarmed during the benchmark: ") + bb::to_string(s.safety.reason)).c_str());
}

// The recovery law's worst tick: engaged, with the fall prediction run to
// upright from near the from-rest bound (the longest prediction that ends in
// a catch), on a stream of samples of a body held at 0.6 rad.
void BM_ControlStepLqrRecovering(benchmark::State& state) {
  bb::ControllerConfig cfg;
  cfg.control.controller = bb::ControllerKind::lqr;
  cfg.safety.saturation_time_s = 1e6;  // 10^8 ticks: longer than any run here, within the tick counter
  cfg.safety.disagree_time_s = 1e6;
  const bb::ControlConstants c = bb::make_control_constants(cfg);
  bb::ControlState s = bb::make_control_state(c);
  bb::force_armed(c, s);
  std::vector<bb::SensorSample> in = samples();
  for (auto& smp : in) {
    const double th = 0.6 + 0.01 * std::sin(smp.t_s);
    smp.accel_mps2 = {-9.81 * std::sin(th), 0.01, 9.81 * std::cos(th)};
  }
  bb::ControlReference ref;
  std::size_t i = 0;
  double t_offset = 0.0;
  bool engaged = false;
  for (auto _ : state) {
    bb::SensorSample smp = in[i];
    smp.t_s += t_offset;
    const bb::ControlOutputs o = bb::control_step(c, s, smp, ref);
    engaged = engaged || o.recovering;
    benchmark::DoNotOptimize(o);
    benchmark::ClobberMemory();
    if (++i == in.size()) {
      i = 0;
      t_offset += 10.24;
    }
  }
  if (!engaged) state.SkipWithError("the recovery law never engaged");
}

void BM_FallPredictionNearTheBound(benchmark::State& state) {
  const bb::ControllerConfig cfg;
  const bb::RecoveryConstants c =
      bb::make_recovery_constants(cfg.control.recovery, bb::planar_coefficients(cfg.robot, cfg.motors), cfg.control.limits.duty_max);
  double th = 0.87;
  for (auto _ : state) {
    benchmark::DoNotOptimize(th);
    benchmark::DoNotOptimize(bb::recovery_fall_predicted(c, th, 0.0, 0.0, 12.0));
  }
}

void BM_ControlStepPid(benchmark::State& state) { run(state, bb::ControllerKind::pid); }
void BM_ControlStepLqr(benchmark::State& state) { run(state, bb::ControllerKind::lqr); }

}  // namespace

BENCHMARK(BM_ControlStepPid)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ControlStepLqr)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ControlStepLqrRecovering)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_FallPredictionNearTheBound)->Repetitions(5)->ReportAggregatesOnly(true);
