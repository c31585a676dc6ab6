#pragma once
/// @file telemetry_tap.hpp
/// A telemetry sink between the tick loop and its real sink that offers the
/// newest row to one other thread, for a status line or any slow reader that
/// must never hold the loop up.
///
/// write() passes the row on to the inner sink, then copies it into a small
/// single-producer/single-consumer ring (io/spsc_ring.hpp): no allocation, no
/// lock, no wait in the loop. A full ring drops the copy (counted); the reader
/// only ever wants the newest row, which the next tick offers again.

#include "balancebot/io/spsc_ring.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace bb {

class LatestRowTap final : public TelemetrySink {
 public:
  /// @param inner where every row goes (may be null: the rows only reach the reader)
  /// @param ring rows held between two reads (rounded up to a power of two)
  explicit LatestRowTap(TelemetrySink* inner = nullptr, std::size_t ring = 32) : inner_(inner), ring_(ring) {}

  /// Sets the inner sink; only before the first write().
  void set_inner(TelemetrySink* inner) { inner_ = inner; }

  void write(const TelemetryRow& row) override {
    if (inner_ != nullptr) inner_->write(row);
    if (!ring_.try_push(row)) dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  void flush() override {
    if (inner_ != nullptr) inner_->flush();
  }
  void close() override {
    if (inner_ != nullptr) inner_->close();
  }

  /// The reader (one thread): the newest row written since the last call,
  /// into `out`; false, and `out` unchanged, when nothing was written since.
  bool take_newest(TelemetryRow& out) {
    bool any = false;
    while (ring_.try_pop(out)) any = true;
    return any;
  }

  /// Copies dropped because the reader had not taken the earlier ones.
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  TelemetrySink* inner_;
  SpscRing<TelemetryRow> ring_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace bb
