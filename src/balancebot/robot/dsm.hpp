#pragma once
/// @file dsm.hpp
/// Spektrum DSM2/DSMX satellite ("remote") receiver serial protocol: a pure,
/// allocation-free byte parser, a frame encoder (for tests, fakes and the
/// processor-in-the-loop pseudo-terminal) and the per-channel calibration that
/// maps raw positions to [-1, 1].
///
/// Wire format (Spektrum "Remote Receiver Interfacing", rev A/P3 §8; the same
/// layout is decoded by librobotcontrol's dsm.c and ArduPilot's
/// AP_RCProtocol_DSM): 115200 baud 8N1, one frame of 16 bytes every 11 ms or
/// 22 ms, with no start marker: a 2-byte header (fades and, for an internal
/// receiver, the "system" byte) then 7 big-endian 16-bit servo words.
///   - 2048 mode (11-bit): bit 15 phase ("second frame") flag, bits 14..11
///     channel id, bits 10..0 position 0..2047.
///   - 1024 mode (10-bit): bits 15..10 channel id, bits 9..0 position 0..1023.
///   - 0xFFFF is an unused word.
/// A frame takes 16 x 86.8 us = 1.39 ms on the wire, so consecutive frames are
/// separated by a silence of at least 9.6 ms; the parser finds frame starts
/// from that gap in the byte arrival times (DsmParserConfig::gap_s).
///
/// Positions are reported in 11-bit counts whatever the resolution (a 1024-mode
/// position is doubled), so one calibration serves both.

#include "balancebot/hal/hal.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace bb {

inline constexpr int kDsmFrameBytes = 16;
inline constexpr int kDsmWordsPerFrame = 7;
/// Channel ids 0..11 are accepted (DSMX 2048 mode carries up to 12 channels in
/// two frames); a frame naming a higher id is rejected.
inline constexpr int kDsmMaxChannels = 12;
inline constexpr int kDsmCountsMax = 2047;  ///< largest position [11-bit counts]

enum class DsmResolution : std::uint8_t {
  kUnknown = 0,
  k1024 = 10,  ///< 10-bit positions (DSM2 22 ms)
  k2048 = 11,  ///< 11-bit positions (DSM2 11 ms, DSMX)
};

/// What one byte fed to the parser completed.
enum class DsmResult : std::uint8_t {
  kIncomplete,  ///< byte stored; the frame is not complete yet
  kFrame,       ///< a valid frame was decoded: channels() updated
  kDetecting,   ///< a well-formed frame was consumed to detect the resolution
  kRejected,    ///< a frame was refused; last_reject() says why
};

/// Why the last frame was refused.
enum class DsmReject : std::uint8_t {
  kNone,
  kShort,             ///< a gap arrived before 16 bytes: partial frame dropped
  kNoChannels,        ///< every servo word was 0xFFFF
  kBadChannelId,      ///< a channel id >= kDsmMaxChannels
  kDuplicateChannel,  ///< the same channel id twice in one frame
  kNoSignal,          ///< the receiver's "no signal" frame (bytes 1,3,..,11 all 0xA2)
  kTelemetry,         ///< a VTX/telemetry frame, not channel data
  kUndetectable,      ///< the detection frames fit neither or both resolutions
};

const char* to_string(DsmReject r);
const char* to_string(DsmResolution r);

struct DsmParserConfig {
  double gap_s = 0.005;          ///< silence that starts a new frame [s] (> byte time, < 9.6 ms)
  int detect_frames = 4;         ///< well-formed frames used to detect the resolution (>= 1)
  double redetect_after_s = 1.0; ///< silence after which the resolution is detected again [s]
  int redetect_after_rejects = 8;///< consecutive rejected frames that restart detection
};

struct DsmStats {
  std::uint32_t bytes = 0;
  std::uint32_t frames = 0;      ///< valid frames decoded
  std::uint32_t rejected = 0;    ///< frames refused (any reason)
  std::uint32_t short_frames = 0;
  std::uint32_t detections = 0;  ///< successful resolution detections
  std::uint32_t detect_failures = 0;
};

/// Pure DSM byte-stream parser: no allocation, no I/O, no clock reads; feed it
/// each byte with its arrival time (any monotonic clock, seconds).
class DsmParser {
 public:
  explicit DsmParser(DsmParserConfig config = {}) : config_(config) {}

  /// Feeds one byte that arrived at t_s. Bytes passed together in one read may
  /// share a timestamp: only a gap > gap_s starts a frame, and 16 bytes end one.
  DsmResult feed(std::uint8_t byte, double t_s);

  /// Feeds a buffer that arrived at t_s; returns how many valid frames it completed.
  int feed(std::span<const std::uint8_t> bytes, double t_s);

  /// Forgets the resolution, the partial frame and the channels.
  void reset();

  [[nodiscard]] DsmResolution resolution() const { return resolution_; }
  /// Latest position of each channel id [11-bit counts]; valid where seen_mask() has its bit.
  [[nodiscard]] const std::array<std::uint16_t, kDsmMaxChannels>& channels() const { return channels_; }
  [[nodiscard]] std::uint16_t seen_mask() const { return seen_mask_; }
  /// Channel ids present in the last valid frame.
  [[nodiscard]] std::uint16_t last_frame_mask() const { return last_frame_mask_; }
  /// The 2 header bytes of the last valid frame (fades, system).
  [[nodiscard]] std::array<std::uint8_t, 2> last_header() const { return last_header_; }
  [[nodiscard]] DsmReject last_reject() const { return last_reject_; }
  [[nodiscard]] const DsmStats& stats() const { return stats_; }
  [[nodiscard]] const DsmParserConfig& config() const { return config_; }

 private:
  DsmResult complete_frame();
  DsmResult reject(DsmReject why);
  void restart_detection();

  DsmParserConfig config_;
  std::array<std::uint8_t, kDsmFrameBytes> buf_{};
  int count_ = 0;
  bool have_last_ = false;
  double last_t_ = 0.0;
  DsmResolution resolution_ = DsmResolution::kUnknown;
  // Resolution detection: channel ids seen when decoding as 10-bit and as 11-bit.
  int detect_seen_ = 0;
  std::uint32_t ids10_ = 0, ids11_ = 0;
  bool bad10_ = false, bad11_ = false;
  int hint10_ = 0, hint11_ = 0;  ///< frames whose system byte names the resolution
  int consecutive_rejects_ = 0;
  std::array<std::uint16_t, kDsmMaxChannels> channels_{};
  std::uint16_t seen_mask_ = 0;
  std::uint16_t last_frame_mask_ = 0;
  std::array<std::uint8_t, 2> last_header_{};
  DsmReject last_reject_ = DsmReject::kNone;
  DsmStats stats_;
};

/// One channel of a frame to encode.
struct DsmChannelValue {
  int id = 0;                ///< 0..kDsmMaxChannels-1
  std::uint16_t counts = 0;  ///< position [11-bit counts]; halved in 1024 mode
};

/// Encodes one 16-byte frame with up to 7 channels (unused words 0xFFFF).
/// header = {fades, system}; `phase` sets bit 15 of every 2048-mode word (the
/// second frame of a >7-channel set).
/// @throws std::invalid_argument for more than 7 channels, an id out of range,
///         counts > 2047 or an unknown resolution.
std::array<std::uint8_t, kDsmFrameBytes> encode_dsm_frame(std::span<const DsmChannelValue> channels,
                                                          DsmResolution resolution,
                                                          std::array<std::uint8_t, 2> header = {0x00, 0xB2},
                                                          bool phase = false);

/// Calibration of one channel, in 11-bit counts (min < center < max).
/// Spektrum's nominal +-100 % travel is 1100..1900 us, i.e. about 338..1710
/// counts with 1024 at centre (us = 903 + counts x 1194/2048); these are the
/// defaults until `balancebot rc-calibrate` measures the real radio.
struct DsmChannelCalibration {
  double min = 338.0;
  double center = 1024.0;
  double max = 1710.0;
  bool reverse = false;  ///< negate the normalised value
};

/// The receiver's calibration and which DSM channel feeds each RC slot.
struct DsmCalibration {
  std::array<DsmChannelCalibration, kDsmMaxChannels> channels{};
  /// DSM channel id feeding each RcChannel slot (throttle, turn, arm, mode,
  /// aux1, aux2); -1 = none (reads 0). The default drives with the elevator
  /// stick (id 2) and turns with the aileron stick (id 1), as librobotcontrol's
  /// rc_balance does; arm = gear (4), mode = aux1 (5), aux1 = throttle (0),
  /// aux2 = rudder (3).
  std::array<int, kRcChannels> map = {2, 1, 4, 5, 0, 3};
};

/// Maps a position to [-1, 1]: (v - center)/(max - center) above the centre,
/// (v - center)/(center - min) below it, clamped, negated when `reverse`.
/// A channel whose min < center < max does not hold returns 0.
double normalise_dsm(const DsmChannelCalibration& cal, double counts);

/// Checks one channel's calibration; returns an empty string when good,
/// otherwise the reason (e.g. "min 900 must be below center 800").
std::string check_dsm_channel_calibration(const DsmChannelCalibration& cal);

}  // namespace bb
