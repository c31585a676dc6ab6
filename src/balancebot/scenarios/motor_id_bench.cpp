/// Cost of identifying one motor from the default simulated bench run
/// (scenario motor-test: 153 000 rows at 1 kHz, 12 steps, 10 levels), and of
/// extracting the period from a 60 s bifilar gyro trace.
#include "balancebot/analysis/bifilar.hpp"
#include "balancebot/analysis/motor_id.hpp"
#include "balancebot/scenarios/bench.hpp"

#include <benchmark/benchmark.h>

namespace {

void BM_IdentifyMotor(benchmark::State& state) {
  const bb::Config plant;
  bb::SimRandom rng(1);
  const bb::MotorLog log = bb::simulate_motor_bench(plant, 0, rng, 1e9);
  bb::MotorIdOptions opt;
  opt.resistance_ohm = plant.motors.left.resistance_ohm;
  for (auto _ : state) benchmark::DoNotOptimize(bb::identify_motor(log, opt));
  state.counters["rows"] = static_cast<double>(log.size());
}
BENCHMARK(BM_IdentifyMotor)->Unit(benchmark::kMillisecond);

void BM_BifilarTrace(benchmark::State& state) {
  const bb::Config plant;
  bb::SimRandom rng(1);
  const bb::BifilarBenchRun run = bb::simulate_bifilar_bench(plant, rng, 60.0);
  for (auto _ : state) benchmark::DoNotOptimize(bb::fit_bifilar_trace(run.t_s, run.gyro_radps));
  state.counters["rows"] = static_cast<double>(run.t_s.size());
}
BENCHMARK(BM_BifilarTrace)->Unit(benchmark::kMillisecond);

}  // namespace
