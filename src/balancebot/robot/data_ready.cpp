#include "balancebot/robot/data_ready.hpp"

#include <cerrno>
#include <cmath>

namespace bb {

namespace {
constexpr std::int64_t kNs = 1'000'000'000;
std::int64_t to_ns(const timespec& t) { return static_cast<std::int64_t>(t.tv_sec) * kNs + t.tv_nsec; }
timespec from_ns(std::int64_t ns) {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / kNs);
  t.tv_nsec = static_cast<long>(ns % kNs);
  return t;
}
}  // namespace

DataReady::Result GpioDataReady::wait() noexcept {
  const int r = edge_->wait(timeout_s_);
  if (r > 0) return Result::ready;
  return r == 0 ? Result::timeout : Result::error;
}

TimerDataReady::TimerDataReady(double period_s) : period_ns_(static_cast<std::int64_t>(std::llround(period_s * 1e9))) {}

DataReady::Result TimerDataReady::wait() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  if (!started_) {
    started_ = true;
    next_ = now;  // tick 0 is now
    return Result::ready;
  }
  std::int64_t next = to_ns(next_) + period_ns_;
  if (next <= to_ns(now)) {
    ++overruns_;
    // Skip the deadlines already missed instead of firing a burst of ticks.
    const std::int64_t missed = (to_ns(now) - next) / period_ns_ + 1;
    next += missed * period_ns_;
  }
  next_ = from_ns(next);
  int r;
  do {
    r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr);
  } while (r == EINTR);
  if (r != 0) {
    err_ = r;
    return Result::error;
  }
  return Result::ready;
}

}  // namespace bb
