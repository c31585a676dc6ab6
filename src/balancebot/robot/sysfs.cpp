#include "balancebot/robot/sysfs.hpp"

#include "balancebot/robot/board.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace bb {

namespace fs = std::filesystem;

namespace {
std::string device_message(const std::string& device, const std::string& path, int err, const std::string& hint) {
  std::string m = device + ": " + path;
  if (err != 0) m += ": " + errno_text(err);
  if (!hint.empty()) m += " (" + hint + ")";
  return m;
}

const char* skip_blanks(const char* p, const char* end) {
  while (p < end && (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r')) ++p;
  return p;
}
}  // namespace

DeviceError::DeviceError(std::string device, std::string path, int err, std::string hint)
    : std::runtime_error(device_message(device, path, err, hint)),
      device_(std::move(device)),
      path_(std::move(path)),
      err_(err),
      hint_(std::move(hint)) {}

std::string errno_text(int err) { return std::strerror(err); }

std::string format_text(const char* format, ...) {
  va_list ap;
  va_start(ap, format);
  va_list again;
  va_copy(again, ap);
  const int n = std::vsnprintf(nullptr, 0, format, ap);
  va_end(ap);
  std::string out(n > 0 ? static_cast<std::size_t>(n) : 0U, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, again);
  va_end(again);
  return out;
}

SysfsFile::~SysfsFile() {
  if (fd_ >= 0) ::close(fd_);
}

namespace {
std::atomic<DeviceWriteRules*> g_rules{nullptr};

/// The installed rules when `path` is under their root.
DeviceWriteRules* rules_for(const std::string& path) noexcept {
  DeviceWriteRules* r = g_rules.load(std::memory_order_acquire);
  if (r == nullptr) return nullptr;
  const std::string& root = r->root();
  if (path.size() <= root.size() || path.compare(0, root.size(), root) != 0 || path[root.size()] != '/') return nullptr;
  return r;
}
}  // namespace

DeviceWriteRules* install_device_write_rules(DeviceWriteRules* rules) noexcept { return g_rules.exchange(rules, std::memory_order_acq_rel); }
DeviceWriteRules* installed_device_write_rules() noexcept { return g_rules.load(std::memory_order_acquire); }

SysfsFile::SysfsFile(SysfsFile&& o) noexcept
    : fd_(o.fd_), err_(o.err_), regular_(o.regular_), device_side_(o.device_side_), path_(std::move(o.path_)) {
  o.fd_ = -1;
}

SysfsFile& SysfsFile::operator=(SysfsFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    err_ = o.err_;
    regular_ = o.regular_;
    device_side_ = o.device_side_;
    path_ = std::move(o.path_);
    o.fd_ = -1;
  }
  return *this;
}

int SysfsFile::open(const std::string& path, int flags) noexcept {
  if (fd_ >= 0) ::close(fd_);
  path_ = path;
  fd_ = ::open(path.c_str(), flags | O_CLOEXEC);
  err_ = fd_ < 0 ? errno : 0;
  struct stat st {};
  regular_ = fd_ >= 0 && ::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode);
  return err_;
}

void SysfsFile::open_or_throw(const std::string& path, int flags, const std::string& device, const std::string& hint) {
  if (open(path, flags) != 0) throw DeviceError(device, path, err_, hint);
}

int SysfsFile::read_buf(char* buf, int size) noexcept {
  if (fd_ < 0) {
    err_ = EBADF;
    return -1;
  }
  const ssize_t n = ::pread(fd_, buf, static_cast<std::size_t>(size), 0);
  if (n < 0) {
    err_ = errno;
    return -1;
  }
  return static_cast<int>(n);
}

namespace {

/// One integer of type T, with blanks around it and nothing else (EINVAL otherwise).
template <class T>
bool parse_integer(const char* buf, int n, std::size_t cap, T& value, int& err) noexcept {
  const char* p = skip_blanks(buf, buf + n);
  T v = 0;
  auto [q, ec] = std::from_chars(p, buf + n, v);
  if (ec != std::errc{} || skip_blanks(q, buf + n) != buf + n || n == static_cast<int>(cap)) {
    err = EINVAL;
    return false;
  }
  value = v;
  return true;
}

}  // namespace

bool SysfsFile::read_int64(std::int64_t& value) noexcept {
  char buf[32];
  const int n = read_buf(buf, sizeof buf);
  return n >= 0 && parse_integer(buf, n, sizeof buf, value, err_);
}

bool SysfsFile::read_uint64(std::uint64_t& value) noexcept {
  char buf[32];
  const int n = read_buf(buf, sizeof buf);
  return n >= 0 && parse_integer(buf, n, sizeof buf, value, err_);
}

bool SysfsFile::write_text(const char* text) noexcept {
  if (fd_ < 0) {
    err_ = EBADF;
    return false;
  }
  DeviceWriteRules* rules = regular_ && !device_side_ ? rules_for(path_) : nullptr;
  if (rules != nullptr) {
    if (const int refused = rules->check(path_, text); refused != 0) {
      err_ = refused;
      return false;
    }
  }
  const std::size_t len = std::strlen(text);
  const ssize_t n = ::pwrite(fd_, text, len, 0);
  if (n < 0 || static_cast<std::size_t>(n) != len) {
    err_ = n < 0 ? errno : EIO;
    return false;
  }
  // A regular file (a fake tree) would keep stale bytes past the new value.
  if (regular_) (void)::ftruncate(fd_, static_cast<off_t>(len));
  if (rules != nullptr) rules->written(path_, text);
  return true;
}

bool SysfsFile::write_int64(std::int64_t value) noexcept {
  char buf[24];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf - 1, value);
  if (ec != std::errc{}) {
    err_ = EINVAL;
    return false;
  }
  *end = '\0';
  return write_text(buf);
}

std::optional<std::string> read_text_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\0' || s.back() == ' ')) s.pop_back();
  return s;
}

int write_text_file(const std::string& path, const std::string& text) {
  SysfsFile f;
  if (const int err = f.open(path, O_WRONLY); err != 0) return err;
  return f.write_text(text.c_str()) ? 0 : f.last_error();
}

bool path_exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

bool path_names_device(const std::string& path, const std::string& name) {
  if (name.empty()) return false;
  for (const auto& part : fs::path(path)) {
    const std::string p = part.string();
    if (p == name || (p.size() > name.size() && p.compare(0, name.size(), name) == 0 && p[name.size()] == '.')) return true;
  }
  return false;
}

std::optional<std::string> resolve_class_device(const std::string& root, const std::string& class_dir,
                                                const std::string& entry_prefix, const std::string& name) {
  if (!name.empty() && name.front() == '/') {
    const std::string p = rooted(root, name);
    if (path_exists(p)) return p;
    return std::nullopt;
  }
  const std::string dir = rooted(root, class_dir);
  std::error_code ec;
  std::vector<std::string> hits;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string entry_name = entry.path().filename().string();
    if (entry_name.compare(0, entry_prefix.size(), entry_prefix) != 0) continue;
    std::error_code ec2;
    const fs::path target = fs::canonical(entry.path(), ec2);
    if (ec2) continue;
    if (entry_name == name || path_names_device(target.string(), name)) hits.push_back(entry.path().string());
  }
  if (hits.empty()) return std::nullopt;
  std::sort(hits.begin(), hits.end());
  return hits.front();
}

std::optional<std::string> find_iio_device(const std::string& root, const std::string& name_prefix) {
  const std::string dir = rooted(root, "/sys/bus/iio/devices");
  std::error_code ec;
  std::vector<std::string> hits;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const auto name = read_text_file((entry.path() / "name").string());
    if (name && name->compare(0, name_prefix.size(), name_prefix) == 0) hits.push_back(entry.path().string());
  }
  if (hits.empty()) return std::nullopt;
  std::sort(hits.begin(), hits.end());
  return hits.front();
}

}  // namespace bb
