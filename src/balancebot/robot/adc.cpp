#include "balancebot/robot/adc.hpp"

#include <fcntl.h>

#include <cerrno>

namespace bb {

IioVoltage::IioVoltage(const std::string& root, const AdcBoardParams& adc, const AdcInputParams& in, const std::string& name)
    : scale_(in.scale_v), offset_(in.offset_v), raw_max_(adc.raw_max) {
  const auto dev = find_iio_device(root, adc.iio_name);
  if (!dev)
    throw DeviceError(name, rooted(root, "/sys/bus/iio/devices/*/name") + " (no name starting with " + adc.iio_name + ")", ENOENT,
                      "is the ADC driver loaded (ti_am335x_adc) and the ADC enabled in the device tree? `cat /sys/bus/iio/devices/*/name` lists the names");
  file_.open_or_throw(*dev + "/in_voltage" + std::to_string(in.channel) + "_raw", O_RDONLY, name,
                      "check adc.*.channel and that the device tree enables that ADC channel");
  double v = 0.0;
  if (!read(v)) throw DeviceError(name, file_.path(), err_, "the ADC does not give a valid reading");
}

bool IioVoltage::read(double& volts) noexcept {
  std::int64_t raw = 0;
  if (!file_.read_int64(raw)) {
    err_ = file_.last_error();
    return false;
  }
  if (raw < 0 || raw > raw_max_) {
    err_ = ERANGE;
    return false;
  }
  volts = static_cast<double>(raw) * scale_ + offset_;
  return true;
}

}  // namespace bb
