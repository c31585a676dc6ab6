#pragma once
/// @file startup.hpp
/// The start-up of a balancing mission, the same on every backend: the body is
/// held upright while the gyro bias is calibrated, armed, then let go; the
/// scenario's event (a step, a push) comes 2 s after the release.

#include "balancebot/control/controller_config.hpp"

namespace bb {

/// When things happen in a held start (s from the start of the run).
struct BalanceTimeline {
  double arm_s = 0.0;      ///< arm command (still held): the first tick after the bias time and 0.1 s
  double release_s = 0.0;  ///< the hand lets go, 0.05 s after the arm command
  double event_s = 0.0;    ///< the scenario's step, push, ...: 2 s after the release
};

BalanceTimeline balance_timeline(const ControllerConfig& config);

}  // namespace bb
