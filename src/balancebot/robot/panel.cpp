#include "balancebot/robot/panel.hpp"

#include <fcntl.h>

namespace bb {

int Button::state(double now_s) noexcept {
  const int level = pressed();
  if (level < 0) {
    candidate_ = state_ = -1;
    return -1;
  }
  if (level != candidate_) {
    candidate_ = level;
    since_s_ = now_s;
  }
  if (now_s - since_s_ >= debounce_s_ - 1e-9) state_ = candidate_;
  return state_;
}

SysfsLed::SysfsLed(const std::string& root, const std::string& dir, const std::string& name) {
  brightness_.open_or_throw(rooted(root, dir) + "/brightness", O_WRONLY, name,
                            "check leds.* (ls /sys/class/leds) and run as root");
  if (!set(false)) throw DeviceError(name, brightness_.path(), brightness_.last_error(), "cannot switch the LED off");
}

bool SysfsLed::set(bool on) noexcept {
  if (state_ == (on ? 1 : 0)) return true;
  if (!brightness_.write_text(on ? "1" : "0")) {
    state_ = -1;
    return false;
  }
  state_ = on ? 1 : 0;
  return true;
}

}  // namespace bb
