#pragma once
/// @file sysfs.hpp
/// Small pieces every driver shares: the start-up error that names the device,
/// path and errno text; a sysfs attribute opened once and read or written with
/// pread/pwrite into a stack buffer (no allocation, no lseek); and resolving a
/// device named by its controller to its sysfs directory, under a root
/// directory (board.hpp, rooted()).

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace bb {

/// A device that cannot be opened or set up at start-up. what() reads
/// "DEVICE: PATH: errno text (what to try)".
class DeviceError : public std::runtime_error {
 public:
  DeviceError(std::string device, std::string path, int err, std::string hint);
  [[nodiscard]] const std::string& device() const { return device_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] int error_number() const { return err_; }
  [[nodiscard]] const std::string& hint() const { return hint_; }

 private:
  std::string device_, path_;
  int err_ = 0;
  std::string hint_;
};

/// strerror(err) as a string ("No such file or directory").
std::string errno_text(int err);

/// printf-style text, of any length (the messages of hw-check and its steps).
__attribute__((format(printf, 1, 2))) std::string format_text(const char* format, ...);

/// What the kernel would do with a write to an attribute, for device trees
/// made of plain files (robot/fake_kernel.hpp): a plain file takes any bytes,
/// where the kernel's attribute refuses some with an errno. While rules are
/// installed, a write to a plain file under their root() is first put to
/// check(), and refused with its errno (the bytes stay unwritten) unless it
/// returns 0; written() follows a write that went through. A real sysfs
/// attribute (not a plain file) never consults them.
class DeviceWriteRules {
 public:
  virtual ~DeviceWriteRules() = default;
  [[nodiscard]] virtual const std::string& root() const noexcept = 0;
  /// 0 to let `text` be written to `path`, else the errno the kernel returns.
  virtual int check(const std::string& path, const char* text) noexcept = 0;
  virtual void written(const std::string& path, const char* text) noexcept = 0;
};

/// Installs `rules` for every SysfsFile and write_text_file of this process
/// (nullptr removes them); returns the rules installed before.
DeviceWriteRules* install_device_write_rules(DeviceWriteRules* rules) noexcept;
[[nodiscard]] DeviceWriteRules* installed_device_write_rules() noexcept;

/// One sysfs attribute (or any file), opened once.
class SysfsFile {
 public:
  SysfsFile() = default;
  ~SysfsFile();
  SysfsFile(SysfsFile&& o) noexcept;
  SysfsFile& operator=(SysfsFile&& o) noexcept;
  SysfsFile(const SysfsFile&) = delete;
  SysfsFile& operator=(const SysfsFile&) = delete;

  /// Opens `path` with open(2) `flags`; returns 0 or the errno.
  int open(const std::string& path, int flags) noexcept;
  /// Opens or throws DeviceError naming `device`, the path and the errno text.
  void open_or_throw(const std::string& path, int flags, const std::string& device, const std::string& hint);
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] const std::string& path() const { return path_; }

  /// Reads the whole attribute as a decimal integer (leading/trailing blanks
  /// allowed). False on a read error (errno kept in last_error()) or text that
  /// is not one integer (last_error() = EINVAL).
  bool read_int64(std::int64_t& value) noexcept;
  /// Reads a decimal unsigned integer (counter `count` is u64).
  bool read_uint64(std::uint64_t& value) noexcept;
  /// Writes `text` at offset 0 (sysfs takes one value per write).
  bool write_text(const char* text) noexcept;
  bool write_int64(std::int64_t value) noexcept;
  [[nodiscard]] int last_error() const { return err_; }
  /// The writer is the device itself (a simulated sensor filling in its
  /// reading), not a user of the attribute: the installed rules are not asked.
  void mark_device_side() noexcept { device_side_ = true; }

 private:
  int read_buf(char* buf, int size) noexcept;  // bytes read or -1
  int fd_ = -1;
  int err_ = 0;
  bool regular_ = false;  // a plain file (fake tree), not a sysfs attribute
  bool device_side_ = false;
  std::string path_;
};

/// The text of a small file, trailing newline removed; nullopt if unreadable.
std::optional<std::string> read_text_file(const std::string& path);
/// Writes `text` to an existing file; returns 0 or the errno.
int write_text_file(const std::string& path, const std::string& text);
bool path_exists(const std::string& path);

/// True when `name` equals a component of `path`, or a component starts with
/// `name` + "." ("48302200" matches ".../48302200.pwm/pwm/pwmchip2").
bool path_names_device(const std::string& path, const std::string& name);

/// The entry of `root` + `class_dir` (e.g. /sys/class/pwm) whose link target
/// names device `name` (path_names_device) and whose entry name starts with
/// `entry_prefix` ("pwmchip"); an absolute `name` is taken as the path itself.
/// Returns the rooted path, or nullopt.
std::optional<std::string> resolve_class_device(const std::string& root, const std::string& class_dir,
                                                const std::string& entry_prefix, const std::string& name);

/// The IIO device directory under root/sys/bus/iio/devices whose `name`
/// attribute starts with `name_prefix`.
std::optional<std::string> find_iio_device(const std::string& root, const std::string& name_prefix);

}  // namespace bb
