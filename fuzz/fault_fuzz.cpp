// Fuzz target: `--fault KIND@T[:DURATION[:VALUE]]` (parse_fault), then the
// accepted fault injected into the simulator. A refused text is
// std::invalid_argument: clean. An accepted one must lie in the documented
// ranges (sim/faults.hpp) and must run in the simulator without a sanitizer
// report (the signed overflow of issue 14 was in the simulator's use of VALUE);
// its start is moved to t = 0 so that a few ticks reach it.
#include "balancebot/config/config.hpp"
#include "balancebot/sim/faults.hpp"
#include "balancebot/sim/simulator.hpp"

#include "fuzz_input.hpp"

#include <cmath>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bb::FaultEvent e;
  try {
    e = bb::parse_fault(bb::fuzz::text(data, size));
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  using bb::fuzz::fuzz_check;
  fuzz_check(std::isfinite(e.start_s) && e.start_s >= 0.0 && e.start_s <= bb::kFaultMaxTimeS, "start time out of range");
  fuzz_check(std::isfinite(e.duration_s) && e.duration_s >= 0.0 && e.duration_s <= bb::kFaultMaxTimeS, "duration out of range");
  fuzz_check(std::isfinite(e.value), "value not finite");
  fuzz_check(!bb::fault_is_instant(e.kind) || e.duration_s == 0.0, "instantaneous fault with a duration");
  switch (e.kind) {
    case bb::FaultKind::push: fuzz_check(std::abs(e.value) <= bb::kFaultMaxImpulseNs, "push out of range"); break;
    case bb::FaultKind::enc_left_jump:
    case bb::FaultKind::enc_right_jump:
      fuzz_check(std::abs(e.value) <= bb::kFaultMaxEncoderJumpCounts && e.value == std::floor(e.value), "jump out of range");
      break;
    case bb::FaultKind::motor_left_weak:
    case bb::FaultKind::motor_right_weak: fuzz_check(e.value >= 0.0 && e.value <= 1.0, "strength out of range"); break;
    case bb::FaultKind::battery_sag: fuzz_check(e.value >= 0.0 && e.value <= bb::kFaultMaxBatterySagV, "sag out of range"); break;
    default: break;
  }
  static const bb::Config config = bb::load_config("");
  bb::Simulator sim(bb::plant_config(config));
  e.start_s = 0.0;
  sim.schedule(e);
  sim.set_rc({0.2, 0.1, 1.0, 0.0, 0.0, 0.0}, true);
  for (int k = 0; k < 5; ++k) {
    const bb::SensorSample s = sim.sample();
    (void)s;
    (void)sim.active_faults();
    sim.command({0.5, -0.5, true});
    sim.advance(config.control.dt_s);
  }
  return 0;
}
