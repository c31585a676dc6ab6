#pragma once
/// @file scripted_backend.hpp
/// A backend that plays back recorded sensor samples (for instance the rows of
/// a telemetry.csv, runtime/replay.hpp) and captures every command written:
/// the runtime run against it must reproduce the commands of the recording.
/// Its clock is the samples' time stamps; it has no ground truth.

#include "balancebot/hal/backend.hpp"

#include <cstddef>
#include <vector>

namespace bb {

class ScriptedBackend final : public Backend {
 public:
  explicit ScriptedBackend(std::vector<SensorSample> samples);

  /// The next sample. @throws BackendError after the last one.
  SensorSample read() override;
  void write(const ActuatorCommand& cmd) override;
  void halt() noexcept override;
  [[nodiscard]] double now_s() const override;

  /// Every command written, in order (one per tick that wrote).
  [[nodiscard]] const std::vector<ActuatorCommand>& commands() const { return commands_; }
  /// Times halt() was called.
  [[nodiscard]] int halts() const { return halts_; }
  [[nodiscard]] std::size_t remaining() const { return samples_.size() - next_; }

 private:
  std::vector<SensorSample> samples_;
  std::size_t next_ = 0;
  std::vector<ActuatorCommand> commands_;
  int halts_ = 0;
};

}  // namespace bb
