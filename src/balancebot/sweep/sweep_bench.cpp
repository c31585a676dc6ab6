// The sweep's per-run path (sweep/sweep.hpp): balance, 10 s, noise on (the
// seed robot's IMU noise), summary only, the body mass drawn per run.
// Counter `runs_per_s`; the target is 10,000 such runs in 30 s on two
// cores (333 runs/s with --jobs 2). With two jobs, `of_two_kernels`: the
// sweep's throughput over twice the simulator kernel's on one core, which a
// sweep on two free cores should reach to 80 % or better (with one job,
// `of_kernel`: its throughput over the kernel's). The kernel runs the
// same runs (each draw's plant and seed, the nominal controller's constants, as
// the sweep varies the plant only) through the runtime's loop alone
// (run_balance_kernel: no options, configuration, design, summary or
// threads), on one thread, in each iteration right after the sweep's batch: on
// a shared machine whose speed drifts by a quarter from one second to the
// next, a kernel timed once, apart from the sweep, made the ratio anything
// from 0.6 to 0.86.
//
//   cmake --build build --target balancebot_bench && build/balancebot_bench --benchmark_filter=Sweep
#include "balancebot/config/config.hpp"
#include "balancebot/scenarios/balance_kernel.hpp"
#include "balancebot/sweep/sweep.hpp"

#include <benchmark/benchmark.h>

#include <chrono>
#include <thread>

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The design of the nominal robot with `controller`: the constants every run of the sweep uses.
bb::ControlConstants nominal_constants(bb::ControllerKind controller) {
  bb::Config nominal;
  nominal.control.controller = controller;
  return bb::make_control_constants(nominal);
}

/// Seconds the simulator kernel takes for the sweep's runs `indices` on this thread.
double kernel_seconds(const bb::SweepSpec& spec, const std::vector<std::int64_t>& indices, const bb::ControlConstants& constants) {
  std::vector<std::pair<bb::Config, std::uint64_t>> runs;
  for (const std::int64_t i : indices) {
    const bb::SweepDraw d = bb::sweep_draw(spec, i);
    bb::Config cfg;
    cfg.control.controller = spec.base.controller.value();
    cfg.robot.body_mass_kg = d.values.at(0);  // the spec's one parameter
    runs.emplace_back(cfg, d.seed);
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& [cfg, seed] : runs) benchmark::DoNotOptimize(bb::run_balance_kernel(cfg, constants, spec.base.duration_s.value(), seed).end_time_s);
  return seconds_since(t0);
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
  const bb::ControlConstants constants = nominal_constants(controller);
  std::int64_t next = 0, runs = 0;
  double sweep_s = 0.0, kernel_s = 0.0;
  for (auto _ : state) {
    std::vector<std::int64_t> indices;
    for (int i = 0; i < 20 * jobs; ++i) indices.push_back(next++);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = bb::run_sweep(spec, indices, jobs);
    sweep_s += seconds_since(t0);
    benchmark::DoNotOptimize(r.data());
    runs += static_cast<std::int64_t>(r.size());
    state.PauseTiming();
    kernel_s += kernel_seconds(spec, indices, constants);
    state.ResumeTiming();
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
  // (runs / sweep_s) / (jobs runs / kernel_s): the same runs, timed side by side.
  if (sweep_s > 0.0) state.counters[jobs == 2 ? "of_two_kernels" : "of_kernel"] = kernel_s / (jobs * sweep_s);
}
BENCHMARK_CAPTURE(BM_SweepBalance10s, pid, bb::ControllerKind::pid)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_SweepBalance10s, lqr, bb::ControllerKind::lqr)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

/// The machine's own ceiling for of_two_kernels: two kernels at once, one per
/// thread, over twice one kernel alone (the same 2 x 20 runs, timed side by
/// side). On a machine whose two cores share more than they show (a virtual
/// machine's), two runs at once are slower each than one alone, and no sweep
/// overhead is to blame for that part. Counter `two_at_once`.
void BM_TwoKernelsAtOnce(benchmark::State& state) {
  const bb::SweepSpec spec = balance_spec(bb::ControllerKind::lqr);
  const bb::ControlConstants constants = nominal_constants(bb::ControllerKind::lqr);
  double alone_s = 0.0, together_s = 0.0;
  std::int64_t next = 0;
  for (auto _ : state) {
    std::vector<std::int64_t> a, b;
    for (int i = 0; i < 20; ++i) a.push_back(next++);
    for (int i = 0; i < 20; ++i) b.push_back(next++);
    alone_s += kernel_seconds(spec, a, constants) + kernel_seconds(spec, b, constants);
    const auto t0 = std::chrono::steady_clock::now();
    std::thread other([&] { kernel_seconds(spec, a, constants); });
    kernel_seconds(spec, b, constants);
    other.join();
    together_s += seconds_since(t0);
  }
  if (together_s > 0.0) state.counters["two_at_once"] = alone_s / (2.0 * together_s);
}
BENCHMARK(BM_TwoKernelsAtOnce)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
