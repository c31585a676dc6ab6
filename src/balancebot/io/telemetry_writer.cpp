#include "balancebot/io/telemetry_writer.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

#include <unistd.h>

namespace bb {

namespace {
constexpr auto kPoll = std::chrono::milliseconds(2);  // writer's sleep when the ring is empty
constexpr std::size_t kFileBufferBytes = std::size_t{1} << 18;
}

AsyncTelemetryWriter::AsyncTelemetryWriter(const std::string& path, AsyncTelemetryOptions options)
    : path_(path), options_(options), ring_(options.capacity_rows) {
  if (!(options.flush_period_s > 0.0 && options.flush_period_s <= 1.0))
    throw std::invalid_argument("AsyncTelemetryWriter: flush_period_s must be in (0, 1] s, got " +
                                std::to_string(options.flush_period_s));
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  // A larger buffer than stdio's 4 KiB: fewer write calls. What survives a
  // crash is bounded by the periodic flush (flush_period_s), not by it.
  // (glibc sizes a buffer it allocates itself by the file's block size: so
  // the buffer is ours.)
  file_buffer_ = std::make_unique<char[]>(kFileBufferBytes);
  std::setvbuf(file_, file_buffer_.get(), _IOFBF, kFileBufferBytes);
  const std::string h = telemetry_csv_header() + "\n";
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size() || std::fflush(file_) != 0) {
    std::fclose(file_);
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  }
  thread_ = std::thread([this] { run(); });
}

AsyncTelemetryWriter::~AsyncTelemetryWriter() {
  try {
    close();
  } catch (...) {  // destructor: the error was the caller's to collect with close()
  }
}

void AsyncTelemetryWriter::write(const TelemetryRow& row) {
  if (ring_.try_push(row)) return;
  if (options_.overflow == AsyncTelemetryOptions::Overflow::drop) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  while (!ring_.try_push(row)) std::this_thread::sleep_for(std::chrono::microseconds(50));
}

void AsyncTelemetryWriter::flush() {
  if (closed_) return;
  const std::uint64_t ticket = flush_requested_.fetch_add(1, std::memory_order_acq_rel) + 1;
  while (flush_done_.load(std::memory_order_acquire) < ticket) std::this_thread::sleep_for(std::chrono::microseconds(200));
}

void AsyncTelemetryWriter::close() {
  if (closed_) return;
  closed_ = true;
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  std::lock_guard lock(error_mutex_);
  if (!ok && error_.empty()) error_ = "cannot finish writing " + path_ + ": " + std::strerror(errno);
  if (!error_.empty()) throw std::runtime_error(error_);
}

void AsyncTelemetryWriter::flush_file(bool sync) {
  if (std::fflush(file_) != 0 || (sync && ::fdatasync(::fileno(file_)) != 0)) {
    std::lock_guard lock(error_mutex_);
    if (error_.empty()) error_ = "cannot flush " + path_ + ": " + std::strerror(errno);
  }
}

void AsyncTelemetryWriter::run() {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.flush_period_s));
  auto next_flush = Clock::now() + period;
  std::string line;
  line.reserve(1024);
  TelemetryCsvFormatter format;
  TelemetryRow row;
  bool failed = false;
  while (true) {
    // Read the request and stop flags before draining: everything pushed
    // before them is then seen by the drain below.
    const std::uint64_t requested = flush_requested_.load(std::memory_order_acquire);
    const bool stopping = stop_.load(std::memory_order_acquire);
    bool any = false;
    while (ring_.try_pop(row)) {
      any = true;
      if (failed) continue;
      line.clear();
      format.append(row, line);
      line += '\n';
      if (std::fwrite(line.data(), 1, line.size(), file_) != line.size()) {
        failed = true;
        std::lock_guard lock(error_mutex_);
        if (error_.empty()) error_ = "cannot write " + path_ + ": " + std::strerror(errno);
        continue;
      }
      written_.fetch_add(1, std::memory_order_relaxed);
      if (Clock::now() >= next_flush) break;  // keep the flush period under a steady stream
    }
    const auto now = Clock::now();
    if (now >= next_flush) {
      flush_file(options_.sync_to_disk);
      next_flush = now + period;
    }
    if (!any || ring_.size() == 0) {
      if (requested > flush_done_.load(std::memory_order_relaxed)) {
        flush_file(options_.sync_to_disk);
        flush_done_.store(requested, std::memory_order_release);
      }
      if (stopping) break;
    }
    if (!any) std::this_thread::sleep_for(kPoll);
  }
  std::fflush(file_);
}

}  // namespace bb
