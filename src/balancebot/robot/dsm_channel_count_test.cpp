// DSM resolution detection at the smallest channel counts (mutation check):
// a plausible channel set is ids 0..n-1 with n >= 2, so a two-channel radio is
// detected and decoded, and a single channel is not enough to tell the resolution.
#include "balancebot/robot/dsm.hpp"
#include "balancebot/robot/test_dsm_frames.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bb {
namespace {

using namespace dsm_test;

TEST(DsmChannelCount, TwoChannelsAreDetectedAndDecoded) {
  DsmParser p;
  const std::vector<DsmChannelValue> ch = {{0, 342}, {1, 900}};
  const Frame f = encode_dsm_frame(ch, DsmResolution::k2048, {0x00, 0xB2});
  double t = 0.0;
  DsmResult r = DsmResult::kIncomplete;
  for (int i = 0; i < 8 && r != DsmResult::kFrame; ++i, t += 0.011) r = feed_frame(p, f, t);
  ASSERT_EQ(r, DsmResult::kFrame);
  EXPECT_EQ(p.resolution(), DsmResolution::k2048);
  EXPECT_EQ(p.channels()[0], 342);
  EXPECT_EQ(p.channels()[1], 900);
  EXPECT_EQ(p.seen_mask(), 0x3u);
}

TEST(DsmChannelCount, OneChannelIsNotEnoughToDetect) {
  DsmParser p;
  const std::vector<DsmChannelValue> one = {{0, 342}};
  const Frame f = encode_dsm_frame(one, DsmResolution::k2048, {0x00, 0xB2});
  double t = 0.0;
  for (int i = 0; i < 20; ++i, t += 0.011) EXPECT_NE(feed_frame(p, f, t), DsmResult::kFrame) << i;
  EXPECT_EQ(p.resolution(), DsmResolution::kUnknown);
}

}  // namespace
}  // namespace bb
