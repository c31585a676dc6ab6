#include "balancebot/robot/dsm.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bb {

namespace {

constexpr std::uint16_t kUnusedWord = 0xFFFF;

std::uint16_t word_at(const std::array<std::uint8_t, kDsmFrameBytes>& f, int i) {
  return static_cast<std::uint16_t>((f[static_cast<std::size_t>(2 + 2 * i)] << 8) |
                                    f[static_cast<std::size_t>(3 + 2 * i)]);
}

/// Channel id of a servo word decoded with `shift` position bits (10 or 11).
int channel_id(std::uint16_t w, int shift) {
  return shift == 11 ? (w >> 11) & 0x0F : (w >> 10) & 0x3F;
}

std::uint16_t position_counts(std::uint16_t w, int shift) {
  return shift == 11 ? static_cast<std::uint16_t>(w & 0x07FF) : static_cast<std::uint16_t>((w & 0x03FF) << 1);
}

/// Receiver's "no signal" frame (seen from Orange R110X satellites; discarded
/// by librobotcontrol): bytes 1, 3, 5, 7, 9 and 11 all 0xA2.
bool is_no_signal(const std::array<std::uint8_t, kDsmFrameBytes>& f) {
  for (int i = 1; i <= 11; i += 2)
    if (f[static_cast<std::size_t>(i)] != 0xA2) return false;
  return true;
}

/// VTX control frame (ArduPilot, Betaflight): the last 4 bytes masked with
/// 0xF000F000 equal 0xE000E000. It carries no channels.
bool is_telemetry(const std::array<std::uint8_t, kDsmFrameBytes>& f) {
  const std::uint32_t tail = (std::uint32_t{f[12]} << 24) | (std::uint32_t{f[13]} << 16) |
                             (std::uint32_t{f[14]} << 8) | std::uint32_t{f[15]};
  return (tail & 0xF000F000u) == 0xE000E000u;
}

/// Ids of a frame decoded with `shift`: the mask, or nothing when an id repeats
/// or is out of range.
struct IdScan {
  std::uint32_t mask = 0;
  bool bad = false;
};

IdScan scan_ids(const std::array<std::uint8_t, kDsmFrameBytes>& f, int shift) {
  IdScan s;
  for (int i = 0; i < kDsmWordsPerFrame; ++i) {
    const std::uint16_t w = word_at(f, i);
    if (w == kUnusedWord) continue;
    const int id = channel_id(w, shift);
    if (id >= kDsmMaxChannels || (s.mask & (1u << id))) {
      s.bad = true;
      continue;
    }
    s.mask |= 1u << id;
  }
  return s;
}

/// A plausible channel set: ids 0..n-1 with n >= 2, none missing.
bool contiguous(std::uint32_t mask) { return mask != 0 && (mask & (mask + 1)) == 0 && std::popcount(mask) >= 2; }

}  // namespace

const char* to_string(DsmReject r) {
  switch (r) {
    case DsmReject::kNone: return "none";
    case DsmReject::kShort: return "short frame (gap before 16 bytes)";
    case DsmReject::kNoChannels: return "no channel words";
    case DsmReject::kBadChannelId: return "channel id out of range";
    case DsmReject::kDuplicateChannel: return "channel id repeated in one frame";
    case DsmReject::kNoSignal: return "receiver reports no signal";
    case DsmReject::kTelemetry: return "telemetry (VTX) frame";
    case DsmReject::kUndetectable: return "resolution not detectable from these frames";
  }
  return "?";
}

const char* to_string(DsmResolution r) {
  switch (r) {
    case DsmResolution::kUnknown: return "unknown";
    case DsmResolution::k1024: return "1024";
    case DsmResolution::k2048: return "2048";
  }
  return "?";
}

void DsmParser::reset() {
  const DsmParserConfig c = config_;
  *this = DsmParser(c);
}

void DsmParser::restart_detection() {
  resolution_ = DsmResolution::kUnknown;
  detect_seen_ = 0;
  ids10_ = ids11_ = 0;
  bad10_ = bad11_ = false;
  hint10_ = hint11_ = 0;
  consecutive_rejects_ = 0;
}

DsmResult DsmParser::reject(DsmReject why) {
  last_reject_ = why;
  ++stats_.rejected;
  if (why == DsmReject::kShort) ++stats_.short_frames;
  if (resolution_ != DsmResolution::kUnknown && ++consecutive_rejects_ >= config_.redetect_after_rejects)
    restart_detection();
  return DsmResult::kRejected;
}

DsmResult DsmParser::feed(std::uint8_t byte, double t_s) {
  ++stats_.bytes;
  DsmResult result = DsmResult::kIncomplete;
  const double gap = have_last_ ? t_s - last_t_ : 1e9;
  have_last_ = true;
  last_t_ = t_s;
  if (gap > config_.redetect_after_s && resolution_ != DsmResolution::kUnknown) restart_detection();
  if (gap > config_.gap_s && count_ > 0) {
    // Silence inside a frame: what we hold is the tail of a broken frame.
    count_ = 0;
    result = reject(DsmReject::kShort);
  }
  buf_[static_cast<std::size_t>(count_++)] = byte;
  if (count_ == kDsmFrameBytes) {
    count_ = 0;
    return complete_frame();
  }
  return result;
}

int DsmParser::feed(std::span<const std::uint8_t> bytes, double t_s) {
  int frames = 0;
  for (const std::uint8_t b : bytes)
    if (feed(b, t_s) == DsmResult::kFrame) ++frames;
  return frames;
}

DsmResult DsmParser::complete_frame() {
  if (is_no_signal(buf_)) return reject(DsmReject::kNoSignal);
  if (is_telemetry(buf_)) {
    // Not channel data, but not a fault of the link either.
    last_reject_ = DsmReject::kTelemetry;
    ++stats_.rejected;
    return DsmResult::kRejected;
  }
  bool any = false;
  for (int i = 0; i < kDsmWordsPerFrame; ++i) any = any || word_at(buf_, i) != kUnusedWord;
  if (!any) return reject(DsmReject::kNoChannels);

  if (resolution_ == DsmResolution::kUnknown) {
    // Detection: decode both ways; a resolution is plausible if no frame had a
    // repeated or out-of-range id under it and the ids seen form 0..n-1.
    const IdScan s10 = scan_ids(buf_, 10), s11 = scan_ids(buf_, 11);
    ids10_ |= s10.mask;
    ids11_ |= s11.mask;
    bad10_ = bad10_ || s10.bad;
    bad11_ = bad11_ || s11.bad;
    const std::uint8_t system = buf_[1];
    if (system == 0x01) ++hint10_;
    if (system == 0x12 || system == 0xA2 || system == 0xB2) ++hint11_;
    if (++detect_seen_ < std::max(1, config_.detect_frames)) return DsmResult::kDetecting;
    const bool ok10 = !bad10_ && contiguous(ids10_);
    const bool ok11 = !bad11_ && contiguous(ids11_);
    DsmResolution r = DsmResolution::kUnknown;
    if (ok10 && !ok11) r = DsmResolution::k1024;
    if (ok11 && !ok10) r = DsmResolution::k2048;
    if (ok10 && ok11) {
      // Both fit (possible for few channels): the internal receiver's system
      // byte decides, when every detection frame agreed on it.
      if (hint10_ == detect_seen_) r = DsmResolution::k1024;
      if (hint11_ == detect_seen_) r = DsmResolution::k2048;
    }
    restart_detection();
    if (r == DsmResolution::kUnknown) {
      ++stats_.detect_failures;
      return reject(DsmReject::kUndetectable);
    }
    resolution_ = r;
    ++stats_.detections;
    // The detection frames themselves are not decoded: the next frame is.
    return DsmResult::kDetecting;
  }

  const int shift = resolution_ == DsmResolution::k2048 ? 11 : 10;
  std::uint16_t mask = 0;
  std::array<std::uint16_t, kDsmMaxChannels> values = channels_;
  for (int i = 0; i < kDsmWordsPerFrame; ++i) {
    const std::uint16_t w = word_at(buf_, i);
    if (w == kUnusedWord) continue;
    const int id = channel_id(w, shift);
    if (id >= kDsmMaxChannels) return reject(DsmReject::kBadChannelId);
    if (mask & (1u << id)) return reject(DsmReject::kDuplicateChannel);
    mask = static_cast<std::uint16_t>(mask | (1u << id));
    values[static_cast<std::size_t>(id)] = position_counts(w, shift);
  }
  channels_ = values;
  seen_mask_ = static_cast<std::uint16_t>(seen_mask_ | mask);
  last_frame_mask_ = mask;
  last_header_ = {buf_[0], buf_[1]};
  last_reject_ = DsmReject::kNone;
  consecutive_rejects_ = 0;
  ++stats_.frames;
  return DsmResult::kFrame;
}

std::array<std::uint8_t, kDsmFrameBytes> encode_dsm_frame(std::span<const DsmChannelValue> channels,
                                                          DsmResolution resolution,
                                                          std::array<std::uint8_t, 2> header, bool phase) {
  if (resolution == DsmResolution::kUnknown) throw std::invalid_argument("encode_dsm_frame: resolution unknown");
  if (channels.size() > static_cast<std::size_t>(kDsmWordsPerFrame))
    throw std::invalid_argument("encode_dsm_frame: at most 7 channels per frame, got " +
                                std::to_string(channels.size()));
  std::array<std::uint8_t, kDsmFrameBytes> f{};
  f.fill(0xFF);
  f[0] = header[0];
  f[1] = header[1];
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const DsmChannelValue& c = channels[i];
    if (c.id < 0 || c.id >= kDsmMaxChannels)
      throw std::invalid_argument("encode_dsm_frame: channel id " + std::to_string(c.id) + " out of 0.." +
                                  std::to_string(kDsmMaxChannels - 1));
    if (c.counts > kDsmCountsMax)
      throw std::invalid_argument("encode_dsm_frame: counts " + std::to_string(c.counts) + " above 2047");
    std::uint16_t w = 0;
    if (resolution == DsmResolution::k2048) {
      w = static_cast<std::uint16_t>((phase ? 0x8000 : 0) | (c.id << 11) | c.counts);
    } else {
      w = static_cast<std::uint16_t>((c.id << 10) | (c.counts >> 1));
    }
    f[2 + 2 * i] = static_cast<std::uint8_t>(w >> 8);
    f[3 + 2 * i] = static_cast<std::uint8_t>(w & 0xFF);
  }
  return f;
}

double normalise_dsm(const DsmChannelCalibration& cal, double counts) {
  if (!(cal.min < cal.center && cal.center < cal.max)) return 0.0;
  double v = 0.0;
  if (counts > cal.center) v = (counts - cal.center) / (cal.max - cal.center);
  if (counts < cal.center) v = (counts - cal.center) / (cal.center - cal.min);
  v = std::clamp(v, -1.0, 1.0);
  return cal.reverse ? -v : v;
}

std::string check_dsm_channel_calibration(const DsmChannelCalibration& cal) {
  std::ostringstream os;
  if (!std::isfinite(cal.min) || !std::isfinite(cal.center) || !std::isfinite(cal.max)) {
    os << "min, center and max must be finite numbers";
  } else if (cal.min < 0 || cal.max > kDsmCountsMax) {
    os << "min and max must lie in 0.." << kDsmCountsMax << " counts, got " << cal.min << " and " << cal.max;
  } else if (!(cal.min < cal.center)) {
    os << "min " << cal.min << " must be below center " << cal.center;
  } else if (!(cal.center < cal.max)) {
    os << "center " << cal.center << " must be below max " << cal.max;
  }
  return os.str();
}

}  // namespace bb
