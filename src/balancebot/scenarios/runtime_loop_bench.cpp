// The runtime's tick loop (runtime/runtime.hpp) around the simulator backend
// with a fixed open-loop command: telemetry rows built, no sink. Counter
// `sim_s_per_wall_s` is the speed-up over real time.
//
//   cmake --build build --target balancebot_bench && build/balancebot_bench --benchmark_filter=RunLoop
#include "balancebot/config/config.hpp"
#include "balancebot/scenarios/balance_kernel.hpp"
#include "balancebot/runtime/runtime.hpp"
#include "balancebot/sim/sim_backend.hpp"

#include <benchmark/benchmark.h>

namespace {

void BM_RunLoopFixedCommand(benchmark::State& state) {
  bb::Config cfg;
  const bb::ControlConstants constants = bb::make_control_constants(cfg);
  double simulated = 0.0;
  for (auto _ : state) {
    bb::Simulator sim(bb::plant_config(cfg), bb::SimOptions{});
    bb::SimBackend backend(sim, cfg.control.dt_s);
    bb::OpenLoopMission mission(bb::ActuatorCommand{0.0, 0.0, true});
    bb::RuntimeOptions ro;
    ro.dt_s = cfg.control.dt_s;
    ro.duration_s = 10.0;
    const bb::RunResult r = bb::run_mission(backend, mission, constants, ro);
    simulated += r.end_time_s;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunLoopFixedCommand)->Unit(benchmark::kMillisecond);

/// The balancing robot: the control step in the loop (LQR, hold), 10 s per iteration.
void BM_RunLoopBalance(benchmark::State& state) {
  bb::Config cfg;
  cfg.control.controller = bb::ControllerKind::lqr;
  const bb::ControlConstants constants = bb::make_control_constants(cfg);
  double simulated = 0.0;
  for (auto _ : state) simulated += bb::run_balance_kernel(cfg, constants, 10.0).end_time_s;
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunLoopBalance)->Unit(benchmark::kMillisecond);

}  // namespace
