#pragma once
/// @file fake_tree.hpp
/// A fake device tree for a board: the sysfs and /dev files its drivers open,
/// as plain files under a directory (the `--root` of hw-check and the tests),
/// laid out as the kernel lays them out (class entries are symlinks into
/// /sys/devices). Character devices (i2c-dev, gpiochip) are stand-in files:
/// the in-process fakes (FakeMpu, FakeGpio from make_fake_gpio) take their
/// place, since no plain file answers an ioctl.

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/fake_mpu.hpp"
#include "balancebot/robot/gpio.hpp"

#include <memory>
#include <string>

namespace bb {

struct FakeTreeOptions {
  std::string model = "TI AM335x BeagleBone Blue";
  /// Empty: one the board matches (fake_kernel_release).
  std::string kernel_release;
  bool kernel_imu_driver = false;  ///< the IMU's I2C device has a driver link (inv-mpu6050-i2c)
  double battery_v = 7.4;
  double dc_jack_v = 0.0;
  bool pinmux_debugfs = true;  ///< write the board's pinmux.pins_file, each pad in its mode (debugfs mounted, root)
};

/// A kernel release the board matches: 4.19.94-ti-r73 for a board of 4.x
/// kernels, else 5.10.168-ti-r73.
std::string fake_kernel_release(const Board& board);

/// Writes the tree for `board` under `dir` (created if missing), as a kernel
/// of `options.kernel_release` lays it out after boot: the PWM chips with no
/// channel exported (FakeKernel makes a channel's directory when it is
/// exported), the counters disabled with ceiling 0, the ADC's IIO name with
/// the platform suffix of a 5.x kernel (".0.auto").
/// @throws std::runtime_error on a file-system error.
void write_fake_tree(const Board& board, const std::string& dir, const FakeTreeOptions& options = {});

/// A FakeGpio holding every chip the board names; the buttons are pulled to
/// their released level. The IMU's data-ready line has no edges of its own:
/// a FakeMpu's INT pin wired to it makes them (make_fake_mpu with the gpio).
std::unique_ptr<FakeGpio> make_fake_gpio(const Board& board);

/// A FakeMpu (WHO_AM_I 0x71) streaming the robot standing still and upright at
/// its configured rate: body accel (0, 0, +g) rotated into the chip frame with
/// the board's rotation, zero rates, 25 degC (FakeMpu::hold_sample). With
/// `gpio`, its INT pin is wired to the board's imu.data_ready.gpio line there.
std::unique_ptr<FakeMpu> make_fake_mpu(const Board& board, FakeGpio* gpio = nullptr);

}  // namespace bb
