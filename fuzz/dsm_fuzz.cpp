/// libFuzzer target for the DSM satellite-receiver parser (robot/dsm.hpp).
///
/// Input: a stream of (timing, byte) pairs. timing < 0x80: the byte follows
/// the previous one after one byte time (86.8 us at 115200 8N1); timing >= 0x80:
/// after a silence of (timing & 0x7F) ms, so the fuzzer controls frame sync.
/// Checks: no crash, no hang, and every decoded state is within range; then a
/// round trip: channels taken from the input, encoded and fed back, must
/// decode to the same positions.
///
///   cmake -S . -B build-fuzz -DBB_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ && cmake --build build-fuzz --target dsm_fuzz
///   build-fuzz/fuzz/dsm_fuzz fuzz/corpus/dsm -max_total_time=60
#include "balancebot/robot/dsm.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void check_state(const bb::DsmParser& p) {
  for (const std::uint16_t c : p.channels()) check(c <= bb::kDsmCountsMax);
  check(p.seen_mask() < (1u << bb::kDsmMaxChannels));
  check((p.last_frame_mask() & ~p.seen_mask()) == 0);
  const bb::DsmResolution r = p.resolution();
  check(r == bb::DsmResolution::kUnknown || r == bb::DsmResolution::k1024 || r == bb::DsmResolution::k2048);
  const bb::DsmStats& s = p.stats();
  // Every frame, decoded or refused, consumed at least one byte.
  check(s.frames + s.rejected <= s.bytes);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  bb::DsmParser p;
  double t = 0.0;
  for (std::size_t i = 0; i + 1 < size; i += 2) {
    const std::uint8_t timing = data[i];
    t += timing & 0x80 ? (timing & 0x7F) * 1e-3 : 10.0 / 115200.0;
    const bb::DsmResult r = p.feed(data[i + 1], t);
    if (r == bb::DsmResult::kFrame) check(p.last_frame_mask() != 0);
    if (r == bb::DsmResult::kRejected) check(p.last_reject() != bb::DsmReject::kNone);
  }
  check_state(p);

  // Round trip: up to 7 channels 0..n-1 from the input's first bytes.
  if (size < 3) return 0;
  const int n = 2 + data[0] % 6;
  const bb::DsmResolution res = data[1] & 1 ? bb::DsmResolution::k2048 : bb::DsmResolution::k1024;
  std::vector<bb::DsmChannelValue> ch;
  for (int id = 0; id < n; ++id) {
    const std::size_t k = (2 + 2 * static_cast<std::size_t>(id)) % size, k2 = (3 + 2 * static_cast<std::size_t>(id)) % size;
    ch.push_back({id, static_cast<std::uint16_t>(((data[k] << 8) | data[k2]) & bb::kDsmCountsMax)});
  }
  const auto frame = bb::encode_dsm_frame(ch, res, {0x00, res == bb::DsmResolution::k2048 ? std::uint8_t{0xB2} : std::uint8_t{0x01}});
  bb::DsmParser q;
  double tq = 0.0;
  int decoded = 0;
  for (int f = 0; f < 8; ++f, tq += 0.011) decoded += q.feed(frame, tq);
  // Ids 0..n-1 (n >= 2) fit only the resolution they were encoded in, so the
  // first 4 frames detect it and the other 4 decode to exactly what was encoded.
  check(decoded == 4 && q.resolution() == res);
  {
    for (const auto& c : ch) {
      const std::uint16_t want = res == bb::DsmResolution::k2048 ? c.counts : static_cast<std::uint16_t>(c.counts & ~1u);
      check(q.channels()[static_cast<std::size_t>(c.id)] == want);
    }
  }
  check_state(q);
  return 0;
}
