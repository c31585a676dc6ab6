#include "balancebot/sim/sim_backend.hpp"

#include <cmath>
#include <thread>
#include <utility>

namespace bb {

SimBackend::SimBackend(Simulator& sim, double dt_s, Hook before_sample, bool realtime)
    : sim_(sim), dt_s_(dt_s), hook_(std::move(before_sample)), realtime_(realtime) {}

SensorSample SimBackend::read() {
  if (k_ > 0) sim_.advance(dt_s_);
  const double t = tick_time(k_, dt_s_);
  if (realtime_) {
    if (k_ == 0) wall0_ = std::chrono::steady_clock::now();
    std::this_thread::sleep_until(
        wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(t)));
  }
  if (hook_) hook_(sim_, t);
  SensorSample s = sim_.sample();
  s.t_s = t;  // the tick's time, exact (the simulator's clock sums periods)
  truth_ = sim_.truth();
  ++k_;
  return s;
}

void SimBackend::write(const ActuatorCommand& cmd) { sim_.command(cmd); }

void SimBackend::halt() noexcept { sim_.command(ActuatorCommand{0.0, 0.0, false}); }

double SimBackend::now_s() const {
  if (!realtime_) return sim_.time_s();
  if (k_ == 0) return 0.0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
}

}  // namespace bb
