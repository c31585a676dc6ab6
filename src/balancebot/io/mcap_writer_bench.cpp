/// The MCAP export's cost: a minute of telemetry (6000 rows at 100 Hz, every
/// column, two pose topics, /tf and /log) written with zstd-compressed and
/// with uncompressed chunks, and read back (balancebot report FILE.mcap).
/// Counters: bytes of the file, rows per second.
#include "balancebot/io/mcap_reader.hpp"
#include "balancebot/io/telemetry_mcap.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

bb::TelemetryLog minute_of_telemetry() {
  bb::TelemetryLog log;
  for (const auto& c : bb::kTelemetryColumns) log.columns.emplace_back(c.name);
  for (int i = 0; i < 6000; ++i) {
    bb::TelemetryRow r;
    const double t = 0.01 * i;
    std::size_t k = 0;
    for (const auto& c : bb::kTelemetryColumns) r.*(c.member) = 0.01 * std::sin(0.7 * t + static_cast<double>(k++)) + 1e-3 * (i % 7);
    r.t = t;
    r.mode = i < 150 ? 0 : 2;
    r.reason = i < 150 ? 0 : 3;
    log.rows.push_back(r);
  }
  return log;
}

bb::McapExportOptions options(bb::McapCompression compression) {
  bb::McapExportOptions o;
  o.compression = compression;
  o.metadata["balancebot"] = {{"seed", "1"}};
  o.attachments.push_back({"config.yaml", "application/yaml", std::string(20000, 'c')});
  o.log.push_back({0, bb::McapLogLevel::info, "safety", "disarmed: startup"});
  o.log.push_back({1'500'000'000, bb::McapLogLevel::info, "safety", "disarmed -> armed: arm_command"});
  o.body_height_m = 0.04;
  return o;
}

void BM_McapExport(benchmark::State& state) {
  const auto compression = state.range(0) ? bb::McapCompression::zstd : bb::McapCompression::none;
  static const bb::TelemetryLog log = minute_of_telemetry();
  const std::string path = "/tmp/bb_mcap_bench_" + std::string(bb::to_string(compression)) + ".mcap";
  const auto o = options(compression);
  for (auto _ : state) benchmark::DoNotOptimize(bb::write_telemetry_mcap(log, path, o));
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(log.rows.size()) * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate);
  std::remove(path.c_str());
}
BENCHMARK(BM_McapExport)->Arg(1)->Arg(0)->ArgName("zstd")->Unit(benchmark::kMillisecond);

void BM_McapRead(benchmark::State& state) {
  const auto compression = state.range(0) ? bb::McapCompression::zstd : bb::McapCompression::none;
  static const bb::TelemetryLog log = minute_of_telemetry();
  const std::string path = "/tmp/bb_mcap_read_bench_" + std::string(bb::to_string(compression)) + ".mcap";
  (void)bb::write_telemetry_mcap(log, path, options(compression));
  for (auto _ : state) benchmark::DoNotOptimize(bb::telemetry_from_mcap(bb::read_mcap(path), path));
  state.counters["rows/s"] = benchmark::Counter(static_cast<double>(log.rows.size()) * static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate);
  std::remove(path.c_str());
}
BENCHMARK(BM_McapRead)->Arg(1)->Arg(0)->ArgName("zstd")->Unit(benchmark::kMillisecond);

}  // namespace
