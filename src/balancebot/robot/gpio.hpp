#pragma once
/// @file gpio.hpp
/// GPIO lines as the drivers use them: outputs (motor direction, standby),
/// inputs (buttons) and edge events (IMU data-ready). The real provider talks
/// to the GPIO character device through libgpiod 1.6 (Debian 12's libgpiod-dev;
/// its v1 API: gpiod_chip_open, gpiod_line_request_*, gpiod_line_event_wait /
/// _read); FakeGpio keeps the lines in memory for tests.
///
/// Values are logical: set(true) drives the line active, which is low for a
/// GpioRef with active_low.

#include "balancebot/robot/board.hpp"

#include <map>
#include <memory>
#include <string>
#include <utility>

namespace bb {

class GpioOut {
 public:
  virtual ~GpioOut() = default;
  /// Drives the line; false on an error.
  virtual bool set(bool active) noexcept = 0;
};

class GpioIn {
 public:
  virtual ~GpioIn() = default;
  /// 1 active, 0 inactive, -1 on an error.
  virtual int get() noexcept = 0;
};

class GpioEdge {
 public:
  virtual ~GpioEdge() = default;
  /// Waits up to `timeout_s` for the requested edge and consumes it.
  /// @return 1 on an edge, 0 on a timeout, -1 on an error (errno-style code in last_error()).
  virtual int wait(double timeout_s) noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
};

/// Opens lines; each call throws DeviceError naming the chip, line and errno
/// text when the line cannot be had (missing chip, busy line, permission).
class GpioProvider {
 public:
  virtual ~GpioProvider() = default;
  virtual std::unique_ptr<GpioOut> output(const GpioRef& ref, bool initial_active, const std::string& consumer) = 0;
  virtual std::unique_ptr<GpioIn> input(const GpioRef& ref, const std::string& consumer) = 0;
  virtual std::unique_ptr<GpioEdge> edge(const GpioRef& ref, Edge edge, const std::string& consumer) = 0;
};

/// libgpiod on root/dev/gpiochip*. A chip is found by its controller's device
/// name through root/sys/bus/gpio/devices/gpiochipN (link target), by
/// "gpiochipN", or else by its label.
std::unique_ptr<GpioProvider> make_libgpiod_provider(const std::string& root);

/// In-memory lines for tests and rehearsal. Chips exist once add_chip() named
/// them; a line of an unknown chip is refused like a missing /dev/gpiochipN.
class FakeGpio : public GpioProvider {
 public:
  struct Line {
    bool requested = false;
    bool output = false;
    bool level = false;        ///< physical level (after active_low)
    bool active_low = false;
    int edges_pending = 0;     ///< edges a GpioEdge::wait() will consume
    bool auto_edge = false;    ///< every wait() sees an edge at once
    bool fail = false;         ///< every operation on the line fails (EIO)
    int writes = 0;
    std::string consumer;
  };

  void add_chip(const std::string& chip, int lines = 32) { chips_[chip] = lines; }
  /// The line's state (created on first use).
  Line& line(const std::string& chip, int offset) { return lines_[{chip, offset}]; }
  [[nodiscard]] bool active(const std::string& chip, int offset) {
    const Line& l = line(chip, offset);
    return l.level != l.active_low;
  }

  std::unique_ptr<GpioOut> output(const GpioRef& ref, bool initial_active, const std::string& consumer) override;
  std::unique_ptr<GpioIn> input(const GpioRef& ref, const std::string& consumer) override;
  std::unique_ptr<GpioEdge> edge(const GpioRef& ref, Edge edge, const std::string& consumer) override;

 private:
  Line& request(const GpioRef& ref, const std::string& consumer);
  std::map<std::string, int> chips_;
  std::map<std::pair<std::string, int>, Line> lines_;
};

}  // namespace bb
