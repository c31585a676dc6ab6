/// Report generation for a 10-minute run at 100 Hz (60 000 rows, every column
/// filled): reading telemetry.csv back and rendering report.html, as
/// `balancebot report DIR` does.
#include "balancebot/report/report.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>

namespace {

constexpr int kRows = 60'000;

bb::TelemetryLog ten_minute_log() {
  bb::TelemetryLog log;
  for (const auto& c : bb::kTelemetryColumns) log.columns.emplace_back(c.name);
  log.rows.resize(kRows);
  for (int i = 0; i < kRows; ++i) {
    int k = 0;
    for (const auto& c : bb::kTelemetryColumns) log.rows[static_cast<std::size_t>(i)].*(c.member) = std::sin(0.001 * i + k++);
    log.rows[static_cast<std::size_t>(i)].t = 0.01 * i;
  }
  return log;
}

void BM_RenderReport10min(benchmark::State& state) {
  bb::ReportRun run;
  run.label = "10 min";
  run.log = ten_minute_log();
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string html = bb::render_report_html({run}, "bench");
    bytes = html.size();
    benchmark::DoNotOptimize(html.data());
  }
  state.counters["html_MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_RenderReport10min)->Unit(benchmark::kMillisecond);

void BM_ReadCsvAndWriteReport10min(benchmark::State& state) {
  const std::string csv = "/tmp/bb_report_bench_telemetry.csv", html = "/tmp/bb_report_bench.html";
  {
    bb::CsvTelemetryWriter w(csv);
    for (const auto& r : ten_minute_log().rows) w.write(r);
    w.close();
  }
  for (auto _ : state) {
    bb::ReportRun run;
    run.label = "10 min";
    run.log = bb::read_telemetry_csv(csv);
    bb::write_report_html(html, {run}, "bench");
  }
  std::remove(csv.c_str());
  std::remove(html.c_str());
}
BENCHMARK(BM_ReadCsvAndWriteReport10min)->Unit(benchmark::kMillisecond);

}  // namespace
