#include "balancebot/robot/encoder.hpp"

#include <fcntl.h>

#include <cerrno>

namespace bb {

std::optional<std::string> resolve_encoder_dir(const std::string& root, const EncoderBoardParams& p) {
  if (p.interface == EncoderInterface::eqep || (!p.path.empty() && p.path.front() == '/')) {
    const std::string d = rooted(root, p.path);
    if (path_exists(d)) return d;
    return std::nullopt;
  }
  return resolve_class_device(root, "/sys/bus/counter/devices", "counter", p.path);
}

SysfsEncoder::SysfsEncoder(const std::string& root, const EncoderBoardParams& p, const std::string& name)
    : interface_(p.interface), sign_(p.sign), name_(name) {
  const bool eqep = p.interface == EncoderInterface::eqep;
  const auto dir = resolve_encoder_dir(root, p);
  if (!dir)
    throw DeviceError(name, eqep ? rooted(root, p.path) : rooted(root, "/sys/bus/counter/devices") + " (device " + p.path + ")", ENOENT,
                      eqep ? "the tieqep driver is not loaded or this is not a 4.x-ti kernel: try the counter interface (bbblue-5x)"
                           : "no counter device for it: is ti_eqep loaded (lsmod) and eQEP enabled in the device tree? "
                             "On a 4.x-ti kernel use interface eqep (bbblue-4x-ti)");
  dir_ = *dir;
  const char* hint = "run as root, or check the device tree enables this eQEP";
  if (eqep) {
    SysfsFile enabled;
    enabled.open_or_throw(dir_ + "/enabled", O_WRONLY, name, hint);
    if (!enabled.write_text("1")) throw DeviceError(name, enabled.path(), enabled.last_error(), "cannot enable the eQEP");
    file_.open_or_throw(dir_ + "/position", O_RDONLY, name, hint);
  } else {
    SysfsFile ceiling, enable;
    ceiling.open_or_throw(dir_ + "/count0/ceiling", O_WRONLY, name, hint);
    if (!ceiling.write_text("4294967295")) throw DeviceError(name, ceiling.path(), ceiling.last_error(), "cannot set the ceiling");
    enable.open_or_throw(dir_ + "/count0/enable", O_WRONLY, name, hint);
    if (!enable.write_text("1")) throw DeviceError(name, enable.path(), enable.last_error(), "cannot enable the counter");
    file_.open_or_throw(dir_ + "/count0/count", O_RDONLY, name, hint);
  }
  if (!read_raw(last_raw_)) throw DeviceError(name, file_.path(), file_.last_error(), "the count does not read as a number");
}

bool SysfsEncoder::read_raw(std::uint32_t& raw) noexcept {
  if (interface_ == EncoderInterface::eqep) {
    std::int64_t v = 0;
    if (!file_.read_int64(v)) return false;
    raw = static_cast<std::uint32_t>(v);
  } else {
    std::uint64_t v = 0;
    if (!file_.read_uint64(v)) return false;
    raw = static_cast<std::uint32_t>(v);
  }
  return true;
}

bool SysfsEncoder::read(std::int64_t& count) noexcept {
  std::uint32_t raw = 0;
  if (!read_raw(raw)) return false;
  count_ += wrap_delta32(raw, last_raw_);
  last_raw_ = raw;
  count = sign_ * count_;
  return true;
}

}  // namespace bb
