#include "balancebot/control/design_plots.hpp"

#include <benchmark/benchmark.h>

namespace {

/// The data of the design plots for the seed robot (each run's report computes them once).
void BM_DesignPlotsSeedRobot(benchmark::State& state) {
  const bb::ControllerConfig cfg;
  const bb::DesignResult d = bb::design(cfg);
  for (auto _ : state) {
    bb::DesignPlots p = bb::design_plots(cfg, d);
    benchmark::DoNotOptimize(&p);
  }
}
BENCHMARK(BM_DesignPlotsSeedRobot)->Unit(benchmark::kMillisecond);

}  // namespace
