// Fuzz target: `--set key.path=value` overrides (and `--plant-set`, the same
// code) applied to the seed robot. Each input line is one override.
// A refused override is a ConfigError (std::exception): clean.
// The seed robot is loaded from its YAML without the comments (a fifth of the
// text, the same keys and values), which makes each input about 4x faster.
#include "balancebot/config/config.hpp"

#include "fuzz_input.hpp"

#include <algorithm>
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
  try {
    const bb::Config c = bb::load_config_text(seed, "<seed>", overrides);
    (void)bb::dump_config_yaml(c);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  return 0;
}
