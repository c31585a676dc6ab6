#pragma once
/// @file dsm_receiver.hpp
/// A DSM satellite receiver as an RcSource: a DsmUart, a DsmParser, the
/// calibration and the link timeout.
///
/// Frame sync needs each byte's arrival time to within a few milliseconds,
/// finer than the 100 Hz control loop that calls poll(). So by default a small
/// reader thread waits on the port (poll(2)), timestamps each chunk with
/// CLOCK_MONOTONIC and feeds the parser; poll() only copies the latest decoded
/// positions (try-lock: the control loop never waits for the reader) and
/// applies the calibration. With `reader_thread = false` the caller's poll()
/// reads the port itself and timestamps bytes with its now_s (for callers that
/// poll much faster than the 11 ms frame period, and for deterministic tests).
///
/// Link valid: the resolution was detected and a valid frame was first seen at
/// most `timeout_s` before now_s (now_s is the caller's clock: a frame is
/// stamped with the now_s of the first poll() that sees it). Loss of the link
/// or a port error gives all channels 0 and false.

#include "balancebot/robot/dsm.hpp"
#include "balancebot/robot/dsm_uart.hpp"
#include "balancebot/robot/rc_source.hpp"

#include <atomic>
#include <mutex>
#include <string>
#include <thread>

namespace bb {

struct DsmReceiverConfig {
  std::string device = "/dev/ttyS4";  ///< serial port of the satellite receiver
  double timeout_s = 0.3;             ///< link lost after this long without a valid frame [s] (librobotcontrol: 300 ms)
  bool reader_thread = true;          ///< see the file comment
  DsmParserConfig parser;
  DsmCalibration calibration;
};

/// What the reader has decoded so far (raw positions, 11-bit counts).
struct DsmSnapshot {
  std::array<std::uint16_t, kDsmMaxChannels> counts{};
  std::uint16_t seen_mask = 0;
  /// Smallest and largest position of each channel since reset_extremes().
  std::array<std::uint16_t, kDsmMaxChannels> min_counts{};
  std::array<std::uint16_t, kDsmMaxChannels> max_counts{};
  std::uint16_t extremes_mask = 0;
  DsmResolution resolution = DsmResolution::kUnknown;
  DsmStats stats;
  int read_errno = 0;  ///< last read error (0: none)
};

class DsmReceiver final : public RcSource {
 public:
  /// Opens the port (once) and, with reader_thread, starts the reader.
  /// @throws DsmUartError naming the device and errno text.
  explicit DsmReceiver(DsmReceiverConfig config);
  ~DsmReceiver() override;
  DsmReceiver(const DsmReceiver&) = delete;
  DsmReceiver& operator=(const DsmReceiver&) = delete;

  /// RcSource: latest calibrated channels in RcChannel order; false (and all
  /// 0) while the link is not valid. No allocation, never blocks.
  bool poll(std::array<double, kRcChannels>& channels, double now_s) override;

  /// A copy of the decoded state (without reader_thread, reads the port first,
  /// stamping bytes with now_s).
  DsmSnapshot snapshot(double now_s);
  /// Restarts the min/max tracking of snapshot() (used by rc-calibrate).
  void reset_extremes();

  void set_calibration(const DsmCalibration& cal) { config_.calibration = cal; }
  [[nodiscard]] const DsmReceiverConfig& config() const { return config_; }

 private:
  void pump(double t_s);  ///< reads what is waiting, feeds the parser, publishes
  void reader_loop();

  DsmReceiverConfig config_;
  DsmUart uart_;
  DsmParser parser_;                ///< touched by the reader only (or by poll without a thread)
  mutable std::mutex mutex_;        ///< guards shared_
  DsmSnapshot shared_;
  DsmSnapshot local_;               ///< poll()'s last copy
  std::uint32_t last_frames_ = 0;
  double last_frame_now_s_ = 0.0;
  bool have_frame_ = false;
  int stop_pipe_[2] = {-1, -1};
  std::atomic<bool> stop_{false};
  std::thread reader_;
};

}  // namespace bb
