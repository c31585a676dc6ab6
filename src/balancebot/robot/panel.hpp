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

class Button {
 public:
  /// @throws DeviceError
  Button(GpioProvider& gpio, const GpioRef& ref, const std::string& name) : in_(gpio.input(ref, "balancebot " + name)) {}
  /// 1 pressed, 0 released, -1 on an error.
  int pressed() noexcept { return in_->get(); }

 private:
  std::unique_ptr<GpioIn> in_;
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
