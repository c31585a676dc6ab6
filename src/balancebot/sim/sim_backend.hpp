#pragma once
/// @file sim_backend.hpp
/// The simulator as a runtime backend (hal/backend.hpp): read() advances the
/// physics by one control period (not before tick 0), runs the set-up's hook
/// (a hand holding the robot, scripted RC, pushes) and samples the sensors;
/// write() holds the command over the next period; truth() is the plant's state.
///
/// Tick k samples at t = k dt (sim time). With `realtime`, read() first sleeps
/// until k dt has passed on the wall clock since the first read(), and now_s()
/// is that wall clock: the simulated robot then runs at the robot's pace and the
/// runtime's deadline accounting measures real time. Otherwise now_s() is the
/// simulated time and every tick takes no time.

#include "balancebot/hal/backend.hpp"
#include "balancebot/sim/simulator.hpp"

#include <chrono>
#include <cstdint>
#include <functional>

namespace bb {

class SimBackend final : public Backend {
 public:
  /// Called at the start of every tick, before the sensors are sampled, with the tick's time k dt.
  using Hook = std::function<void(Simulator&, double t_s)>;

  SimBackend(Simulator& sim, double dt_s, Hook before_sample = {}, bool realtime = false);

  SensorSample read() override;
  void write(const ActuatorCommand& cmd) override;
  void halt() noexcept override;
  [[nodiscard]] double now_s() const override;
  [[nodiscard]] std::optional<GroundTruth> truth() const override { return truth_; }

  [[nodiscard]] Simulator& simulator() { return sim_; }
  [[nodiscard]] std::int64_t ticks() const { return k_; }

 private:
  Simulator& sim_;
  double dt_s_;
  Hook hook_;
  bool realtime_;
  std::int64_t k_ = 0;
  GroundTruth truth_;
  std::chrono::steady_clock::time_point wall0_{};
};

}  // namespace bb
