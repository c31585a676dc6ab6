// Fuzz target: an MCAP file read back (io/mcap_reader: records, zstd chunks,
// CRCs) and its /telemetry messages turned into telemetry rows
// (telemetry_from_mcap), as `balancebot report FILE.mcap` does. Only McapError
// is a clean refusal: the reader must say what is wrong with the file itself.
// An accepted file's rows, exported again and read back, are the same rows.
#include "balancebot/io/mcap_reader.hpp"
#include "balancebot/io/telemetry_mcap.hpp"

#include "fuzz_input.hpp"

#include <bit>
#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = bb::fuzz::text(data, size);
  bb::TelemetryLog log;
  try {
    const bb::McapContents mcap = bb::parse_mcap(bytes, "input.mcap");
    for (const auto& m : mcap.messages) bb::fuzz::fuzz_check(mcap.channels.count(m.channel_id) == 1, "a message on an unknown channel");
    log = bb::telemetry_from_mcap(mcap, "input.mcap");
  } catch (const bb::McapError&) {
    return 0;  // refused: clean
  }
  static const std::string path = bb::fuzz::input_dir() + "/bb_fuzz_mcap_" + std::to_string(::getpid()) + ".mcap";
  (void)bb::write_telemetry_mcap(log, path);
  const bb::TelemetryLog back = bb::telemetry_from_mcap(bb::read_mcap(path), path);
  std::remove(path.c_str());
  bb::fuzz::fuzz_check(back.rows.size() == log.rows.size(), "rows lost in the round trip");
  for (std::size_t k = 0; k < log.rows.size(); ++k)
    for (const auto& c : bb::kTelemetryColumns) {
      const double a = log.rows[k].*(c.member), b = back.rows[k].*(c.member);
      bb::fuzz::fuzz_check(std::isnan(a) ? std::isnan(b) : std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b),
                           "a value changed in the round trip");
    }
  return 0;
}
