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

#include <functional>
#include <map>
#include <memory>
#include <optional>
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

/// In-memory lines for tests and rehearsal, as strict as the GPIO character
/// device (gpiolib-cdev, which libgpiod 1.6 requests lines through). Chips
/// exist once add_chip() named them; a line of an unknown chip is refused like
/// a missing /dev/gpiochipN, and a line that is already requested is refused
/// with EBUSY (gpiod_request_commit: FLAG_REQUESTED already set).
///
/// A line's physical level is what drives it: the value of an output request;
/// else an external driver (drive(): a chip's output pin wired to the line,
/// e.g. FakeMpu::connect_int); else its pull (set_pull(); default low: the
/// TB6612FNG's direction and standby inputs have internal pull-downs).
/// An edge event is recorded only for a level transition while the line is
/// requested for that edge (the edge interrupt is armed at the request), so a
/// line already at the active level when requested gives no edge. Destroying a
/// handle (GpioOut, GpioIn, GpioEdge: its process ended) releases the line: it
/// becomes an input again (gpio-omap's omap_gpio_free sets the direction to
/// input), its level follows its driver or pull, and its queued events go with
/// the request. A timeout of GpioEdge::wait() returns at once (no sleep),
/// unless the line's external driver takes the wait's time (on_wait).
class FakeGpio : public GpioProvider {
 public:
  struct Line {
    bool requested = false;
    bool output = false;
    bool level = false;        ///< physical level (after active_low); set by settle(), not directly
    bool active_low = false;
    bool pull_high = false;    ///< the level when nothing drives the line
    bool out_level = false;    ///< physical level an output request drives
    bool driven = false;       ///< an external driver holds the line at driven_level (when not an output)
    bool driven_level = false;
    std::optional<Edge> edge;  ///< the edge the line is requested for (a GpioEdge)
    int edges_pending = 0;     ///< edge events a GpioEdge::wait() will consume (the kernel's queue)
    bool fail = false;         ///< every operation on the line fails (EIO)
    int writes = 0;
    std::string consumer;
    /// The external driver's chance to change the level while a GpioEdge
    /// waits up to timeout_s with no event queued (a chip sampling on its own clock).
    std::function<void(double timeout_s)> on_wait;

    /// Sets `level` from the output, the external driver or the pull, and
    /// records an edge event when the transition is the requested one.
    void settle();
  };

  void add_chip(const std::string& chip, int lines = 32) { chips_[chip] = lines; }
  /// The line's state (created on first use).
  Line& line(const std::string& chip, int offset) { return *line_ptr(chip, offset); }
  /// The same, shared: a handle or an external driver keeps it past the FakeGpio.
  std::shared_ptr<Line> line_ptr(const std::string& chip, int offset);
  [[nodiscard]] bool active(const std::string& chip, int offset) {
    const Line& l = line(chip, offset);
    return l.level != l.active_low;
  }
  /// The line's pull (physical level when nothing drives it).
  void set_pull(const std::string& chip, int offset, bool high);
  /// An external driver holds the line at the physical `level` (edges as on a real pin).
  void drive(const std::string& chip, int offset, bool level);
  /// The external driver lets go: the level follows the pull.
  void release_drive(const std::string& chip, int offset);

  std::unique_ptr<GpioOut> output(const GpioRef& ref, bool initial_active, const std::string& consumer) override;
  std::unique_ptr<GpioIn> input(const GpioRef& ref, const std::string& consumer) override;
  std::unique_ptr<GpioEdge> edge(const GpioRef& ref, Edge edge, const std::string& consumer) override;

 private:
  std::shared_ptr<Line> request(const GpioRef& ref, const std::string& consumer);
  std::map<std::string, int> chips_;
  std::map<std::pair<std::string, int>, std::shared_ptr<Line>> lines_;
};

}  // namespace bb
