#pragma once
/// @file fake_kernel.hpp
/// The kernel's side of a fake device tree (fake_tree.hpp): the rules by which
/// the kernel's attributes take or refuse a write, for a tree of plain files
/// that would otherwise take anything. Installed (sysfs.hpp,
/// DeviceWriteRules) for as long as the FakeKernel lives, they refuse what the
/// kernel refuses with the errno it returns, so a driver that would not start
/// on a board does not start here either. From the kernel sources:
///
/// PWM (drivers/pwm/core.c pwm_apply_state, drivers/pwm/sysfs.c,
/// drivers/pwm/pwm-tiehrpwm.c). An exported channel starts with period 0,
/// duty_cycle 0, enable 0, polarity normal (the ehrpwm driver has no
/// get_state). Every change is applied as a whole state, and a state with
/// period 0 or a duty above the period is refused (EINVAL): so while the
/// period is 0 every write to duty_cycle, enable or polarity is refused, and a
/// period below the duty is refused. Values are parsed as the kernel does
/// (kstrtou64/kstrtoint: a number with an optional newline; enable 0 or 1;
/// polarity "normal" or "inversed"), anything else EINVAL. The ehrpwm's two
/// channels share one time base: a period other than the one the other
/// exported channel holds is refused (EINVAL, "period value conflicts with
/// channel"), a period above 1 s is ERANGE, and the polarity of an enabled
/// channel cannot change (EBUSY, the 4.x non-atomic path). `export` of a
/// channel that is exported is EBUSY, of one past npwm ENODEV; it creates the
/// channel directory, named pwmM, or pwm-N:M on the BeagleBoard/TI 4.11-4.19
/// kernels (pwm_vendor_channel_names). `unexport` of a channel that is not
/// exported is ENODEV; it removes the directory.
///
/// Counter (drivers/counter/ti-eqep.c, drivers/counter/counter-sysfs.c):
/// count0/ceiling above 2^32 - 1 is ERANGE; count0/enable takes a boolean
/// (kstrtobool: 1/0, y/n, on/off); count0/count above the ceiling is EINVAL;
/// count0/function one of the four the eQEP offers. The counter counts only
/// while enable is 1 and wraps at the ceiling, which is 0 after reset
/// (counter_after(): the world, as the hardware, advances it).
///
/// The legacy eQEP (4.x-ti tieqep): `enabled` and `mode` take 0 or 1,
/// `position` and `period` a number.
///
/// Every write a user of the tree makes (the devices' own writes, marked
/// SysfsFile::mark_device_side, are not asked) is kept in order with its
/// errno, for tests of the order in which drivers write (writes(), note()).

#include "balancebot/robot/sysfs.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace bb {

/// True for the BeagleBoard/TI vendor kernels 4.11 to 4.19, which name an
/// exported PWM channel pwm-N:M instead of pwmM.
bool pwm_vendor_channel_names(const std::string& kernel_release);

/// A counter at `count` after `delta` edges, wrapping at `ceiling` (up past
/// the ceiling to 0, down past 0 to the ceiling), as the eQEP's QPOSCNT does
/// with QPOSMAX = ceiling.
std::uint64_t counter_after(std::uint64_t count, std::int64_t delta, std::uint64_t ceiling) noexcept;

struct FakeKernelEvent {
  std::string path;   ///< the attribute (under the tree's root), or what note() named
  std::string value;  ///< the text written, newline removed
  int err = 0;        ///< 0, or the errno the write was refused with
};

class FakeKernel final : public DeviceWriteRules {
 public:
  /// The rules for the tree under `root` (made by write_fake_tree), installed
  /// from now until the FakeKernel is destroyed (the rules installed before
  /// are put back then). The kernel release is read from the tree.
  explicit FakeKernel(std::string root);
  ~FakeKernel() override;
  FakeKernel(const FakeKernel&) = delete;
  FakeKernel& operator=(const FakeKernel&) = delete;

  [[nodiscard]] const std::string& root() const noexcept override { return root_; }
  int check(const std::string& path, const char* text) noexcept override;
  void written(const std::string& path, const char* text) noexcept override;

  /// Every write so far, in order, with the events note()d between them.
  [[nodiscard]] std::vector<FakeKernelEvent> events() const;
  void clear_events();
  /// Adds an event to the same log (a GPIO line set, by a test's provider).
  void note(const std::string& what, const std::string& value) noexcept;
  /// Writes refused so far.
  [[nodiscard]] int refusals() const;

 private:
  enum class Kind { other, pwm_chip, pwm_channel, counter, legacy_eqep };
  /// What the directory holding an attribute is (cached: looked up once per directory).
  Kind kind_of(const std::filesystem::path& dir);
  int check_locked(const std::string& path, const std::string& value);
  void log(const std::string& path, const char* text, int err) noexcept;
  std::string root_;
  bool vendor_names_ = false;
  DeviceWriteRules* previous_ = nullptr;
  mutable std::mutex mu_;
  std::vector<FakeKernelEvent> events_;
  int refusals_ = 0;
  std::map<std::string, Kind> kinds_;
};

}  // namespace bb
