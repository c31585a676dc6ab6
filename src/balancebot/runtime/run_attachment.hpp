#pragma once
/// @file run_attachment.hpp
/// What the command line attaches to a run at its edge: the ground station of
/// `sim --realtime --live` (station/station.hpp attach_station) sees every
/// row, may arm and disarm, and drives, tunes and switches the controller
/// through LiveControl. The run knows only this interface, so the layers that
/// run a mission do not depend on the station.

#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/runtime/live_control.hpp"
#include "balancebot/runtime/startup.hpp"

#include <nlohmann/json.hpp>

namespace bb {

class RunAttachment {
 public:
  virtual ~RunAttachment() = default;
  /// A sink that passes each row on to `inner` (may be null) and takes its own copy.
  [[nodiscard]] virtual TelemetrySink* tee(TelemetrySink* inner) = 0;
  [[nodiscard]] virtual ArmRequests& arm_requests() = 0;
  [[nodiscard]] virtual LiveControl& control() = 0;
  /// Called when the run's loop has ended, before the summary.
  virtual void stop() = 0;
  /// What summary.json says of it (its "live" key).
  [[nodiscard]] virtual nlohmann::json summary() const = 0;
};

}  // namespace bb
