#include "balancebot/hal/scripted_backend.hpp"

#include <string>
#include <utility>

namespace bb {

ScriptedBackend::ScriptedBackend(std::vector<SensorSample> samples) : samples_(std::move(samples)) {
  commands_.reserve(samples_.size());
}

SensorSample ScriptedBackend::read() {
  if (next_ >= samples_.size())
    throw BackendError("scripted backend: no sample left after " + std::to_string(samples_.size()) + " ticks");
  return samples_[next_++];
}

void ScriptedBackend::write(const ActuatorCommand& cmd) { commands_.push_back(cmd); }

void ScriptedBackend::halt() noexcept { ++halts_; }

double ScriptedBackend::now_s() const { return next_ == 0 ? 0.0 : samples_[next_ - 1].t_s; }

}  // namespace bb
