#pragma once
/// @file progress.hpp
/// The progress line of long work (docs/commands.md, "Progress"): one line on
/// stderr, rewritten in place with '\r' at most five times a second, erased
/// when the work ends. Shown only when stderr is a terminal and --quiet is not
/// given, so pipes, logs and tests see nothing of it.

#include "balancebot/control/safety.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/io/telemetry.hpp"

#include <chrono>
#include <cstdio>
#include <string>

#include <unistd.h>

namespace bb::app {

class ProgressLine {
 public:
  /// `enabled` false: every call does nothing. Use ProgressLine::on_terminal(quiet).
  explicit ProgressLine(bool enabled) : enabled_(enabled), start_(Clock::now()) {}
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  ~ProgressLine() { finish(); }

  /// Enabled when stderr is a terminal and not `quiet`.
  static bool on_terminal(bool quiet) { return !quiet && ::isatty(STDERR_FILENO) == 1; }

  [[nodiscard]] bool enabled() const { return enabled_; }
  /// Seconds of wall clock since construction.
  [[nodiscard]] double elapsed_s() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  /// True when a new line is due (enabled and >= 0.2 s since the last one).
  /// Call it before building the text, so the text costs nothing between updates.
  bool due() {
    if (!enabled_) return false;
    const auto now = Clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(200)) return false;
    last_ = now;
    return true;
  }

  /// Replaces the line with `text` (call when due()).
  void show(const std::string& text) {
    if (!enabled_) return;
    // \r, the text, then erase to the end of the line (a shorter text leaves nothing behind).
    std::fprintf(stderr, "\r%s\033[K", text.c_str());
    std::fflush(stderr);
    shown_ = true;
  }

  /// Erases the line even if this object did not show it: a child process
  /// that drew it on the same terminal has ended (`run`'s control process).
  void clear() {
    if (!enabled_) return;
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    shown_ = false;
  }

  /// Erases the line (once); the cursor is back at the start of an empty line.
  void finish() {
    if (!enabled_ || !shown_) return;
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    shown_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool enabled_ = false;
  bool shown_ = false;
  Clock::time_point start_, last_{};
};

/// "1:05" for 65 s, "12 s" below a minute; "?" if not finite.
inline std::string duration_text(double s) {
  if (!(s >= 0.0) || s > 1e7) return "?";
  char buf[32];
  const long n = static_cast<long>(s + 0.5);
  if (n < 60)
    std::snprintf(buf, sizeof buf, "%ld s", n);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", n / 60, n % 60);
  return buf;
}

/// The status of a paced loop (`sim --realtime`, `run`): "t = 12.3 s, armed
/// (none), theta = 0.0012 rad", the safety state and its last reason decoded.
inline std::string loop_status_text(const TelemetryRow& row) {
  return "t = " + fixed_text(row.t, 1) + " s, " + std::string(to_string(static_cast<SafetyMode>(static_cast<int>(row.mode)))) + " (" +
         to_string(static_cast<SafetyReason>(static_cast<int>(row.reason))) + "), theta = " + num_text(row.theta, 3) + " rad";
}

}  // namespace bb::app
