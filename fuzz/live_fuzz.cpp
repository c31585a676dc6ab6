// Fuzz target: what a live-server client sends (docs/live.md). The first byte
// picks the parser, the rest is the message:
//   0: a text frame, parse_client_text (live/protocol.hpp: subscribe, advertise,
//      setParameters, ...);
//   1: a binary frame, decode_client_binary (client Message Data);
//   2: a command on a station client topic (station/station.hpp): the second
//      byte is the topic index (mod 6: 5 is an unknown topic), the rest the
//      JSON payload, parse_station_command;
//   3: a --listen ADDR:PORT value, parse_listen.
// A refusal (ProtocolError, StationCommandError, StationOptionError) is clean;
// any other exception escapes and fails the run (on the server or the
// station's worker thread it would end the program). Invariants: accepted
// parameter values finite, booleans 0 or 1, a float64 one value; a binary
// frame's payload the frame after its 5-byte header; drive values in [-1, 1],
// a controller pid or lqr.
#include "balancebot/live/protocol.hpp"
#include "balancebot/station/station.hpp"

#include "fuzz_input.hpp"

#include <cmath>
#include <string>
#include <string_view>
#include <variant>

namespace {

using bb::fuzz::fuzz_check;

void check_set(const bb::live::SetParameters& s) {
  for (const auto& item : s.parameters) {
    if (!item.value) continue;
    const bb::live::ParameterValue& v = *item.value;
    fuzz_check(v.name == item.name, "value named after another parameter");
    for (double d : v.values) fuzz_check(std::isfinite(d), "non-finite parameter value accepted");
    if (v.type == bb::live::ParameterType::float64) fuzz_check(v.values.size() == 1, "float64 without exactly one value");
    if (v.type == bb::live::ParameterType::boolean)
      fuzz_check(v.values.size() == 1 && (v.values[0] == 0.0 || v.values[0] == 1.0), "boolean not 0 or 1");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string all = bb::fuzz::text(data + 1, size - 1);
  switch (data[0] % 4) {
    case 0:
      try {
        const bb::live::ClientOp op = bb::live::parse_client_text(all);
        if (const auto* s = std::get_if<bb::live::SetParameters>(&op)) check_set(*s);
      } catch (const bb::live::ProtocolError&) {
      }
      return 0;
    case 1:
      try {
        const bb::live::ClientMessageData m = bb::live::decode_client_binary(all);
        fuzz_check(m.payload.size() + bb::live::kClientMessageHeaderBytes == all.size(), "payload is not the rest of the frame");
        fuzz_check(m.payload.data() == all.data() + bb::live::kClientMessageHeaderBytes, "payload does not follow the header");
        fuzz_check(static_cast<unsigned char>(all[0]) == bb::live::kOpMessageData, "opcode other than message data accepted");
      } catch (const bb::live::ProtocolError&) {
      }
      return 0;
    case 2: {
      if (all.empty()) return 0;
      const std::uint32_t topic = static_cast<unsigned char>(all[0]) % (bb::kStationTopicCount + 1);
      try {
        const bb::StationCommand c = bb::parse_station_command(topic, std::string_view(all).substr(1));
        fuzz_check(topic < bb::kStationTopicCount, "a command on an unknown topic accepted");
        using K = bb::StationCommand::Kind;
        if (c.kind == K::drive)
          fuzz_check(std::isfinite(c.forward) && std::isfinite(c.turn) && std::abs(c.forward) <= 1.0 && std::abs(c.turn) <= 1.0,
                     "drive value out of [-1, 1]");
        if (c.kind == K::controller) fuzz_check(c.controller == "pid" || c.controller == "lqr", "unknown controller accepted");
        fuzz_check(all.find('\0', 1) == std::string::npos, "a payload with a NUL accepted");
      } catch (const bb::StationCommandError&) {
      }
      return 0;
    }
    default:
      try {
        bb::StationOptions o;
        bb::parse_listen(all, o);
      } catch (const bb::StationOptionError&) {
      }
      return 0;
  }
}
