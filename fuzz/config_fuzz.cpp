// Fuzz target: the robot configuration loader (load_config_text, YAML).
// A refused file is a ConfigError (std::exception): clean. An accepted one must
// survive its own round trip: dumped and loaded again it is accepted and dumps
// to the same text (dump_config_yaml writes numbers in shortest round-trip form).
#include "balancebot/config/config.hpp"

#include "fuzz_input.hpp"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string dumped;
  try {
    dumped = bb::dump_config_yaml(bb::load_config_text(bb::fuzz::text(data, size), "fuzz.yaml"));
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  try {
    const std::string again = bb::dump_config_yaml(bb::load_config_text(dumped, "dumped.yaml"));
    bb::fuzz::fuzz_check(again == dumped, "an accepted configuration dumps differently after a reload");
  } catch (const std::exception& e) {
    bb::fuzz::fail(std::string("an accepted configuration, dumped, is refused: ") + e.what());
  }
  return 0;
}
