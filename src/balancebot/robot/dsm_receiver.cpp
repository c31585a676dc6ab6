#include "balancebot/robot/dsm_receiver.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

namespace bb {

namespace {

double monotonic_s() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

DsmReceiver::DsmReceiver(DsmReceiverConfig config)
    : config_(std::move(config)), uart_(config_.device), parser_(config_.parser) {
  if (config_.reader_thread) {
    if (::pipe2(stop_pipe_, O_CLOEXEC | O_NONBLOCK) != 0)
      throw DsmUartError(config_.device + ": pipe: " + std::strerror(errno));
    reader_ = std::thread([this] { reader_loop(); });
  }
}

DsmReceiver::~DsmReceiver() {
  if (reader_.joinable()) {
    stop_.store(true);
    const char c = 'x';
    [[maybe_unused]] const ssize_t n = ::write(stop_pipe_[1], &c, 1);
    reader_.join();
  }
  for (int fd : stop_pipe_)
    if (fd >= 0) ::close(fd);
}

void DsmReceiver::pump(double t_s) {
  std::array<std::uint8_t, 256> buf{};
  int read_errno = 0;
  bool any = false;
  for (;;) {
    const long n = uart_.read_some(buf);
    if (n < 0) {
      read_errno = static_cast<int>(-n);
      break;
    }
    if (n == 0) break;
    any = true;
    for (long i = 0; i < n; ++i) {
      if (parser_.feed(buf[static_cast<std::size_t>(i)], t_s) != DsmResult::kFrame) continue;
      // Track extremes per frame so rc-calibrate misses no stick position.
      std::lock_guard lock(mutex_);
      const std::uint16_t m = parser_.last_frame_mask();
      for (int id = 0; id < kDsmMaxChannels; ++id) {
        if (!(m & (1u << id))) continue;
        const auto k = static_cast<std::size_t>(id);
        const std::uint16_t v = parser_.channels()[k];
        if (!(shared_.extremes_mask & (1u << id))) {
          shared_.min_counts[k] = shared_.max_counts[k] = v;
        } else {
          shared_.min_counts[k] = std::min(shared_.min_counts[k], v);
          shared_.max_counts[k] = std::max(shared_.max_counts[k], v);
        }
      }
      shared_.extremes_mask = static_cast<std::uint16_t>(shared_.extremes_mask | m);
    }
    if (static_cast<std::size_t>(n) < buf.size()) break;
  }
  if (!any && read_errno == 0) return;
  std::lock_guard lock(mutex_);
  shared_.counts = parser_.channels();
  shared_.seen_mask = parser_.seen_mask();
  shared_.resolution = parser_.resolution();
  shared_.stats = parser_.stats();
  shared_.read_errno = read_errno;
}

void DsmReceiver::reader_loop() {
  pollfd fds[2] = {{uart_.fd(), POLLIN, 0}, {stop_pipe_[0], POLLIN, 0}};
  while (!stop_.load()) {
    const int r = ::poll(fds, 2, 500);
    if (r < 0 && errno != EINTR) break;
    if (stop_.load()) break;
    if (r <= 0) continue;
    if (fds[0].revents & (POLLIN | POLLERR | POLLHUP)) {
      pump(monotonic_s());
      if (fds[0].revents & (POLLERR | POLLHUP)) {
        // The other side went away (pty closed, adapter unplugged): do not
        // spin; try again a little later.
        ::usleep(20000);
      }
    }
  }
}

bool DsmReceiver::poll(std::array<double, kRcChannels>& channels, double now_s) {
  if (!config_.reader_thread) pump(now_s);
  {
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (lock.owns_lock()) local_ = shared_;
  }
  if (local_.stats.frames != last_frames_) {
    last_frames_ = local_.stats.frames;
    last_frame_now_s_ = now_s;
    have_frame_ = true;
  }
  const bool valid = have_frame_ && local_.resolution != DsmResolution::kUnknown && local_.read_errno == 0 &&
                     now_s - last_frame_now_s_ <= config_.timeout_s;
  for (int slot = 0; slot < kRcChannels; ++slot) {
    const int id = config_.calibration.map[static_cast<std::size_t>(slot)];
    double v = 0.0;
    if (valid && id >= 0 && id < kDsmMaxChannels && (local_.seen_mask & (1u << id))) {
      const auto k = static_cast<std::size_t>(id);
      v = normalise_dsm(config_.calibration.channels[k], local_.counts[k]);
    }
    channels[static_cast<std::size_t>(slot)] = v;
  }
  return valid;
}

DsmSnapshot DsmReceiver::snapshot(double now_s) {
  if (!config_.reader_thread) pump(now_s);
  std::lock_guard lock(mutex_);
  return shared_;
}

void DsmReceiver::reset_extremes() {
  std::lock_guard lock(mutex_);
  shared_.extremes_mask = 0;
}

}  // namespace bb
