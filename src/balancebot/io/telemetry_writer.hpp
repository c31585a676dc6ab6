#pragma once
/// @file telemetry_writer.hpp
/// Telemetry that survives a crash without slowing the control loop.
///
/// AsyncTelemetryWriter is a TelemetrySink whose write() only copies the row
/// into a preallocated single-producer/single-consumer ring (SpscRing): no
/// allocation, no lock, no system call, no wait. A writer thread drains the
/// ring, formats CSV rows exactly as CsvTelemetryWriter does (same bytes), and
/// every `flush_period_s` of wall-clock time hands the data to the kernel
/// (fflush) and, with `sync_to_disk`, to the disk (fdatasync).
///
/// What survives a crash (SIGKILL, abort, power loss with sync_to_disk): every
/// row written more than flush_period_s + one writer poll (2 ms) before the
/// crash, as complete lines; the file may end in one partial line, which
/// read_telemetry_csv() reports and skips. With the default 0.25 s, at most the
/// last ~0.25 s of rows are lost in a process crash.
///
/// When the ring is full (the disk stalls longer than capacity_rows ticks) the
/// policy decides: `drop` (the default, for real-time loops) discards the row
/// and counts it (dropped_rows()); `wait` makes write() wait for room, for
/// producers that are not real-time, such as the simulator running faster than
/// real time, where every row must be kept.

#include "balancebot/io/spsc_ring.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace bb {

struct AsyncTelemetryOptions {
  enum class Overflow { drop, wait };
  std::size_t capacity_rows = 8192;  ///< ring size (rounded up to a power of two); 8192 rows = 82 s at 100 Hz
  double flush_period_s = 0.25;      ///< wall-clock period of fflush (+ fdatasync); must be in (0, 1]
  bool sync_to_disk = true;          ///< also fdatasync at each periodic flush
  Overflow overflow = Overflow::drop;
};

class AsyncTelemetryWriter final : public TelemetrySink {
 public:
  /// Creates `path` (header row written at once) and starts the writer thread.
  /// @throws std::runtime_error if the file cannot be created.
  /// @throws std::invalid_argument for options out of range.
  explicit AsyncTelemetryWriter(const std::string& path, AsyncTelemetryOptions options = {});
  /// Closes like close(), swallowing errors.
  ~AsyncTelemetryWriter() override;
  AsyncTelemetryWriter(const AsyncTelemetryWriter&) = delete;
  AsyncTelemetryWriter& operator=(const AsyncTelemetryWriter&) = delete;

  /// Real-time safe with Overflow::drop: copies the row into the ring or counts a drop.
  void write(const TelemetryRow& row) override;
  /// Waits until every row written before the call is in the file and flushed
  /// (fflush, and fdatasync with sync_to_disk). Not for the control path.
  void flush() override;
  /// Drains the ring, stops the thread and closes the file.
  /// @throws std::runtime_error if any write to the file failed.
  void close() override;

  [[nodiscard]] std::uint64_t dropped_rows() const { return dropped_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t rows_written() const { return written_.load(std::memory_order_relaxed); }

 private:
  void run();
  void flush_file(bool sync);

  std::string path_;
  AsyncTelemetryOptions options_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<char[]> file_buffer_;  ///< the file's stdio buffer (setvbuf), freed after fclose
  SpscRing<TelemetryRow> ring_;
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> flush_requested_{0};
  std::atomic<std::uint64_t> flush_done_{0};
  std::atomic<bool> stop_{false};
  std::mutex error_mutex_;
  std::string error_;  // first write error, guarded by error_mutex_
  std::thread thread_;
  bool closed_ = false;
};

}  // namespace bb
