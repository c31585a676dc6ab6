#pragma once
/// @file mpu.hpp
/// The MPU-9250 / MPU-9255 / MPU-6500 accelerometer and gyro, over a
/// RegisterBus. Register addresses and bit fields: MPU-9250 Register Map
/// RM-MPU-9250A-00 rev 1.4 (the same in librobotcontrol's mpu_defs.h); WHO_AM_I
/// values: the kernel's inv_mpu6050 driver (inv_mpu_iio.h).
///
/// Set-up (Mpu9250 constructor): WHO_AM_I check, device reset (PWR_MGMT_1
/// H_RESET, then Options::reset_wait_s: the chip does not answer during its
/// start-up, 11 ms typical, 100 ms max), clock from the gyro PLL, full-scale
/// ranges, the same digital low-pass on gyro (CONFIG) and accelerometer
/// (ACCEL_CONFIG_2), the sample-rate divider SMPLRT_DIV = 1000 Hz / rate - 1
/// (the internal rate is 1 kHz with the low-pass on), the INT pin (active-low
/// for a falling edge, latched until any read) and the RAW_RDY interrupt;
/// every configuration register is read back; last, one read of INT_STATUS,
/// which releases an INT latched by a sample during the set-up.
///
/// The data-ready line must be requested before the constructor runs (the
/// order of librobotcontrol's mpu.c: rc_gpio_init_event before __reset_mpu):
/// a latched INT asserted before the line is requested makes no edge the line
/// sees, and while it stays asserted later samples make none either.
///
/// read(): one I2C transaction of 15 registers from INT_STATUS (0x3A): the
/// status byte, then the 14-byte block accel x,y,z, temperature, gyro x,y,z
/// (big-endian int16 each). RAW_DATA_RDY clear means no new sample since the
/// last read (stale). Converted to SI and rotated into the body frame:
///   accel [m/s^2] = raw * range_g * 9.80665 / 32768,
///   gyro [rad/s]  = raw * range_dps / 32768 * pi / 180,
///   temp [degC]   = raw / 333.87 + 21,
///   v_body = R v_chip (board imu.rotation).

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/register_bus.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>

namespace bb {

namespace mpu_reg {
inline constexpr std::uint8_t kSmplrtDiv = 0x19;
inline constexpr std::uint8_t kConfig = 0x1A;
inline constexpr std::uint8_t kGyroConfig = 0x1B;
inline constexpr std::uint8_t kAccelConfig = 0x1C;
inline constexpr std::uint8_t kAccelConfig2 = 0x1D;
inline constexpr std::uint8_t kIntPinCfg = 0x37;
inline constexpr std::uint8_t kIntEnable = 0x38;
inline constexpr std::uint8_t kIntStatus = 0x3A;
inline constexpr std::uint8_t kAccelXoutH = 0x3B;
inline constexpr std::uint8_t kPwrMgmt1 = 0x6B;
inline constexpr std::uint8_t kPwrMgmt2 = 0x6C;
inline constexpr std::uint8_t kWhoAmI = 0x75;

inline constexpr std::uint8_t kHReset = 0x80;        // PWR_MGMT_1
inline constexpr std::uint8_t kSleep = 0x40;         // PWR_MGMT_1
inline constexpr std::uint8_t kClkPll = 0x01;        // PWR_MGMT_1 CLKSEL: best available (PLL)
inline constexpr std::uint8_t kActlLow = 0x80;       // INT_PIN_CFG
inline constexpr std::uint8_t kIntOpenDrain = 0x40;  // INT_PIN_CFG OPEN
inline constexpr std::uint8_t kLatchInt = 0x20;      // INT_PIN_CFG
inline constexpr std::uint8_t kAnyReadClear = 0x10;  // INT_PIN_CFG
inline constexpr std::uint8_t kRawRdyEn = 0x01;      // INT_ENABLE
inline constexpr std::uint8_t kRawDataRdy = 0x01;    // INT_STATUS

inline constexpr std::uint8_t kWhoAmI9250 = 0x71;
inline constexpr std::uint8_t kWhoAmI9255 = 0x73;
inline constexpr std::uint8_t kWhoAmI6500 = 0x70;

inline constexpr double kTempSensitivity = 333.87;  // LSB / degC
inline constexpr double kTempOffsetC = 21.0;
inline constexpr double kStandardGravity = 9.80665;  // m/s^2
}  // namespace mpu_reg

/// 3-bit DLPF_CFG / A_DLPF_CFG code for a bandwidth of 184, 92, 41, 20, 10 or 5 Hz.
/// @throws std::invalid_argument for another value.
std::uint8_t mpu_dlpf_code(int dlpf_hz);
/// FS_SEL (bits 4:3) for a gyro range of 250..2000 deg/s or an accel range of 2..16 g.
std::uint8_t mpu_gyro_fs_code(int range_dps);
std::uint8_t mpu_accel_fs_code(int range_g);
/// SMPLRT_DIV for `rate_hz` = 1000 / (1 + div).
/// @throws std::invalid_argument unless 1000 / rate_hz - 1 is an integer in [0, 255].
std::uint8_t mpu_rate_divider(double rate_hz);

struct ImuSample {
  std::array<double, 3> accel_mps2{};  ///< body frame
  std::array<double, 3> gyro_radps{};  ///< body frame
  double temp_c = 0.0;
  bool fresh = false;                  ///< RAW_DATA_RDY was set: a new sample since the last read
};

/// What the backend reads the IMU through (a fake can stand in).
class Imu {
 public:
  virtual ~Imu() = default;
  /// One sample; false on a bus error (the sample is left unchanged).
  virtual bool read(ImuSample& out) noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

class Mpu9250 : public Imu {
 public:
  struct Options {
    double rate_hz = 100.0;        ///< sample rate (the control rate)
    bool data_ready_interrupt = true;
    double reset_wait_s = 0.1;     ///< wait after H_RESET (the start-up: 11 ms typical, 100 ms max)
  };
  /// Identifies and configures the chip (request the data-ready line first: see the file comment).
  /// @throws DeviceError (bus error, wrong WHO_AM_I, a register that does not read back)
  /// @throws std::invalid_argument for a rate or setting the chip cannot do
  Mpu9250(RegisterBus& bus, const ImuBoardParams& params, const Options& options);

  bool read(ImuSample& out) noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return bus_.last_error(); }
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::uint8_t who_am_i() const { return who_am_i_; }
  /// Puts the chip to sleep (PWR_MGMT_1 SLEEP); best effort.
  void power_off() noexcept;

 private:
  void write_checked(std::uint8_t reg, std::uint8_t value, bool verify);
  RegisterBus& bus_;
  Eigen::Matrix3d rotation_;
  double accel_scale_ = 0.0;  // m/s^2 per LSB
  double gyro_scale_ = 0.0;   // rad/s per LSB
  std::uint8_t who_am_i_ = 0;
};

}  // namespace bb
