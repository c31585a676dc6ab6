// Fuzz target: the DSM calibration file (parse_dsm_calibration,
// robot/dsm_calibration_file.hpp; what `rc-calibrate` writes and `run --rc
// dsm` reads). A refused file is a DsmCalibrationError (std::exception):
// clean. An accepted one must hold only checked values (every channel
// 0 <= min < center < max <= 2047, every map slot a channel id or -1, a
// normalised stick in [-1, 1]) and survive its own round trip: written by
// format_dsm_calibration and parsed again it gives back exactly the same
// calibration.
#include "balancebot/robot/dsm_calibration_file.hpp"

#include "fuzz_input.hpp"

#include <cmath>
#include <exception>

namespace {

bool same(const bb::DsmCalibration& a, const bb::DsmCalibration& b) {
  for (std::size_t i = 0; i < a.channels.size(); ++i) {
    const auto &x = a.channels[i], &y = b.channels[i];
    if (x.min != y.min || x.center != y.center || x.max != y.max || x.reverse != y.reverse) return false;
  }
  return a.map == b.map;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using bb::fuzz::fuzz_check;
  bb::DsmCalibration cal;
  try {
    cal = bb::parse_dsm_calibration(bb::fuzz::text(data, size), "fuzz.yaml");
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  for (const auto& c : cal.channels) {
    fuzz_check(bb::check_dsm_channel_calibration(c).empty(), "an accepted channel fails its own check");
    fuzz_check(c.min >= 0.0 && c.min < c.center && c.center < c.max && c.max <= bb::kDsmCountsMax, "channel out of range");
    for (double counts : {c.min, c.center, c.max, 0.0, 2047.0, std::nextafter(c.center, 0.0)}) {
      const double v = bb::normalise_dsm(c, counts);
      fuzz_check(std::isfinite(v) && std::abs(v) <= 1.0, "a stick outside [-1, 1]");
    }
  }
  for (int id : cal.map) fuzz_check(id >= -1 && id < bb::kDsmMaxChannels, "map slot out of range");
  try {
    const bb::DsmCalibration again = bb::parse_dsm_calibration(bb::format_dsm_calibration(cal), "written.yaml");
    fuzz_check(same(cal, again), "an accepted calibration, written and read again, differs");
  } catch (const std::exception& e) {
    bb::fuzz::fail(std::string("an accepted calibration, written, is refused: ") + e.what());
  }
  return 0;
}
