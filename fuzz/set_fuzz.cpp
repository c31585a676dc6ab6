// Fuzz target: `--set key.path=value` overrides (and `--plant-set`, the same
// code) applied to the seed robot. Each input line is one override.
// A refused override is a ConfigError (std::exception): clean. An accepted
// configuration must design its controller (or refuse it cleanly) and run the
// control step with finite duties in [-1, 1].
// The seed robot's YAML (without the comments: a fifth of the text, the same
// keys and values) is made once and parsed once: load_config_text keeps the
// trees of the texts it parsed last, so each input costs a clone of the tree,
// its overrides and the check of every key, as `--set` on the command line.
#include "balancebot/config/config.hpp"
#include "balancebot/control/control_step.hpp"

#include "fuzz_input.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string seed = [] {
    std::string out, line;
    std::istringstream in(bb::dump_config_yaml(bb::Config{}));
    while (std::getline(in, line)) {
      line.resize(std::min(line.size(), line.find('#')));
      if (line.find_first_not_of(' ') != std::string::npos) out += line + '\n';
    }
    (void)bb::load_config_text(out, "<seed>");  // throws (a failure) if stripping broke it
    return out;
  }();
  std::vector<std::string> overrides;
  const std::string in = bb::fuzz::text(data, size);
  std::size_t start = 0;
  while (start <= in.size() && overrides.size() < 64) {
    const auto nl = in.find('\n', start);
    overrides.push_back(in.substr(start, nl == std::string::npos ? std::string::npos : nl - start));
    if (nl == std::string::npos) break;
    start = nl + 1;
  }
  bb::Config c;
  try {
    c = bb::load_config_text(seed, "<seed>", overrides);
    (void)bb::dump_config_yaml(c);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  // The accepted values in use: the controller design, then a few ticks of the
  // control step (armed) on a still, level robot. A design the configuration's
  // rules let through may still be refused (std::exception: the program's
  // clean error); the step must give finite duties within the duty limit.
  bb::ControlConstants k;
  try {
    k = bb::make_control_constants(c);
  } catch (const std::exception&) {
    return 0;
  }
  bb::ControlState st = bb::make_control_state(k);
  bb::force_armed(k, st);
  bb::SensorSample still;
  still.accel_mps2 = {0.0, 0.0, 9.80665};
  still.battery_v = 12.0;
  for (int i = 0; i < 3; ++i) {
    still.t_s = i * c.control.dt_s;
    const bb::ControlOutputs out = bb::control_step(k, st, still, bb::ControlReference{});
    for (double d : {out.command.duty_left, out.command.duty_right})
      bb::fuzz::fuzz_check(std::isfinite(d) && std::abs(d) <= 1.0, "control step duty not finite or beyond [-1, 1]");
  }
  return 0;
}
