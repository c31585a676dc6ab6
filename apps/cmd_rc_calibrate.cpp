/// `balancebot rc-calibrate`: measures the DSM radio's stick and switch travel
/// from live frames and writes the calibration file the robot backend loads
/// (robot/dsm_calibration_file.hpp). See docs/robot-radio.md.
#include "command.hpp"

#include "balancebot/robot/dsm_calibration_file.hpp"
#include "balancebot/robot/dsm_receiver.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <poll.h>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace bb::app {
namespace {

struct RcCalibrateCli {
  CommonOptions common;
  std::string device;
  std::string out;
  std::string from;
  bool script = false;
  double wait_s = 10.0;
  double min_travel = 100.0;  // counts
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Waits for Enter on stdin while the link stays up; shows live positions on a terminal.
void wait_for_enter(DsmReceiver& rx, const RcCalibrateCli& o, const char* step) {
  const bool live = !o.script && ::isatty(STDERR_FILENO);
  std::array<double, kRcChannels> ch{};
  double lost_since = -1.0;
  for (;;) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    const int r = ::poll(&p, 1, 20);
    if (r > 0) {
      char buf[256];
      const ssize_t n = ::read(STDIN_FILENO, buf, sizeof buf);
      if (n <= 0) throw std::runtime_error(std::string("rc-calibrate: stdin closed before ") + step + " was confirmed");
      bool enter = false;
      for (ssize_t i = 0; i < n; ++i) enter = enter || buf[i] == '\n';
      if (enter) break;
    }
    const double t = now_s();
    if (!rx.poll(ch, t)) {
      if (lost_since < 0) lost_since = t;
      if (t - lost_since > 2.0)
        throw std::runtime_error("rc-calibrate: DSM link lost on " + o.device + " during " + step +
                                 " (transmitter off or out of range?)");
    } else {
      lost_since = -1.0;
    }
    if (live) {
      const DsmSnapshot s = rx.snapshot(t);
      std::fprintf(stderr, "\r ");
      for (int id = 0; id < kDsmMaxChannels; ++id)
        if (s.seen_mask & (1u << id)) std::fprintf(stderr, " ch%d %4u", id, s.counts[static_cast<std::size_t>(id)]);
      std::fflush(stderr);
    }
  }
  if (live) std::fprintf(stderr, "\n");
}

void setup_rc_calibrate(CLI::App& root) {
  auto o = std::make_shared<RcCalibrateCli>();
  CLI::App* sub = root.add_subcommand(
      "rc-calibrate", "Measure the DSM radio's stick and switch travel from live frames and write the calibration YAML");
  add_common_options(sub, o->common);
  sub->add_option("--device", o->device, "Serial port of the DSM satellite receiver (BeagleBone Blue: /dev/ttyS4 or /dev/ttyO4)")
      ->required();
  sub->add_option("--out", o->out, "Calibration file to write (YAML)")->required();
  sub->add_option("--from", o->from, "Existing calibration whose channel map and reverse flags are kept");
  sub->add_flag("--script", o->script,
                "Non-interactive: one prompt line per step on stderr, each step confirmed by a line on stdin, no live display");
  sub->add_option("--wait", o->wait_s, "Seconds to wait for the first DSM frames (default 10)");
  sub->add_option("--min-travel", o->min_travel,
                  "Smallest travel, in 11-bit counts, for a channel to count as moved (default 100); others keep the defaults");
  sub->footer(
      "\nExamples:\n"
      "  sudo balancebot rc-calibrate --device /dev/ttyS4 --out rc.yaml                           # on the robot: move every stick and switch (not run by the tests)\n"
      "  sudo balancebot rc-calibrate --device /dev/ttyS4 --from rc.yaml --out rc2.yaml --script  # again, keeping the channel map\n");
  sub->callback([o] {
    (void)o->common.load();  // every subcommand checks its --config
    if (!(o->wait_s > 0.0) || !std::isfinite(o->wait_s)) throw UsageError("rc-calibrate: --wait must be > 0");
    if (!(o->min_travel > 0.0) || o->min_travel > kDsmCountsMax) throw UsageError("rc-calibrate: --min-travel must be in (0, 2047]");
    DsmCalibration cal;
    if (!o->from.empty()) {
      try {
        cal = load_dsm_calibration(o->from);
      } catch (const DsmCalibrationError& e) {
        throw UsageError(e.what());
      }
    }
    DsmReceiverConfig cfg;
    cfg.device = o->device;
    std::unique_ptr<DsmReceiver> rx;
    try {
      rx = std::make_unique<DsmReceiver>(cfg);
    } catch (const DsmUartError& e) {
      throw UsageError(std::string("rc-calibrate: ") + e.what());
    }

    // 1. Wait for the link.
    std::cerr << "rc-calibrate: waiting for DSM frames on " << o->device << " ...\n";
    std::array<double, kRcChannels> ch{};
    const double t0 = now_s();
    while (!rx->poll(ch, now_s())) {
      if (now_s() - t0 > o->wait_s) {
        const DsmSnapshot s = rx->snapshot(now_s());
        std::ostringstream os;
        os << "rc-calibrate: no valid DSM frames on " << o->device << " within " << o->wait_s << " s (bytes "
           << s.stats.bytes << ", frames " << s.stats.frames << ", rejected " << s.stats.rejected
           << "). Is the receiver powered and bound (LED solid, not blinking), and the transmitter on?";
        throw std::runtime_error(os.str());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    DsmSnapshot s = rx->snapshot(now_s());
    std::cerr << "rc-calibrate: receiving " << to_string(s.resolution) << "-resolution frames\n";

    // 2. Centre.
    std::cerr << "rc-calibrate: step 1/2: centre the sticks (leave switches as they are), then press Enter\n";
    wait_for_enter(*rx, *o, "step 1 (centre)");
    const DsmSnapshot centre = rx->snapshot(now_s());
    rx->reset_extremes();

    // 3. Travel.
    std::cerr << "rc-calibrate: step 2/2: move every stick and switch to both ends of its travel, then press Enter\n";
    wait_for_enter(*rx, *o, "step 2 (travel)");
    s = rx->snapshot(now_s());

    nlohmann::json channels = nlohmann::json::array();
    std::uint16_t written = 0;
    std::ostringstream table;
    table << "channel    min  center    max  note\n";
    for (int id = 0; id < kDsmMaxChannels; ++id) {
      const auto k = static_cast<std::size_t>(id);
      if (!(centre.seen_mask & (1u << id))) continue;
      written = static_cast<std::uint16_t>(written | (1u << id));
      DsmChannelCalibration c = cal.channels[k];
      const DsmChannelCalibration defaults{};
      std::string note;
      const bool moved = (s.extremes_mask & (1u << id)) && s.max_counts[k] - s.min_counts[k] >= o->min_travel;
      if (!moved) {
        c.min = defaults.min;
        c.center = defaults.center;
        c.max = defaults.max;
        note = "did not move: defaults kept";
      } else {
        c.min = s.min_counts[k];
        c.max = s.max_counts[k];
        c.center = centre.counts[k];
        const double span = c.max - c.min;
        // A stick that does not spring back to the middle (throttle) or a
        // switch: its "centre" sits at one end, so map min..max linearly.
        if (!(c.center - c.min > 0.1 * span && c.max - c.center > 0.1 * span)) {
          c.center = 0.5 * (c.min + c.max);
          note = "not self-centring: linear min..max";
        }
      }
      cal.channels[k] = c;
      char line[160];
      std::snprintf(line, sizeof line, "%7d %6.0f %7.1f %6.0f  %s\n", id, c.min, c.center, c.max, note.c_str());
      table << line;
      channels.push_back({{"id", id}, {"min", c.min}, {"center", c.center}, {"max", c.max}, {"moved", moved}});
    }
    try {
      save_dsm_calibration(o->out, cal, written, s.resolution);
    } catch (const DsmCalibrationError& e) {
      throw std::runtime_error(std::string("rc-calibrate: ") + e.what());
    }
    if (o->common.json) {
      std::cout << nlohmann::json{{"device", o->device},
                                  {"out", o->out},
                                  {"resolution", to_string(s.resolution)},
                                  {"frames", s.stats.frames},
                                  {"rejected", s.stats.rejected},
                                  {"channels", channels}}
                       .dump(2)
                << '\n';
    } else {
      std::cout << table.str() << "wrote " << o->out << " (" << to_string(s.resolution) << "-resolution, "
                << s.stats.frames << " frames, " << s.stats.rejected << " rejected)\n";
    }
  });
}

BB_REGISTER_COMMAND("rc-calibrate", setup_rc_calibrate);

}  // namespace
}  // namespace bb::app
