#include "balancebot/robot/dsm.hpp"

#include "balancebot/robot/dsm_calibration_file.hpp"
#include "balancebot/robot/test_dsm_frames.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bb {
namespace {

using namespace dsm_test;

std::vector<DsmChannelValue> six_channels() {
  // Counts chosen so every bit pattern differs: throttle low, sticks around centre.
  return {{0, 342}, {1, 1100}, {2, 900}, {3, 1024}, {4, 1706}, {5, 512}};
}

TEST(DsmParser, Detects2048AndDecodesChannels) {
  DsmParser p;
  const auto ch = six_channels();
  const Frame f = encode_dsm_frame(ch, DsmResolution::k2048, {0x00, 0xB2});
  double t = 0.0;
  // The first detect_frames (4) frames only detect the resolution.
  for (int i = 0; i < 4; ++i, t += kFrame11msS) EXPECT_EQ(feed_frame(p, f, t), DsmResult::kDetecting) << i;
  EXPECT_EQ(p.resolution(), DsmResolution::k2048);
  EXPECT_EQ(p.stats().frames, 0u);
  EXPECT_EQ(feed_frame(p, f, t), DsmResult::kFrame);
  for (const auto& c : ch) EXPECT_EQ(p.channels()[static_cast<std::size_t>(c.id)], c.counts) << "id " << c.id;
  EXPECT_EQ(p.seen_mask(), 0x3F);
  EXPECT_EQ(p.last_header()[1], 0xB2);
}

TEST(DsmParser, Detects1024AndDoublesPositions) {
  DsmParser p;
  const auto ch = six_channels();
  const Frame f = encode_dsm_frame(ch, DsmResolution::k1024, {0x00, 0x01});
  // A 1024 word is id << 10 | pos; e.g. id 1, 1100 counts -> pos 550 -> 0x0400 | 550 = 0x0626.
  EXPECT_EQ(f[4], 0x06);
  EXPECT_EQ(f[5], 0x26);
  double t = 0.0;
  for (int i = 0; i < 4; ++i, t += 0.022) feed_frame(p, f, t);
  EXPECT_EQ(p.resolution(), DsmResolution::k1024);
  ASSERT_EQ(feed_frame(p, f, t), DsmResult::kFrame);
  // 10-bit positions come back doubled: 11-bit counts rounded down to even.
  for (const auto& c : ch)
    EXPECT_EQ(p.channels()[static_cast<std::size_t>(c.id)], (c.counts / 2) * 2) << "id " << c.id;
}

TEST(DsmParser, ResolutionDetectionDoesNotNeedTheSystemByte) {
  // An external receiver sends a fade count in bytes 0-1: no system byte to go by.
  for (const DsmResolution r : {DsmResolution::k1024, DsmResolution::k2048}) {
    DsmParser p;
    const Frame f = encode_dsm_frame(six_channels(), r, {0x00, 0x37});
    double t = 0.0;
    for (int i = 0; i < 5; ++i, t += 0.022) feed_frame(p, f, t);
    EXPECT_EQ(p.resolution(), r);
    EXPECT_EQ(p.stats().frames, 1u);
  }
}

TEST(DsmParser, TwelveChannelsOverTwoFrames) {
  DsmParser p;
  std::vector<DsmChannelValue> a, b;
  for (int id = 0; id < 7; ++id) a.push_back({id, static_cast<std::uint16_t>(300 + 100 * id)});
  for (int id = 7; id < 12; ++id) b.push_back({id, static_cast<std::uint16_t>(300 + 100 * id)});
  const Frame fa = encode_dsm_frame(a, DsmResolution::k2048, {0, 0xB2}, false);
  const Frame fb = encode_dsm_frame(b, DsmResolution::k2048, {0, 0xB2}, true);
  double t = 0.0;
  for (int i = 0; i < 6; ++i, t += kFrame11msS) feed_frame(p, i % 2 ? fb : fa, t);
  EXPECT_EQ(p.resolution(), DsmResolution::k2048);
  EXPECT_EQ(p.seen_mask(), 0x0FFF);
  for (int id = 0; id < 12; ++id) EXPECT_EQ(p.channels()[static_cast<std::size_t>(id)], 300 + 100 * id);
}

TEST(DsmParser, SyncsOnTheGapAfterStartingMidFrame) {
  DsmParser p;
  const Frame f = encode_dsm_frame(six_channels(), DsmResolution::k2048);
  // The port opened while a frame was on the wire: only its last 7 bytes arrive.
  double t = 0.0;
  for (int i = 9; i < 16; ++i) p.feed(f[static_cast<std::size_t>(i)], t + i * kByteS);
  t += kFrame11msS;
  // The gap before the next frame drops those 7 bytes as a short frame.
  EXPECT_EQ(p.feed(f[0], t), DsmResult::kRejected);
  EXPECT_EQ(p.last_reject(), DsmReject::kShort);
  for (int i = 1; i < 16; ++i) p.feed(f[static_cast<std::size_t>(i)], t + i * kByteS);
  feed_frames(p, f, 4, t);
  EXPECT_EQ(p.stats().frames, 1u);
  EXPECT_EQ(p.channels()[1], 1100);
}

TEST(DsmParser, FramesReadTogetherWithOneTimestampStillDecode) {
  // A reader that was late gets two frames in one read(): both are decoded by count.
  DsmParser p;
  const Frame f = encode_dsm_frame(six_channels(), DsmResolution::k2048);
  std::array<std::uint8_t, 6 * kDsmFrameBytes> burst{};
  for (std::size_t i = 0; i < burst.size(); ++i) burst[i] = f[i % kDsmFrameBytes];
  EXPECT_EQ(p.feed(burst, 0.5), 2);  // 4 detection frames, then 2 decoded
  EXPECT_EQ(p.stats().frames, 2u);
}

class DsmBadFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    good_ = encode_dsm_frame(six_channels(), DsmResolution::k2048);
    feed_frames(p_, good_, 5, t_);
    ASSERT_EQ(p_.stats().frames, 1u);
  }
  /// Feeds `f` and checks it is refused for `why` and changed no channel.
  void expect_rejected(const Frame& f, DsmReject why) {
    const auto before = p_.channels();
    EXPECT_EQ(feed_frame(p_, f, t_ += kFrame11msS), DsmResult::kRejected);
    EXPECT_EQ(p_.last_reject(), why) << to_string(p_.last_reject());
    EXPECT_EQ(p_.channels(), before);
    // A good frame afterwards is accepted again.
    EXPECT_EQ(feed_frame(p_, good_, t_ += kFrame11msS), DsmResult::kFrame);
  }
  DsmParser p_;
  Frame good_{};
  double t_ = 0.0;
};

TEST_F(DsmBadFrames, DuplicateChannelId) {
  Frame f = good_;
  f[4] = f[2];  // word 1 := word 0's id
  f[5] = 0x10;
  expect_rejected(f, DsmReject::kDuplicateChannel);
}

TEST_F(DsmBadFrames, ChannelIdOutOfRange) {
  Frame f = good_;
  f[14] = 0x70;  // last word: id 14
  f[15] = 0x00;
  expect_rejected(f, DsmReject::kBadChannelId);
}

TEST_F(DsmBadFrames, NoChannelWords) {
  Frame f{};
  f.fill(0xFF);
  f[0] = 0;
  f[1] = 0xB2;
  expect_rejected(f, DsmReject::kNoChannels);
}

TEST_F(DsmBadFrames, NoSignalFrame) {
  Frame f = good_;
  for (int i = 1; i <= 11; i += 2) f[static_cast<std::size_t>(i)] = 0xA2;
  expect_rejected(f, DsmReject::kNoSignal);
}

TEST_F(DsmBadFrames, TelemetryFrame) {
  Frame f = good_;
  f[12] = 0xE1;
  f[14] = 0xE2;
  expect_rejected(f, DsmReject::kTelemetry);
}

TEST_F(DsmBadFrames, ByteLostInsideAFrame) {
  // 15 bytes then silence: the short frame is dropped when the next one starts.
  const auto before = p_.channels();
  t_ += kFrame11msS;
  for (int i = 0; i < 15; ++i) p_.feed(good_[static_cast<std::size_t>(i)], t_ + i * kByteS);
  EXPECT_EQ(p_.feed(good_[0], t_ + kFrame11msS), DsmResult::kRejected);
  EXPECT_EQ(p_.last_reject(), DsmReject::kShort);
  EXPECT_EQ(p_.channels(), before);
}

TEST(DsmParser, RedetectsAfterSilence) {
  DsmParser p;
  double t = 0.0;
  const Frame f2048 = encode_dsm_frame(six_channels(), DsmResolution::k2048);
  feed_frames(p, f2048, 5, t);
  ASSERT_EQ(p.resolution(), DsmResolution::k2048);
  // The radio was re-bound in 1024 mode: after more than redetect_after_s of
  // silence the parser detects again instead of misreading the new frames.
  t += 2.0;
  const Frame f1024 = encode_dsm_frame(six_channels(), DsmResolution::k1024, {0, 0x01});
  feed_frames(p, f1024, 5, t, 0.022);
  EXPECT_EQ(p.resolution(), DsmResolution::k1024);
  EXPECT_EQ(p.channels()[1], 1100);
}

TEST(DsmParser, UndetectableFramesAreRejectedAndDetectionRestarts) {
  DsmParser p;
  // Channel ids 0 and 5 only: neither decoding gives a 0..n-1 set.
  const std::vector<DsmChannelValue> odd = {{0, 100}, {5, 100}};
  const Frame f = encode_dsm_frame(odd, DsmResolution::k2048, {0, 0x37});
  double t = 0.0;
  EXPECT_EQ(feed_frames(p, f, 4, t), DsmResult::kRejected);
  EXPECT_EQ(p.last_reject(), DsmReject::kUndetectable);
  EXPECT_EQ(p.resolution(), DsmResolution::kUnknown);
  EXPECT_EQ(p.stats().detect_failures, 1u);
}

TEST(DsmEncoder, RefusesBadInput) {
  std::vector<DsmChannelValue> eight(8);
  for (int i = 0; i < 8; ++i) eight[static_cast<std::size_t>(i)].id = i;
  EXPECT_THROW(encode_dsm_frame(eight, DsmResolution::k2048), std::invalid_argument);
  const std::vector<DsmChannelValue> bad_id = {{12, 0}};
  EXPECT_THROW(encode_dsm_frame(bad_id, DsmResolution::k2048), std::invalid_argument);
  const std::vector<DsmChannelValue> bad_counts = {{0, 2048}};
  EXPECT_THROW(encode_dsm_frame(bad_counts, DsmResolution::k2048), std::invalid_argument);
  EXPECT_THROW(encode_dsm_frame({}, DsmResolution::kUnknown), std::invalid_argument);
}

TEST(DsmNormalise, PiecewiseAroundTheCentreAndClamped) {
  const DsmChannelCalibration c{300.0, 1000.0, 1800.0, false};
  // Above the centre: (v - 1000) / (1800 - 1000); below: (v - 1000) / (1000 - 300).
  EXPECT_DOUBLE_EQ(normalise_dsm(c, 1000.0), 0.0);
  EXPECT_DOUBLE_EQ(normalise_dsm(c, 1400.0), 0.5);
  EXPECT_DOUBLE_EQ(normalise_dsm(c, 650.0), -0.5);
  EXPECT_DOUBLE_EQ(normalise_dsm(c, 1800.0), 1.0);
  EXPECT_DOUBLE_EQ(normalise_dsm(c, 2000.0), 1.0);
  EXPECT_DOUBLE_EQ(normalise_dsm(c, 0.0), -1.0);
  DsmChannelCalibration r = c;
  r.reverse = true;
  EXPECT_DOUBLE_EQ(normalise_dsm(r, 1400.0), -0.5);
  const DsmChannelCalibration broken{900.0, 800.0, 1000.0, false};
  EXPECT_DOUBLE_EQ(normalise_dsm(broken, 950.0), 0.0);
  EXPECT_NE(check_dsm_channel_calibration(broken).find("min 900 must be below center 800"), std::string::npos);
  EXPECT_TRUE(check_dsm_channel_calibration(c).empty());
}

TEST(DsmCalibrationFile, RoundTripsAndKeepsDefaultsForUnlistedChannels) {
  DsmCalibration cal;
  cal.channels[2] = {350.0, 1020.0, 1700.0, true};
  cal.map[kRcThrottle] = 0;
  const std::string text = format_dsm_calibration(cal, 0b100, DsmResolution::k2048);
  EXPECT_NE(text.find("2: {min: 350, center: 1020, max: 1700, reverse: true}"), std::string::npos) << text;
  EXPECT_EQ(text.find("\n  0:"), std::string::npos) << "only seen channels are listed";
  const DsmCalibration back = parse_dsm_calibration(text, "cal.yaml");
  EXPECT_EQ(back.channels[2].min, 350.0);
  EXPECT_TRUE(back.channels[2].reverse);
  EXPECT_EQ(back.channels[0].center, DsmChannelCalibration{}.center);
  EXPECT_EQ(back.map, cal.map);
}

TEST(DsmCalibrationFile, WritesEveryBitOfEachPosition) {
  // Positions need not be whole counts (a 1024-mode receiver's are doubled, a
  // calibration may be averaged). With 6 significant digits the file held
  // 1024 for 1023.9999999 (and 1024 for the centre): refused when read back.
  DsmCalibration cal;
  cal.channels[0] = {1023.9999999, 1024.0, 1700.123456789, false};
  cal.channels[1] = {0.1 + 0.2, 1000.0 / 3.0, 2046.9999999999998, true};
  const DsmCalibration back = parse_dsm_calibration(format_dsm_calibration(cal), "cal.yaml");
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.channels[i].min, cal.channels[i].min) << i;
    EXPECT_EQ(back.channels[i].center, cal.channels[i].center) << i;
    EXPECT_EQ(back.channels[i].max, cal.channels[i].max) << i;
  }
}

TEST(DsmCalibrationFile, BadFilesNameLineKeyAndReason) {
  struct Case {
    const char* text;
    const char* expect;
  };
  const Case cases[] = {
      {"channels:\n  0: {min: 300, center: 1000, max: 3000}\n", "cal.yaml:2:6: channels.0: min and max must lie in 0..2047"},
      {"channels:\n  0: {min: 1100, center: 1000, max: 1800}\n", "channels.0: min 1100 must be below center 1000"},
      {"channels:\n  0: {min: 300, center: 1000}\n", "channels.0.max: missing"},
      {"channels:\n  0: {min: 300, centre: 1000, max: 1800}\n", "channels.0.centre: unknown key"},
      {"channels:\n  12: {min: 300, center: 1000, max: 1800}\n", "channels.12: channel id must be 0..11"},
      {"channels:\n  0: {min: abc, center: 1000, max: 1800}\n", "channels.0.min: expected a finite number, got 'abc'"},
      {"channels: {}\nmap: {steer: 1}\n", "map.steer: unknown slot"},
      {"channels: {}\nmap: {turn: 12}\n", "map.turn: must be a channel id 0..11 or -1, got 12"},
      {"chanels: {}\n", "cal.yaml:1:1: chanels: unknown key"},
      {"resolution: 4096\nchannels: {}\n", "resolution: must be 1024 or 2048"},
      {"channels: [1, 2\n", "not valid YAML"},
  };
  for (const Case& c : cases) {
    try {
      parse_dsm_calibration(c.text, "cal.yaml");
      ADD_FAILURE() << "accepted: " << c.text;
    } catch (const DsmCalibrationError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(load_dsm_calibration("/nonexistent/cal.yaml"), DsmCalibrationError);
}

}  // namespace
}  // namespace bb
