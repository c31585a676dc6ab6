// The sweep's per-run path (sweep/sweep.hpp): balance, 10 s, noise on (the
// seed robot's IMU noise), summary only, the body mass drawn per run.
// Counter `runs_per_s`; the target is 10,000 such runs in 30 s on two
// cores (333 runs/s with --jobs 2).
//
//   cmake --build build --target balancebot_bench && build/balancebot_bench --benchmark_filter=Sweep
#include "balancebot/sweep/sweep.hpp"

#include <benchmark/benchmark.h>

namespace {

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
  for (auto _ : state) {
    std::vector<std::int64_t> indices;
    for (int i = 0; i < 20 * jobs; ++i) indices.push_back(next++);
    const auto r = bb::run_sweep(spec, indices, jobs);
    benchmark::DoNotOptimize(r.data());
    runs += static_cast<std::int64_t>(r.size());
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_SweepBalance10s, pid, bb::ControllerKind::pid)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SweepBalance10s, lqr, bb::ControllerKind::lqr)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
