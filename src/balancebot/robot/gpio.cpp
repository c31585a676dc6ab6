#include "balancebot/robot/gpio.hpp"

#include "balancebot/robot/sysfs.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <vector>

namespace bb {

namespace fs = std::filesystem;

namespace {

std::string line_name(const GpioRef& ref) { return "GPIO " + ref.chip + " line " + std::to_string(ref.line); }

const char* kGpioHint =
    "check the chip name with `gpiodetect`, that no other program or kernel driver holds the line (`gpioinfo`), "
    "and that you may open /dev/gpiochip* (root or the gpio group)";

// ---------------------------------------------------------------------------
// libgpiod 1.6

struct ChipCloser {
  void operator()(gpiod_chip* c) const noexcept {
    if (c) gpiod_chip_close(c);
  }
};
using ChipPtr = std::unique_ptr<gpiod_chip, ChipCloser>;

/// A requested line and the chip it belongs to (released together).
struct HeldLine {
  ChipPtr chip;
  gpiod_line* line = nullptr;
  HeldLine() = default;
  HeldLine(HeldLine&&) = default;
  HeldLine& operator=(HeldLine&&) = default;
  HeldLine(const HeldLine&) = delete;
  HeldLine& operator=(const HeldLine&) = delete;
  ~HeldLine() {
    if (line) gpiod_line_release(line);
  }
};

class LibgpiodOut : public GpioOut {
 public:
  explicit LibgpiodOut(HeldLine l) : l_(std::move(l)) {}
  bool set(bool active) noexcept override { return gpiod_line_set_value(l_.line, active ? 1 : 0) == 0; }

 private:
  HeldLine l_;
};

class LibgpiodIn : public GpioIn {
 public:
  explicit LibgpiodIn(HeldLine l) : l_(std::move(l)) {}
  int get() noexcept override { return gpiod_line_get_value(l_.line); }

 private:
  HeldLine l_;
};

class LibgpiodEdge : public GpioEdge {
 public:
  explicit LibgpiodEdge(HeldLine l) : l_(std::move(l)) {}
  int wait(double timeout_s) noexcept override {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout_s);
    ts.tv_nsec = static_cast<long>((timeout_s - std::floor(timeout_s)) * 1e9);
    const int r = gpiod_line_event_wait(l_.line, &ts);
    if (r < 0) {
      err_ = errno;
      return -1;
    }
    if (r == 0) return 0;
    gpiod_line_event ev{};
    if (gpiod_line_event_read(l_.line, &ev) != 0) {
      err_ = errno;
      return -1;
    }
    return 1;
  }
  [[nodiscard]] int last_error() const noexcept override { return err_; }

 private:
  HeldLine l_;
  int err_ = 0;
};

class LibgpiodProvider : public GpioProvider {
 public:
  explicit LibgpiodProvider(std::string root) : root_(std::move(root)) {}

  std::unique_ptr<GpioOut> output(const GpioRef& ref, bool initial_active, const std::string& consumer) override {
    HeldLine l = get_line(ref);
    const int flags = ref.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (gpiod_line_request_output_flags(l.line, consumer.c_str(), flags, initial_active ? 1 : 0) != 0) request_failed(ref);
    return std::make_unique<LibgpiodOut>(std::move(l));
  }
  std::unique_ptr<GpioIn> input(const GpioRef& ref, const std::string& consumer) override {
    HeldLine l = get_line(ref);
    const int flags = ref.active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
    if (gpiod_line_request_input_flags(l.line, consumer.c_str(), flags) != 0) request_failed(ref);
    return std::make_unique<LibgpiodIn>(std::move(l));
  }
  std::unique_ptr<GpioEdge> edge(const GpioRef& ref, Edge e, const std::string& consumer) override {
    HeldLine l = get_line(ref);
    // Physical edges: active_low does not apply to which edge is asked for.
    const int r = e == Edge::falling ? gpiod_line_request_falling_edge_events(l.line, consumer.c_str())
                                     : gpiod_line_request_rising_edge_events(l.line, consumer.c_str());
    if (r != 0) request_failed(ref);
    return std::make_unique<LibgpiodEdge>(std::move(l));
  }

 private:
  /// The /dev path of `chip`, or empty when it is to be found by label.
  std::string chip_path(const std::string& chip) const {
    if (!chip.empty() && chip.front() == '/') return rooted(root_, chip);
    if (chip.rfind("gpiochip", 0) == 0) return rooted(root_, "/dev/" + chip);
    if (auto entry = resolve_class_device(root_, "/sys/bus/gpio/devices", "gpiochip", chip))
      return rooted(root_, "/dev/" + fs::path(*entry).filename().string());
    return {};
  }

  HeldLine get_line(const GpioRef& ref) const {
    HeldLine l;
    std::string path = chip_path(ref.chip);
    if (!path.empty()) {
      l.chip.reset(gpiod_chip_open(path.c_str()));
      if (!l.chip) throw DeviceError(line_name(ref), path, errno, kGpioHint);
    } else {
      // By label: try every chip.
      std::error_code ec;
      std::vector<std::string> chips;
      for (const auto& entry : fs::directory_iterator(rooted(root_, "/dev"), ec))
        if (entry.path().filename().string().rfind("gpiochip", 0) == 0) chips.push_back(entry.path().string());
      for (const auto& c : chips) {
        ChipPtr chip(gpiod_chip_open(c.c_str()));
        if (chip && ref.chip == gpiod_chip_label(chip.get())) {
          l.chip = std::move(chip);
          path = c;
          break;
        }
      }
      if (!l.chip)
        throw DeviceError(line_name(ref), rooted(root_, "/dev/gpiochip*"), ENODEV,
                          "no GPIO chip has that label or controller name; " + std::string(kGpioHint));
    }
    l.line = gpiod_chip_get_line(l.chip.get(), static_cast<unsigned>(ref.line));
    if (!l.line) throw DeviceError(line_name(ref), path, errno, "the chip has no such line");
    return l;
  }

  [[noreturn]] static void request_failed(const GpioRef& ref) {
    const int err = errno;
    throw DeviceError(line_name(ref), ref.chip, err,
                      err == EBUSY ? "another program or a kernel driver holds the line; see `gpioinfo`" : kGpioHint);
  }

  std::string root_;
};

// ---------------------------------------------------------------------------
// Fake

/// A request: releasing it (the handle destroyed) makes the line an input
/// again that follows its driver or pull, and drops its queued events.
class FakeHandle {
 public:
  explicit FakeHandle(std::shared_ptr<FakeGpio::Line> l) : l_(std::move(l)) {}
  FakeHandle(const FakeHandle&) = delete;
  FakeHandle& operator=(const FakeHandle&) = delete;
  ~FakeHandle() {
    l_->requested = false;
    l_->output = false;
    l_->edge.reset();
    l_->edges_pending = 0;
    l_->consumer.clear();
    l_->settle();
  }

 protected:
  std::shared_ptr<FakeGpio::Line> l_;
};

class FakeOut : public GpioOut, FakeHandle {
 public:
  using FakeHandle::FakeHandle;
  bool set(bool active) noexcept override {
    if (l_->fail) return false;
    l_->out_level = active != l_->active_low;
    ++l_->writes;
    l_->settle();
    return true;
  }
};

class FakeIn : public GpioIn, FakeHandle {
 public:
  using FakeHandle::FakeHandle;
  int get() noexcept override { return l_->fail ? -1 : (l_->level != l_->active_low ? 1 : 0); }
};

class FakeEdge : public GpioEdge, FakeHandle {
 public:
  using FakeHandle::FakeHandle;
  int wait(double timeout_s) noexcept override {
    if (l_->fail) return -1;
    if (l_->edges_pending == 0 && l_->on_wait) l_->on_wait(timeout_s);
    if (l_->edges_pending > 0) {
      --l_->edges_pending;
      return 1;
    }
    return 0;
  }
  [[nodiscard]] int last_error() const noexcept override { return l_->fail ? EIO : 0; }
};

}  // namespace

std::unique_ptr<GpioProvider> make_libgpiod_provider(const std::string& root) { return std::make_unique<LibgpiodProvider>(root); }

void FakeGpio::Line::settle() {
  const bool now = output ? out_level : driven ? driven_level : pull_high;
  if (now == level) return;
  level = now;
  // gpiolib-cdev (v1 lineevent) queues 16 events; a full queue drops the new one.
  if (requested && edge && (*edge == Edge::rising) == now && edges_pending < 16) ++edges_pending;
}

std::shared_ptr<FakeGpio::Line> FakeGpio::line_ptr(const std::string& chip, int offset) {
  std::shared_ptr<Line>& l = lines_[{chip, offset}];
  if (!l) l = std::make_shared<Line>();
  return l;
}

void FakeGpio::set_pull(const std::string& chip, int offset, bool high) {
  Line& l = line(chip, offset);
  l.pull_high = high;
  l.settle();
}

void FakeGpio::drive(const std::string& chip, int offset, bool level) {
  Line& l = line(chip, offset);
  l.driven = true;
  l.driven_level = level;
  l.settle();
}

void FakeGpio::release_drive(const std::string& chip, int offset) {
  Line& l = line(chip, offset);
  l.driven = false;
  l.settle();
}

std::shared_ptr<FakeGpio::Line> FakeGpio::request(const GpioRef& ref, const std::string& consumer) {
  auto chip = chips_.find(ref.chip);
  if (chip == chips_.end()) throw DeviceError(line_name(ref), "/dev/gpiochip*", ENODEV, "no GPIO chip has that label or controller name");
  if (ref.line < 0 || ref.line >= chip->second) throw DeviceError(line_name(ref), ref.chip, EINVAL, "the chip has no such line");
  std::shared_ptr<Line> l = line_ptr(ref.chip, ref.line);
  if (l->requested)
    throw DeviceError(line_name(ref), ref.chip, EBUSY, "another program or a kernel driver holds the line (" + l->consumer + "); see `gpioinfo`");
  l->requested = true;
  l->consumer = consumer;
  l->active_low = ref.active_low;
  return l;
}

std::unique_ptr<GpioOut> FakeGpio::output(const GpioRef& ref, bool initial_active, const std::string& consumer) {
  std::shared_ptr<Line> l = request(ref, consumer);
  l->output = true;
  l->out_level = initial_active != l->active_low;
  l->settle();
  return std::make_unique<FakeOut>(std::move(l));
}

std::unique_ptr<GpioIn> FakeGpio::input(const GpioRef& ref, const std::string& consumer) {
  return std::make_unique<FakeIn>(request(ref, consumer));
}

std::unique_ptr<GpioEdge> FakeGpio::edge(const GpioRef& ref, Edge e, const std::string& consumer) {
  std::shared_ptr<Line> l = request(ref, consumer);
  l->edge = e;  // armed now: the level the line already has makes no event
  return std::make_unique<FakeEdge>(std::move(l));
}

}  // namespace bb
