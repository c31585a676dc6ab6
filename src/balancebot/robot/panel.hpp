#pragma once
/// @file panel.hpp
/// The board's PAUSE and MODE buttons (GPIO inputs through GpioProvider) and
/// its red and green LEDs (the kernel's gpio-leds driver owns those lines, so
/// they are written through /sys/class/leds/NAME/brightness).

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/gpio.hpp"
#include "balancebot/robot/sysfs.hpp"

#include <memory>
#include <string>

namespace bb {

/// A push button, debounced: the level sampled by pressed() must stay the same
/// for `debounce_s` before the button's state follows it, so the bounces of a
/// contact (a few ms of 0/1 on press and release) count as nothing, and a press
/// as one change. (librobotcontrol debounces by re-reading the level a fixed
/// time after each edge; here the loop samples once per tick.)
class Button {
 public:
  /// @throws DeviceError
  Button(GpioProvider& gpio, const GpioRef& ref, const std::string& name, double debounce_s = 0.0)
      : in_(gpio.input(ref, "balancebot " + name)), debounce_s_(debounce_s) {}
  /// The level now, not debounced (a one-off check: hw-check): 1 pressed, 0
  /// released, -1 on an error.
  int pressed() noexcept { return in_->get(); }
  /// Samples the level and returns the debounced state at time `now_s` (any
  /// monotonic clock, the same every call): 1 pressed, 0 released; -1 until the
  /// first level has been steady for the debounce time, and on a read error
  /// (which restarts the debounce).
  int state(double now_s) noexcept;

 private:
  std::unique_ptr<GpioIn> in_;
  double debounce_s_;
  int candidate_ = -1;     ///< the last level read
  double since_s_ = 0.0;   ///< when it was first read
  int state_ = -1;         ///< the debounced state
};

class Led {
 public:
  virtual ~Led() = default;
  virtual bool set(bool on) noexcept = 0;
};

class SysfsLed : public Led {
 public:
  /// @throws DeviceError naming the LED, root + dir + "/brightness" and errno text.
  SysfsLed(const std::string& root, const std::string& dir, const std::string& name);
  bool set(bool on) noexcept override;

 private:
  SysfsFile brightness_;
  int state_ = -1;
};

}  // namespace bb
