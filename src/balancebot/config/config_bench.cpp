// Loading a configuration: the seed robot's YAML (the parsed tree is cached,
// as when a sweep loads it run after run) with one --set override that differs
// each time (so the loaded Config is never a cache hit), read and checked key
// by key.
#include "balancebot/config/config.hpp"

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

namespace {

void BM_LoadSeedConfigWithOneOverride(benchmark::State& state) {
  const std::string text = bb::dump_config_yaml(bb::Config{});
  int i = 0;
  for (auto _ : state) {
    const std::vector<std::string> sets{"robot.body_mass_kg=" + std::to_string(1.0 + 1e-6 * (i++ % 100000))};
    benchmark::DoNotOptimize(bb::load_config_text(text, "<bench>", sets));
  }
}
BENCHMARK(BM_LoadSeedConfigWithOneOverride);

}  // namespace
