#pragma once
/// @file adc.hpp
/// A voltage from the IIO ADC: DEV/in_voltageN_raw, where DEV is the IIO device
/// whose `name` starts with the board's adc.iio_name (iio:deviceN numbers follow
/// probe order, so they are not used). V = raw * scale_v + offset_v; a raw value
/// outside [0, raw_max] is a read error.

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/sysfs.hpp"

#include <string>

namespace bb {

class VoltageSensor {
 public:
  virtual ~VoltageSensor() = default;
  /// [V]; false on a read error (value unchanged).
  virtual bool read(double& volts) noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
};

class IioVoltage : public VoltageSensor {
 public:
  /// @throws DeviceError naming `name` (e.g. "battery voltage"), the path and errno text.
  IioVoltage(const std::string& root, const AdcBoardParams& adc, const AdcInputParams& input, const std::string& name);
  bool read(double& volts) noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return err_; }
  [[nodiscard]] const std::string& path() const { return file_.path(); }

 private:
  SysfsFile file_;
  double scale_, offset_;
  std::int64_t raw_max_;
  int err_ = 0;
};

}  // namespace bb
