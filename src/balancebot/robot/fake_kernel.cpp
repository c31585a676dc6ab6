#include "balancebot/robot/fake_kernel.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <map>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

namespace bb {

namespace fs = std::filesystem;

namespace {

/// The text the kernel's kstrto* functions see: one trailing newline allowed.
std::string trimmed(const char* text) {
  std::string s(text);
  if (!s.empty() && s.back() == '\n') s.pop_back();
  return s;
}

/// kstrtoull(s, 0): an optional '+', then 0x.. (hex), 0.. (octal) or decimal
/// digits; EINVAL for anything else, ERANGE past 2^64 - 1.
int parse_u64(const std::string& s, std::uint64_t& out) {
  std::size_t i = 0;
  if (i < s.size() && s[i] == '+') ++i;
  unsigned base = 10;
  if (i + 1 < s.size() && s[i] == '0' && (s[i + 1] == 'x' || s[i + 1] == 'X')) {
    base = 16;
    i += 2;
  } else if (i + 1 < s.size() && s[i] == '0') {
    base = 8;
    ++i;
  }
  if (i >= s.size()) return EINVAL;
  std::uint64_t v = 0;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    unsigned d = 0;
    if (c >= '0' && c <= '9') {
      d = static_cast<unsigned>(c - '0');
    } else if (c >= 'a' && c <= 'f') {
      d = static_cast<unsigned>(c - 'a') + 10;
    } else if (c >= 'A' && c <= 'F') {
      d = static_cast<unsigned>(c - 'A') + 10;
    } else {
      return EINVAL;
    }
    if (d >= base) return EINVAL;
    if (v > (std::numeric_limits<std::uint64_t>::max() - d) / base) return ERANGE;
    v = v * base + d;
  }
  out = v;
  return 0;
}

/// kstrtoint(s, 0).
int parse_int(const std::string& s, std::int64_t& out) {
  const bool neg = !s.empty() && s[0] == '-';
  std::uint64_t v = 0;
  if (const int err = parse_u64(neg ? s.substr(1) : s, v); err != 0) return err;
  if (v > static_cast<std::uint64_t>(std::numeric_limits<int>::max()) + (neg ? 1U : 0U)) return ERANGE;
  out = neg ? -static_cast<std::int64_t>(v) : static_cast<std::int64_t>(v);
  return 0;
}

/// kstrtobool: 1/0, y/n, Y/N, on/off (the first characters decide).
int parse_bool(const std::string& s, bool& out) {
  if (s.empty()) return EINVAL;
  switch (s[0]) {
    case 'y': case 'Y': case '1': out = true; return 0;
    case 'n': case 'N': case '0': out = false; return 0;
    case 'o': case 'O':
      if (s.size() > 1 && (s[1] == 'n' || s[1] == 'N')) { out = true; return 0; }
      if (s.size() > 1 && (s[1] == 'f' || s[1] == 'F')) { out = false; return 0; }
      return EINVAL;
    default: return EINVAL;
  }
}

/// Attribute files opened once and read with pread, as SysfsFile does: the
/// checks run on every write a driver makes, and an open(2) per check can
/// wait tens of milliseconds on a busy disk. A cache of descriptors shared by
/// every FakeKernel of the process, under its own lock (a file closed by one
/// is opened again by the next that reads it).
std::mutex& files_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, int>& open_files() {
  static std::map<std::string, int> files;
  return files;
}

/// Forgets the files under `dir` (a channel directory removed or made anew).
void forget_files(const std::string& dir) {
  const std::lock_guard<std::mutex> lock(files_mutex());
  auto& files = open_files();
  for (auto it = files.lower_bound(dir); it != files.end() && it->first.compare(0, dir.size(), dir) == 0;) {
    ::close(it->second);
    it = files.erase(it);
  }
}

void close_files() {
  const std::lock_guard<std::mutex> lock(files_mutex());
  for (auto& [path, fd] : open_files()) ::close(fd);
  open_files().clear();
}

std::optional<std::string> file_text(const fs::path& p) {
  const std::lock_guard<std::mutex> lock(files_mutex());
  auto& files = open_files();
  const std::string key = p.string();
  auto it = files.find(key);
  if (it == files.end()) {
    const int fd = ::open(key.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    it = files.emplace(key, fd).first;
  }
  char buf[256];
  const ssize_t n = ::pread(it->second, buf, sizeof buf, 0);
  if (n < 0) return std::nullopt;
  std::string s(buf, static_cast<std::size_t>(n));
  if (const auto nl = s.find('\n'); nl != std::string::npos) s.resize(nl);
  return s;
}

std::uint64_t file_u64(const fs::path& p) {
  std::uint64_t v = 0;
  const auto t = file_text(p);
  if (!t || parse_u64(*t, v) != 0) return 0;
  return v;
}

/// The channel number of a channel directory name: pwmM or pwm-N:M; -1 otherwise.
int channel_of(const std::string& dir_name) {
  std::string digits;
  if (dir_name.rfind("pwm-", 0) == 0) {
    const auto colon = dir_name.find(':');
    if (colon == std::string::npos) return -1;
    digits = dir_name.substr(colon + 1);
  } else if (dir_name.rfind("pwm", 0) == 0 && dir_name.rfind("pwmchip", 0) != 0) {
    digits = dir_name.substr(3);
  } else {
    return -1;
  }
  std::uint64_t v = 0;
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || parse_u64(digits, v) != 0) return -1;
  return static_cast<int>(v);
}

std::string channel_dir_name(const fs::path& chip, int channel, bool vendor) {
  if (!vendor) return "pwm" + std::to_string(channel);
  const std::string c = chip.filename().string();
  return "pwm-" + (c.rfind("pwmchip", 0) == 0 ? c.substr(7) : c) + ":" + std::to_string(channel);
}

/// The exported channel directory of `channel` under `chip`, if any.
std::optional<fs::path> exported(const fs::path& chip, int channel) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(chip, ec)) {
    if (e.is_directory(ec) && channel_of(e.path().filename().string()) == channel) return e.path();
  }
  return std::nullopt;
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::trunc);
  out << text;
}

constexpr std::uint64_t kMaxPeriodNs = 1000000000;  // ehrpwm_pwm_config: period_ns > NSEC_PER_SEC is ERANGE

int check_pwm_channel(const fs::path& dir, const std::string& attr, const std::string& value) {
  const std::uint64_t period = file_u64(dir / "period");
  const std::uint64_t duty = file_u64(dir / "duty_cycle");
  const bool enabled = file_u64(dir / "enable") == 1;
  if (attr == "period") {
    std::uint64_t v = 0;
    if (const int err = parse_u64(value, v); err != 0) return err;
    if (v == 0 || duty > v) return EINVAL;  // pwm_apply_state: !period || duty > period
    if (v > kMaxPeriodNs) return ERANGE;
    // One time base for both channels of an ehrpwm.
    const fs::path chip = dir.parent_path();
    const int self = channel_of(dir.filename().string());
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(chip, ec)) {
      const int other = channel_of(e.path().filename().string());
      if (other < 0 || other == self || !e.is_directory(ec)) continue;
      const std::uint64_t p = file_u64(e.path() / "period");
      if (p != 0 && p != v) return EINVAL;  // "period value conflicts with channel"
    }
    return 0;
  }
  if (attr == "duty_cycle") {
    std::uint64_t v = 0;
    if (const int err = parse_u64(value, v); err != 0) return err;
    if (period == 0 || v > period) return EINVAL;
    return 0;
  }
  if (attr == "enable") {
    std::int64_t v = 0;
    if (const int err = parse_int(value, v); err != 0) return err;
    if ((v != 0 && v != 1) || period == 0) return EINVAL;  // 0/1 only, and no state without a period
    return 0;
  }
  if (attr == "polarity") {
    if (value != "normal" && value != "inversed") return EINVAL;
    if (period == 0) return EINVAL;
    const auto now = file_text(dir / "polarity");
    if (enabled && now && *now != value) return EBUSY;
    return 0;
  }
  return 0;
}

int check_pwm_chip(const fs::path& chip, const std::string& attr, const std::string& value) {
  if (attr != "export" && attr != "unexport") return 0;
  std::uint64_t v = 0;
  if (const int err = parse_u64(value, v); err != 0) return err;
  const std::uint64_t npwm = file_u64(chip / "npwm");
  if (v >= npwm) return ENODEV;
  const bool is_exported = exported(chip, static_cast<int>(v)).has_value();
  if (attr == "export") return is_exported ? EBUSY : 0;
  return is_exported ? 0 : ENODEV;
}

int check_counter(const fs::path& count_dir, const std::string& attr, const std::string& value) {
  if (attr == "ceiling") {
    std::uint64_t v = 0;
    if (const int err = parse_u64(value, v); err != 0) return err;
    return v > 0xFFFFFFFFULL ? ERANGE : 0;
  }
  if (attr == "enable") {
    bool b = false;
    return parse_bool(value, b);
  }
  if (attr == "count") {
    std::uint64_t v = 0;
    if (const int err = parse_u64(value, v); err != 0) return err;
    return v > file_u64(count_dir / "ceiling") ? EINVAL : 0;
  }
  if (attr == "function") {
    for (const char* f : {"quadrature x4", "pulse-direction", "increase", "decrease"})
      if (value == f) return 0;
    return EINVAL;
  }
  return 0;
}

int check_legacy_eqep(const std::string& attr, const std::string& value) {
  if (attr == "enabled" || attr == "mode") {
    std::int64_t v = 0;
    if (const int err = parse_int(value, v); err != 0) return err;
    return v == 0 || v == 1 ? 0 : EINVAL;
  }
  if (attr == "position") {
    std::int64_t v = 0;
    return parse_int(value, v);
  }
  if (attr == "period") {
    std::uint64_t v = 0;
    return parse_u64(value, v);
  }
  return 0;
}

}  // namespace

bool pwm_vendor_channel_names(const std::string& release) {
  int major = 0, minor = 0;
  char dot = 0;
  std::istringstream in(release);
  in >> major >> dot >> minor;
  if (!in || dot != '.') return false;
  return major == 4 && minor >= 11 && release.find("-ti") != std::string::npos;
}

std::uint64_t counter_after(std::uint64_t count, std::int64_t delta, std::uint64_t ceiling) noexcept {
  const std::uint64_t mag = delta >= 0 ? static_cast<std::uint64_t>(delta) : ~static_cast<std::uint64_t>(delta) + 1;
  if (ceiling == std::numeric_limits<std::uint64_t>::max()) return delta >= 0 ? count + mag : count - mag;
  const std::uint64_t m = ceiling + 1;  // the counter's values are 0 .. ceiling
  const std::uint64_t c = count % m;
  const std::uint64_t d = mag % m;
  if (delta >= 0) return c >= m - d ? c - (m - d) : c + d;
  return c >= d ? c - d : m - (d - c);
}

namespace {
/// The FakeKernels alive, the newest installed: destroyed in any order, the
/// newest that is left takes over (never one already destroyed).
std::mutex& kernels_mutex() {
  static std::mutex m;
  return m;
}
std::vector<FakeKernel*>& kernels() {
  static std::vector<FakeKernel*> k;
  return k;
}
}  // namespace

FakeKernel::FakeKernel(std::string root) : root_(std::move(root)) {
  while (root_.size() > 1 && root_.back() == '/') root_.pop_back();
  const auto release = file_text(fs::path(root_) / "proc/sys/kernel/osrelease");
  vendor_names_ = release && pwm_vendor_channel_names(*release);
  const std::lock_guard<std::mutex> lock(kernels_mutex());
  previous_ = install_device_write_rules(this);
  if (!kernels().empty()) previous_ = nullptr;  // the rules below the first kernel are the first's to put back
  kernels().push_back(this);
}

FakeKernel::~FakeKernel() {
  {
    const std::lock_guard<std::mutex> lock(kernels_mutex());
    auto& k = kernels();
    const bool bottom = !k.empty() && k.front() == this;
    k.erase(std::remove(k.begin(), k.end(), this), k.end());
    if (bottom && !k.empty()) k.front()->previous_ = previous_;
    if (installed_device_write_rules() == this || k.empty()) install_device_write_rules(k.empty() ? previous_ : k.back());
  }
  const std::lock_guard<std::mutex> lock(mu_);
  close_files();
}

FakeKernel::Kind FakeKernel::kind_of(const fs::path& dir) {
  const std::string key = dir.string();
  if (const auto it = kinds_.find(key); it != kinds_.end()) return it->second;
  std::error_code ec;
  Kind k = Kind::other;
  if (fs::exists(dir / "npwm", ec)) {
    k = Kind::pwm_chip;
  } else if (fs::exists(dir.parent_path() / "npwm", ec) && channel_of(dir.filename().string()) >= 0) {
    k = Kind::pwm_channel;
  } else if (dir.filename() == "count0") {
    k = Kind::counter;
  } else if (fs::exists(dir / "position", ec) && fs::exists(dir / "enabled", ec)) {
    k = Kind::legacy_eqep;
  }
  kinds_.emplace(key, k);
  return k;
}

int FakeKernel::check_locked(const std::string& path, const std::string& value) {
  const fs::path p(path);
  const fs::path dir = p.parent_path();
  const std::string attr = p.filename().string();
  switch (kind_of(dir)) {
    case Kind::pwm_chip: return check_pwm_chip(dir, attr, value);
    case Kind::pwm_channel: return check_pwm_channel(dir, attr, value);
    case Kind::counter: return check_counter(dir, attr, value);
    case Kind::legacy_eqep: return check_legacy_eqep(attr, value);
    case Kind::other: break;
  }
  return 0;
}

int FakeKernel::check(const std::string& path, const char* text) noexcept {
  try {
    const std::string value = trimmed(text);
    const std::lock_guard<std::mutex> lock(mu_);
    const int err = check_locked(path, value);
    if (err != 0) {
      ++refusals_;
      events_.push_back({path.substr(root_.size()), value, err});
    }
    return err;
  } catch (...) {
    return EIO;
  }
}

void FakeKernel::written(const std::string& path, const char* text) noexcept {
  try {
    const std::string value = trimmed(text);
    const std::lock_guard<std::mutex> lock(mu_);
    events_.push_back({path.substr(root_.size()), value, 0});
    const fs::path p(path);
    const fs::path chip = p.parent_path();
    const std::string attr = p.filename().string();
    std::error_code ec;
    if ((attr != "export" && attr != "unexport") || !fs::exists(chip / "npwm", ec)) return;
    std::uint64_t channel = 0;
    if (parse_u64(value, channel) != 0) return;
    if (attr == "export") {
      const fs::path d = chip / channel_dir_name(chip, static_cast<int>(channel), vendor_names_);
      forget_files(d.string() + "/");
      fs::create_directories(d, ec);
      put(d / "period", "0\n");
      put(d / "duty_cycle", "0\n");
      put(d / "enable", "0\n");
      put(d / "polarity", "normal\n");
    } else if (const auto d = exported(chip, static_cast<int>(channel))) {
      forget_files(d->string() + "/");
      fs::remove_all(*d, ec);
    }
  } catch (...) {
  }
}

std::vector<FakeKernelEvent> FakeKernel::events() const {
  const std::lock_guard<std::mutex> lock(mu_);
  return events_;
}

void FakeKernel::clear_events() {
  const std::lock_guard<std::mutex> lock(mu_);
  events_.clear();
}

void FakeKernel::note(const std::string& what, const std::string& value) noexcept {
  try {
    const std::lock_guard<std::mutex> lock(mu_);
    events_.push_back({what, value, 0});
  } catch (...) {
  }
}

int FakeKernel::refusals() const {
  const std::lock_guard<std::mutex> lock(mu_);
  return refusals_;
}

}  // namespace bb
