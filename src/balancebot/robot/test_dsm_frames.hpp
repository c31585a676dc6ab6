#pragma once
/// @file test_dsm_frames.hpp
/// Tests only: DSM frames fed to a DsmParser byte by byte at the wire's pace,
/// for the parser's tests.

#include "balancebot/robot/dsm.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace bb::dsm_test {

using Frame = std::array<std::uint8_t, kDsmFrameBytes>;

inline constexpr double kByteS = 10.0 / 115200.0;  // 8N1: 10 bits per byte = 86.8 us
inline constexpr double kFrame11msS = 0.011;

/// Feeds a frame byte by byte at wire speed starting at t0; returns the result of the last byte.
inline DsmResult feed_frame(DsmParser& p, const Frame& f, double t0) {
  DsmResult r = DsmResult::kIncomplete;
  for (int i = 0; i < kDsmFrameBytes; ++i) r = p.feed(f[static_cast<std::size_t>(i)], t0 + i * kByteS);
  return r;
}

/// Feeds `n` frames `f`, each `period_s` after the one before, the first
/// `period_s` after `t` (which ends at the last one's start); returns the last
/// frame's result.
inline DsmResult feed_frames(DsmParser& p, const Frame& f, int n, double& t, double period_s = kFrame11msS) {
  DsmResult r = DsmResult::kIncomplete;
  for (int i = 0; i < n; ++i) r = feed_frame(p, f, t += period_s);
  return r;
}

}  // namespace bb::dsm_test
