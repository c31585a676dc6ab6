#include "balancebot/runtime/stop_signals.hpp"

namespace bb {

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

extern "C" void on_stop_signal(int) { g_stop.store(true, std::memory_order_relaxed); }

}  // namespace

const std::atomic<bool>& signal_stop_flag() noexcept { return g_stop; }

StopOnSignals::StopOnSignals(std::initializer_list<int> signals) {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (const int sig : signals) {
    struct sigaction old {};
    ::sigaction(sig, &sa, &old);
    previous_.emplace_back(sig, old);
  }
}

StopOnSignals::~StopOnSignals() {
  for (const auto& [sig, old] : previous_) ::sigaction(sig, &old, nullptr);
}

}  // namespace bb
