#pragma once
/// @file hw_check.hpp
/// `balancebot hw-check`: opens each device of a board on its own (one missing
/// device does not hide the others) and reports one line per device: ok with a
/// live reading, or what is missing or misconfigured with the path, errno text
/// and what to try. The motor test spins each wheel at low duty and checks
/// that its encoder moved the configured way, and that the other did not.
/// With the board's pinmux section it also reads the pad modes from debugfs.

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/gpio.hpp"
#include "balancebot/robot/register_bus.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace bb {

struct HwCheckOptions {
  double rate_hz = 100.0;           ///< IMU sample rate (the control rate)
  bool motors = false;              ///< run the motor test
  double duty = 0.2;                ///< motor test duty
  double spin_s = 0.5;              ///< motor test duration per wheel [s]
  int min_counts = 20;              ///< movement that counts as "moved"
  int motor_polarity[2] = {1, 1};   ///< robot configuration motors.{left,right}.motor_polarity
  int encoder_polarity[2] = {1, 1}; ///< robot configuration motors.{left,right}.encoder_polarity
};

struct HwCheckLine {
  std::string device;  ///< "imu", "encoder_left", "motor_test_left", ...
  bool ok = false;
  std::string text;    ///< the reading, or the problem and what to try
};

struct HwCheckResult {
  std::vector<HwCheckLine> lines;
  [[nodiscard]] bool all_ok() const {
    for (const auto& l : lines)
      if (!l.ok) return false;
    return true;
  }
};

/// How the check reaches the I2C bus: null = open i2c-dev; otherwise the
/// function returns the bus to use (a FakeMpu).
using BusFactory = std::function<std::unique_ptr<RegisterBus>()>;

/// Address -> value of each pad in the text of a pinctrl-single debugfs `pins`
/// file: lines "pin N (NAME) ADDRESS VALUE pinctrl-single", with a GPIO
/// column ("0:? ", "21:gpio-96-127 ") between NAME and ADDRESS on newer kernels.
std::map<std::uint64_t, std::uint32_t> parse_pinctrl_pins(const std::string& text);

HwCheckResult run_hw_check(const Board& board, const std::string& root, GpioProvider& gpio, const BusFactory& bus,
                           const HwCheckOptions& options);

}  // namespace bb
