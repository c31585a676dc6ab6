#include "balancebot/robot/sysfs.hpp"

#include "balancebot/robot/board.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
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

SysfsFile::~SysfsFile() {
  if (fd_ >= 0) ::close(fd_);
}

SysfsFile::SysfsFile(SysfsFile&& o) noexcept : fd_(o.fd_), err_(o.err_), regular_(o.regular_), path_(std::move(o.path_)) { o.fd_ = -1; }

SysfsFile& SysfsFile::operator=(SysfsFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    err_ = o.err_;
    regular_ = o.regular_;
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

bool SysfsFile::read_int64(std::int64_t& value) noexcept {
  char buf[32];
  const int n = read_buf(buf, sizeof buf);
  if (n < 0) return false;
  const char* p = skip_blanks(buf, buf + n);
  std::int64_t v = 0;
  auto [q, ec] = std::from_chars(p, buf + n, v);
  if (ec != std::errc{} || skip_blanks(q, buf + n) != buf + n || n == static_cast<int>(sizeof buf)) {
    err_ = EINVAL;
    return false;
  }
  value = v;
  return true;
}

bool SysfsFile::read_uint64(std::uint64_t& value) noexcept {
  char buf[32];
  const int n = read_buf(buf, sizeof buf);
  if (n < 0) return false;
  const char* p = skip_blanks(buf, buf + n);
  std::uint64_t v = 0;
  auto [q, ec] = std::from_chars(p, buf + n, v);
  if (ec != std::errc{} || skip_blanks(q, buf + n) != buf + n || n == static_cast<int>(sizeof buf)) {
    err_ = EINVAL;
    return false;
  }
  value = v;
  return true;
}

bool SysfsFile::write_text(const char* text) noexcept {
  if (fd_ < 0) {
    err_ = EBADF;
    return false;
  }
  const std::size_t len = std::strlen(text);
  const ssize_t n = ::pwrite(fd_, text, len, 0);
  if (n < 0 || static_cast<std::size_t>(n) != len) {
    err_ = n < 0 ? errno : EIO;
    return false;
  }
  // A regular file (a fake tree) would keep stale bytes past the new value.
  if (regular_) (void)::ftruncate(fd_, static_cast<off_t>(len));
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
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return errno;
  const ssize_t n = ::write(fd, text.data(), text.size());
  const int err = n < 0 ? errno : 0;
  ::close(fd);
  return err;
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
