#pragma once
/// @file encoder.hpp
/// Wheel encoders read through the kernel:
///  - eqep (4.x-ti kernels' tieqep driver): DIR/enabled <- 1, read DIR/position
///    (a signed 32-bit "%d"; absolute mode, the probe default);
///  - counter (Generic Counter subsystem, ti-eqep on 5.x and later): DIR/count0/ceiling
///    <- 4294967295 and DIR/count0/enable <- 1 (that driver sets neither at
///    probe), read DIR/count0/count (unsigned, 0..ceiling).
/// Either way the hardware counter is 32 bits wide; unwrap_count() extends it to
/// an int64 count by adding each reading's difference as a signed 32-bit step,
/// which is exact while the wheel turns less than 2^31 counts between reads.
/// The first reading is the origin (count 0); the board's sign is applied.

#include "balancebot/robot/board.hpp"
#include "balancebot/robot/sysfs.hpp"

#include <cstdint>
#include <string>

namespace bb {

class Encoder {
 public:
  virtual ~Encoder() = default;
  /// The count since open [counts]; false on a read error (count unchanged).
  virtual bool read(std::int64_t& count) noexcept = 0;
  [[nodiscard]] virtual int last_error() const noexcept = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

/// The 32-bit wrap-around difference of two readings of a 32-bit counter.
inline std::int64_t wrap_delta32(std::uint32_t now, std::uint32_t before) {
  return static_cast<std::int32_t>(now - before);
}

class SysfsEncoder : public Encoder {
 public:
  /// Finds, enables and opens the encoder; reads the origin.
  /// @throws DeviceError naming the encoder (`name`, e.g. "left encoder (E1)"), path and errno text.
  SysfsEncoder(const std::string& root, const EncoderBoardParams& params, const std::string& name);
  bool read(std::int64_t& count) noexcept override;
  [[nodiscard]] int last_error() const noexcept override { return file_.last_error(); }
  [[nodiscard]] std::string describe() const override { return name_ + " at " + file_.path(); }
  /// The directory found for the encoder (resolved from a controller address).
  [[nodiscard]] const std::string& directory() const { return dir_; }

 private:
  bool read_raw(std::uint32_t& raw) noexcept;
  EncoderInterface interface_;
  int sign_;
  std::string name_, dir_;
  SysfsFile file_;
  std::uint32_t last_raw_ = 0;
  std::int64_t count_ = 0;
};

/// The encoder's directory: `path` itself for eqep, or the counter device that
/// `path` names (resolve_class_device under /sys/bus/counter/devices).
std::optional<std::string> resolve_encoder_dir(const std::string& root, const EncoderBoardParams& params);

}  // namespace bb
