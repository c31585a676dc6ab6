// Fuzz target: the board file loader (load_board_text, robot/board.hpp; YAML
// read by the configuration's loader with a range for every number). A refused
// file is a BoardError (std::exception): clean. An accepted one must survive
// its own round trip: written by the same declarations (yaml_visit::Dumper,
// numbers in shortest round-trip form) and loaded again it is accepted and
// writes the same text, so every value it holds is one the loader accepts.
#include "balancebot/params/yaml_visitors.hpp"
#include "balancebot/robot/board.hpp"

#include "fuzz_input.hpp"

#include <exception>

namespace {

std::string dump(bb::Board b) {
  bb::yaml_visit::Dumper d;
  b.visit(d);
  return d.str();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string dumped;
  try {
    dumped = dump(bb::load_board_text(bb::fuzz::text(data, size), "fuzz.yaml"));
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  try {
    const std::string again = dump(bb::load_board_text(dumped, "dumped.yaml"));
    bb::fuzz::fuzz_check(again == dumped, "an accepted board file writes differently after a reload");
  } catch (const std::exception& e) {
    bb::fuzz::fail(std::string("an accepted board file, written again, is refused: ") + e.what());
  }
  return 0;
}
