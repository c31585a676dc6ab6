/// Cost per control step of handing a telemetry row to the writer: what the
/// control loop pays (target < 2 us). The writer thread drains to a real file.
#include "balancebot/io/telemetry_writer.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

namespace {

bb::TelemetryRow full_row(double t) {
  bb::TelemetryRow r;
  for (const auto& c : bb::kTelemetryColumns) r.*(c.member) = 0.123456789 * t + 1.0 / 3.0;
  r.t = t;
  return r;
}

void BM_AsyncWriterWrite(benchmark::State& state) {
  const std::string path = "/tmp/bb_telemetry_writer_bench.csv";
  bb::AsyncTelemetryWriter w(path, {.sync_to_disk = false, .overflow = bb::AsyncTelemetryOptions::Overflow::drop});
  double t = 0.0;
  std::size_t n = 0;
  for (auto _ : state) {
    w.write(full_row(t));
    t += 0.01;
    // A control loop writes one row per 10 ms, far below what the writer
    // drains; here rows come back to back, so let the writer catch up (untimed)
    // before the ring fills: every timed write() is then a real hand-over.
    if (++n % 4096 == 0) {
      state.PauseTiming();
      w.flush();
      state.ResumeTiming();
    }
  }
  w.close();
  state.counters["dropped"] = static_cast<double>(w.dropped_rows());
  state.counters["written"] = static_cast<double>(w.rows_written());
  std::remove(path.c_str());
}
BENCHMARK(BM_AsyncWriterWrite);

// The synchronous writer for comparison: formatting + stdio on the control path.
void BM_CsvWriterWrite(benchmark::State& state) {
  const std::string path = "/tmp/bb_telemetry_csv_bench.csv";
  bb::CsvTelemetryWriter w(path);
  double t = 0.0;
  for (auto _ : state) {
    w.write(full_row(t));
    t += 0.01;
  }
  w.close();
  std::remove(path.c_str());
}
BENCHMARK(BM_CsvWriterWrite);

}  // namespace
