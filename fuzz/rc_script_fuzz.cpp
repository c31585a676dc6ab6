// Fuzz target: the RC script of `sim --rc-script FILE` (load_rc_script in
// missions/input_files.cpp), then played into the simulator by rc_script_hook at each
// line's time. A refused script is an InputFileError (std::exception): clean.
#include "balancebot/config/config.hpp"
#include "balancebot/scenarios/scenario.hpp"
#include "balancebot/sim/simulator.hpp"

#include "fuzz_input.hpp"

#include <cmath>
#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bb::Config config = bb::load_config("");
  const std::string path = bb::fuzz::input_file(data, size, ".csv");
  std::vector<bb::RcScriptLine> script;
  try {
    script = bb::load_rc_script(path);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  for (std::size_t i = 0; i < script.size(); ++i) {
    bb::fuzz::fuzz_check(std::isfinite(script[i].t_s), "non-finite time accepted");
    bb::fuzz::fuzz_check(i == 0 || script[i].t_s > script[i - 1].t_s, "times not increasing");
  }
  const auto times = script;
  const auto hook = bb::rc_script_hook(std::move(script));
  if (!hook) return 0;
  bb::Simulator sim(bb::plant_config(config));
  for (const auto& line : times) {
    hook(sim, line.t_s);
    const bb::SensorSample s = sim.sample();
    for (double ch : s.rc) bb::fuzz::fuzz_check(std::abs(ch) <= 1.0, "RC channel outside [-1, 1]");
  }
  return 0;
}
