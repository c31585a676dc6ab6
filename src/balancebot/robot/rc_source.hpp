#pragma once
/// @file rc_source.hpp
/// Where the robot backend gets the radio's channels from (the DSM receiver,
/// or a script). RobotBackend::read() calls poll() once per tick.

#include "balancebot/hal/hal.hpp"

#include <array>

namespace bb {

class RcSource {
 public:
  virtual ~RcSource() = default;
  RcSource() = default;
  RcSource(const RcSource&) = delete;
  RcSource& operator=(const RcSource&) = delete;

  /// Fills `out` with the channels in SensorSample::rc order, normalised to
  /// [-1, 1]. Returns true while the link is up (the values are current);
  /// false when it is lost or was never up (`out` is then left as it was).
  /// Called from the control loop: no blocking, no allocation.
  virtual bool poll(std::array<double, kRcChannels>& out) = 0;
};

/// No radio: the link is never up.
class NoRc : public RcSource {
 public:
  bool poll(std::array<double, kRcChannels>&) override { return false; }
};

}  // namespace bb
