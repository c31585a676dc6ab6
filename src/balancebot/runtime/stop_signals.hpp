#pragma once
/// @file stop_signals.hpp
/// Ending a run on a signal, the same for every command that runs the tick
/// loop (`sim`, `run`'s control process): while a StopOnSignals lives, each of
/// its signals sets one process-wide flag instead of its default action; the
/// loop reads it through RuntimeOptions::stop and ends at its next tick, so
/// the run still writes its rows, its summary and its report. The handlers
/// that were there before come back when it goes.

#include <atomic>
#include <initializer_list>
#include <csignal>
#include <utility>
#include <vector>

namespace bb {

/// The flag every StopOnSignals sets (set once, never cleared: a process runs
/// one loop); what RuntimeOptions::stop points at.
const std::atomic<bool>& signal_stop_flag() noexcept;

class StopOnSignals {
 public:
  explicit StopOnSignals(std::initializer_list<int> signals);
  ~StopOnSignals();
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  std::vector<std::pair<int, struct sigaction>> previous_;
};

}  // namespace bb
