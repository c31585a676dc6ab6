// Simulated seconds per wall-clock second of the simulator: plant at
// sim.physics_rate_hz (default 1 kHz, RK4) with every sensor sampled at the
// 100 Hz control rate, single thread, no file output. Counter
// `sim_s_per_wall_s` is the speed-up over real time (target >= 5000).
//
//   cmake --build build --target balancebot_bench && build/balancebot_bench --benchmark_filter=Simulator
#include "balancebot/config/config.hpp"
#include "balancebot/sim/simulator.hpp"

#include <benchmark/benchmark.h>

namespace {

void BM_SimulatorPlantAndSensors(benchmark::State& state) {
  bb::Config cfg;
  cfg.sim.physics_rate_hz = static_cast<double>(state.range(0));
  const double dt = cfg.control.dt_s;
  const int ticks = 1000;  // 10 s per iteration
  double simulated = 0.0;
  for (auto _ : state) {
    bb::Simulator sim(plant_config(cfg), bb::SimOptions{});
    // Small duty so it rolls and tips slowly without reaching the ground in 10 s.
    sim.command({0.0, 0.0, true});
    std::int64_t sink = 0;
    for (int k = 0; k < ticks; ++k) {
      const bb::SensorSample s = sim.sample();
      sink += s.enc_left;
      benchmark::DoNotOptimize(s);
      sim.advance(dt);
    }
    benchmark::DoNotOptimize(sink);
    simulated += ticks * dt;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulatorPlantAndSensors)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond);

}  // namespace
