#pragma once
/// @file rc_source.hpp
/// Where the robot backend gets the radio's channels from: a DSM satellite
/// receiver on the robot (dsm_receiver.hpp), a script, or a fake in tests.
/// RobotBackend::read() calls poll() once per tick.

#include "balancebot/hal/hal.hpp"

#include <array>

namespace bb {

class RcSource {
 public:
  virtual ~RcSource() = default;
  RcSource() = default;
  RcSource(const RcSource&) = delete;
  RcSource& operator=(const RcSource&) = delete;

  /// Fills `channels` with the latest channels in SensorSample::rc order,
  /// normalised to [-1, 1]. Returns true while the link is up (the values are
  /// current); false when it is lost or was never up. `now_s` is the
  /// backend's clock (link timeouts). Called from the control loop: no
  /// blocking, no allocation.
  virtual bool poll(std::array<double, kRcChannels>& channels, double now_s) = 0;
};

/// No radio: the link is never up.
class NoRc : public RcSource {
 public:
  bool poll(std::array<double, kRcChannels>&, double) override { return false; }
};

}  // namespace bb
