#pragma once
/// @file register_bus.hpp
/// A device's 8-bit register file, as the IMU driver sees it: the real one over
/// i2c-dev (I2C_SLAVE to claim the address, I2C_RDWR for a register write and
/// a repeated-start read in one transaction), and a register-level fake MPU
/// (fake_mpu.hpp) for tests and rehearsal.

#include "balancebot/robot/board.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace bb {

class RegisterBus {
 public:
  virtual ~RegisterBus() = default;
  /// Writes one register; false on an error (errno-style code in last_error()).
  virtual bool write_reg(std::uint8_t reg, std::uint8_t value) noexcept = 0;
  /// Reads `n` consecutive registers from `reg` in one transaction.
  virtual bool read_regs(std::uint8_t reg, std::uint8_t* out, std::size_t n) noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
  /// "/dev/i2c-2 address 0x68", for messages.
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// The kernel driver bound to the I2C device `sysfs_device` (its `driver` link),
/// or an empty string when none is.
std::string kernel_driver_of(const std::string& root, const std::string& sysfs_device);

/// Opens root + imu.i2c_device and claims imu.i2c_address.
/// @throws DeviceError when the device cannot be opened, or a kernel driver
///         (e.g. inv-mpu6050-i2c) holds the address: the message names the
///         driver and the command that unbinds it.
std::unique_ptr<RegisterBus> open_i2c_register_bus(const std::string& root, const ImuBoardParams& imu);

}  // namespace bb
