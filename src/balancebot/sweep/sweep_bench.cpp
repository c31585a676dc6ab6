// The sweep's per-run path (sweep/sweep.hpp): balance, 10 s, noise on (the
// seed robot's IMU noise), summary only, the body mass drawn per run.
// Counter `runs_per_s`; the target is 10,000 such runs in 30 s on two
// cores (333 runs/s with --jobs 2). With two jobs, `of_two_kernels`: the
// throughput over twice the simulator kernel's on one core (the runtime's
// loop alone, a 10 s balance run as BM_RunLoopBalance's: run_balance_kernel,
// measured once here),
// which a sweep on two free cores should reach to 80 % or better.
//
//   cmake --build build --target balancebot_bench && build/balancebot_bench --benchmark_filter=Sweep
#include "balancebot/config/config.hpp"
#include "balancebot/scenarios/balance_kernel.hpp"
#include "balancebot/sweep/sweep.hpp"

#include <benchmark/benchmark.h>

#include <chrono>

namespace {

/// 10 s balance runs per second of the runtime's loop around the simulator on
/// one thread (no configuration parsing, design or summary): measured once.
double kernel_runs_per_s() {
  static const double rate = [] {
    bb::Config cfg;
    cfg.control.controller = bb::ControllerKind::lqr;
    const bb::ControlConstants constants = bb::make_control_constants(cfg);
    constexpr int kRuns = 100;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kRuns; ++i) benchmark::DoNotOptimize(bb::run_balance_kernel(cfg, constants, 10.0).end_time_s);
    return kRuns / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }();
  return rate;
}

bb::SweepSpec balance_spec(bb::ControllerKind controller) {
  bb::SweepSpec spec;
  spec.base.scenario = "balance";
  spec.base.duration_s = 10.0;
  spec.base.controller = controller;
  spec.runs = 1000000;
  spec.params = {bb::parse_sweep_param("robot.body_mass_kg=normal:1.2:0.05", false)};
  return spec;
}

/// Runs of the sweep per second with `jobs` threads (state.range(0)), 20 x jobs runs per iteration
/// (a thread started per iteration parses the configuration once: 1 of its 20 runs).
void BM_SweepBalance10s(benchmark::State& state, bb::ControllerKind controller) {
  const int jobs = static_cast<int>(state.range(0));
  const bb::SweepSpec spec = balance_spec(controller);
  std::int64_t next = 0, runs = 0;
  double wall_s = 0.0;
  for (auto _ : state) {
    std::vector<std::int64_t> indices;
    for (int i = 0; i < 20 * jobs; ++i) indices.push_back(next++);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = bb::run_sweep(spec, indices, jobs);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(r.data());
    runs += static_cast<std::int64_t>(r.size());
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
  if (jobs == 2 && wall_s > 0.0) state.counters["of_two_kernels"] = static_cast<double>(runs) / wall_s / (2.0 * kernel_runs_per_s());
}
BENCHMARK_CAPTURE(BM_SweepBalance10s, pid, bb::ControllerKind::pid)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SweepBalance10s, lqr, bb::ControllerKind::lqr)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
