#pragma once
/// @file rc_source.hpp
/// Where the robot backend gets its radio-control sticks from: a DSM satellite
/// receiver on the robot (dsm_receiver.hpp), or a fake in tests.

#include "balancebot/hal/hal.hpp"

#include <array>

namespace bb {

class RcSource {
 public:
  virtual ~RcSource() = default;
  /// Reads what arrived, fills the latest normalised channels in [-1,1]; returns link valid.
  virtual bool poll(std::array<double, kRcChannels>& channels, double now_s) = 0;
};

}  // namespace bb
