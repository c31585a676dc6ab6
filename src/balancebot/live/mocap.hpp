#pragma once
/// @file mocap.hpp
/// Motion-capture pose input: the ROB 550 OptiTrack relay's XBee serial frame,
/// read from a serial device (termios, non-blocking) or as UDP datagrams
/// carrying the same bytes (docs/live.md, "Motion capture").
///
/// The frame (40 bytes; the ROB 550 base station's `optitrack_driver` writes
/// it, the robot's `xbee_receive.c` reads it):
///
///   0x81 0xA1 | payload (36 bytes) | ck0 ck1
///   payload = struct xbee_packet_t { uint32 time; float x, y, z, qx, qy, qz, qw; uint32 trackingValid; }
///             copied as raw memory: little-endian, no padding
///   ck0 = sum of the payload bytes mod 256, ck1 = sum of the successive ck0 mod 256
///         (Fletcher-16 over the payload only, not the start bytes)
///   time = microseconds since the base station's driver started
///
/// Axes: the relay sends the OptiTrack pose transformed to north-east-down
/// (NED, z down). The ROB 550 robot code turns it into its z-up frame with
/// x' = x, y' = -y and yaw' = -yaw, where yaw is the 3-2-1 Tait-Bryan yaw of
/// the quaternion, atan2(2 (qw qz + qx qy), 1 - 2 (qy^2 + qz^2)). MocapAxes::ned
/// (the default) does the same, giving REP-103 x, y and psi (+ counter-clockwise);
/// MocapAxes::rep103 takes the frame's axes as they are.
///
/// Every pose is time-stamped on arrival with the input's clock (by default
/// CLOCK_MONOTONIC in seconds; pass the backend's now_s for the loop's time).
/// truth() is absent before the first pose, while the relay reports tracking
/// lost (trackingValid = 0), and when no valid frame arrived for `timeout_s`
/// (a stalled stream; the ROB 550 robot code used 0.1 s).

#include "balancebot/core/enum_names.hpp"
#include "balancebot/hal/backend.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace bb::live {

inline constexpr unsigned char kMocapStart1 = 0x81;
inline constexpr unsigned char kMocapStart2 = 0xA1;
inline constexpr std::size_t kMocapPayloadBytes = 36;
inline constexpr std::size_t kMocapFrameBytes = 40;

/// The payload of one frame, field by field.
struct MocapFrame {
  std::uint32_t time_us = 0;
  float x = 0, y = 0, z = 0;            ///< m, in the relay's frame
  float qx = 0, qy = 0, qz = 0, qw = 1; ///< orientation quaternion, in the relay's frame
  std::uint32_t tracking_valid = 0;     ///< 1 while the rigid body is tracked
};

/// Fletcher-16 as the relay computes it: {ck0, ck1}.
std::array<unsigned char, 2> mocap_checksum(const unsigned char* payload, std::size_t n) noexcept;
/// The 40 bytes the relay sends for `f`.
std::array<unsigned char, kMocapFrameBytes> encode_mocap_frame(const MocapFrame& f) noexcept;
/// The payload of a frame whose bytes are known to be whole and checked.
MocapFrame decode_mocap_payload(const unsigned char* payload) noexcept;

/// A byte-stream parser that finds frames anywhere in the stream: it looks
/// for the two start bytes, checks the checksum, and on a bad checksum skips
/// one byte and searches again, so a truncated frame followed by a whole one
/// loses only the truncated one. Never allocates after construction.
class MocapParser {
 public:
  struct Counters {
    std::uint64_t frames = 0;           ///< valid frames
    std::uint64_t checksum_errors = 0;  ///< a start pair followed by 38 bytes whose checksum did not match
    std::uint64_t skipped_bytes = 0;    ///< bytes outside any valid frame
    std::uint64_t truncated = 0;        ///< partial frames dropped by end_of_datagram()
  };

  /// Feeds bytes; calls on_frame(const MocapFrame&) for each valid frame, in order.
  template <class OnFrame>
  void feed(const unsigned char* data, std::size_t n, OnFrame&& on_frame) {
    for (std::size_t i = 0; i < n; ++i) {
      const unsigned char b = data[i];
      buf_[len_++] = b;
      if (len_ == 1 && b != kMocapStart1) {
        len_ = 0;
        ++counters_.skipped_bytes;
      } else if (len_ == 2 && b != kMocapStart2) {
        drop_to_next_start(1);
      } else if (len_ == kMocapFrameBytes) {
        scan(on_frame);
      }
    }
  }

  /// A datagram ended: a partial frame in it is dropped (and counted), not
  /// joined to the next datagram.
  void end_of_datagram() noexcept;

  [[nodiscard]] const Counters& counters() const { return counters_; }

 private:
  template <class OnFrame>
  void scan(OnFrame& on_frame) {
    // buf_ holds 40 bytes starting with the start pair: a frame, or a bad
    // checksum, after which the search resumes at the next start pair inside.
    const auto ck = mocap_checksum(buf_.data() + 2, kMocapPayloadBytes);
    if (ck[0] == buf_[38] && ck[1] == buf_[39]) {
      ++counters_.frames;
      on_frame(decode_mocap_payload(buf_.data() + 2));
      len_ = 0;
      return;
    }
    ++counters_.checksum_errors;
    drop_to_next_start(1);
  }
  /// Shifts buf_ to the first possible frame start at or after `from`.
  void drop_to_next_start(std::size_t from) noexcept;

  std::array<unsigned char, kMocapFrameBytes> buf_{};
  std::size_t len_ = 0;
  Counters counters_;
};

enum class MocapAxes { ned, rep103 };

/// --mocap-axes: ned (the ROB 550 relay's frames) or rep103 (x forward, y left, z up).
inline constexpr EnumNames<MocapAxes, 2> kMocapAxesNames{{{{"ned", MocapAxes::ned}, {"rep103", MocapAxes::rep103}}}};

struct MocapPose {
  double x_m = 0, y_m = 0, z_m = 0;  ///< world frame after the axes conversion
  double psi_rad = 0;                ///< heading, + counter-clockwise, in (-pi, pi]
  std::uint32_t relay_time_us = 0;   ///< the relay's own time stamp
  bool tracking_valid = false;
  double arrival_s = 0;              ///< the input's clock when the frame arrived
};

/// The pose of `f` in `axes` (see the file comment), stamped `arrival_s`.
MocapPose mocap_pose(const MocapFrame& f, MocapAxes axes, double arrival_s) noexcept;

struct MocapOptions {
  MocapAxes axes = MocapAxes::ned;
  double timeout_s = 0.1;               ///< truth absent after this long without a valid frame
  std::function<double()> clock;        ///< arrival time stamps [s]; empty: CLOCK_MONOTONIC
};

/// One pose source: a serial device or a UDP socket. Not thread-safe: call
/// poll() and truth() from one thread (the loop each tick with timeout 0, or a
/// reader thread of its own).
class MocapInput {
 public:
  /// Opens a serial device raw, 8N1, non-blocking, at `baud` (9600, 19200,
  /// 38400, 57600 — the relay's default —, 115200 or 230400).
  /// @throws std::runtime_error with the device and the system's reason.
  static MocapInput open_serial(const std::string& device, int baud = 57600, MocapOptions options = {});
  /// Binds a UDP socket on `address`:`port` (port 0: the kernel picks; see
  /// port()). Each datagram holds one or more whole frames.
  /// @throws std::runtime_error if the address is bad or cannot be bound.
  static MocapInput open_udp(const std::string& address, std::uint16_t port, MocapOptions options = {});

  MocapInput(MocapInput&& other) noexcept;
  MocapInput& operator=(MocapInput&& other) noexcept;
  MocapInput(const MocapInput&) = delete;
  MocapInput& operator=(const MocapInput&) = delete;
  ~MocapInput();

  /// Reads everything available, waiting up to `timeout_ms` (0: not at all)
  /// for the first bytes. Returns the number of valid frames read.
  /// @throws std::runtime_error if the device fails (unplugged: EIO), never
  /// for bad bytes (they are counted).
  int poll(int timeout_ms = 0);

  /// The last valid pose, if any (even a stale one).
  [[nodiscard]] const std::optional<MocapPose>& latest() const { return latest_; }
  /// Ground truth x, y, psi (t_s = arrival time, pose_only set; the other fields are zero:
  /// motion capture gives no pitch or wheel angle here), or nullopt when
  /// absent: no pose yet, tracking lost, or stale at `now_s` (default: the
  /// input's clock now).
  [[nodiscard]] std::optional<GroundTruth> truth(std::optional<double> now_s = std::nullopt) const;

  [[nodiscard]] const MocapParser::Counters& counters() const { return parser_.counters(); }
  [[nodiscard]] std::uint16_t port() const { return port_; }  ///< UDP: the bound port
  [[nodiscard]] int fd() const { return fd_; }                ///< for a caller's own poll()/epoll

 private:
  MocapInput(int fd, bool datagram, MocapOptions options);
  double now() const;

  int fd_ = -1;
  bool datagram_ = false;
  std::uint16_t port_ = 0;
  MocapOptions options_;
  MocapParser parser_;
  std::optional<MocapPose> latest_;
};

}  // namespace bb::live
