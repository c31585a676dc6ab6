#pragma once
/// @file balance_kernel.hpp
/// The simulator kernel as the benchmarks time it: the runtime's tick loop
/// (runtime/runtime.hpp) around the simulated robot of `cfg` holding its
/// balance (held, armed at 1.2 s, released) for `duration_s`, and nothing
/// else: no configuration file, no design beyond `constants`, no summary, no
/// output. `seed` seeds the simulated sensors' noise (SimOptions::seed).
/// Header-only: only benchmarks use it (runtime_loop_bench.cpp,
/// sweep/sweep_bench.cpp).

#include "balancebot/config/config.hpp"
#include "balancebot/runtime/runtime.hpp"
#include "balancebot/sim/sim_backend.hpp"

namespace bb {

inline RunResult run_balance_kernel(const Config& cfg, const ControlConstants& constants, double duration_s, std::uint64_t seed = 1) {
  SimOptions so;
  so.seed = seed;
  so.control_dt_s = cfg.control.dt_s;
  Simulator sim(plant_config(cfg), so);
  SimBackend backend(sim, cfg.control.dt_s);
  HoldMission mission;
  RuntimeOptions ro;
  ro.dt_s = cfg.control.dt_s;
  ro.duration_s = duration_s;
  ro.startup.arm_at_s = 1.2;
  return run_mission(backend, mission, constants, ro);
}

}  // namespace bb
