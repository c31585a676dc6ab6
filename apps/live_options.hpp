#pragma once
/// @file live_options.hpp
/// `--live [PORT]`, `--listen ADDR:PORT`, `--deadman S` and `--idle-timeout S` of `sim` and `run`
/// (docs/live.md): the ground station's options.
#include "command.hpp"

#include "balancebot/core/text.hpp"
#include "balancebot/station/station.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <optional>
#include <string>

namespace bb::app {

struct LiveCliOptions {
  std::string port;    ///< --live [PORT] (empty: a free port)
  std::string listen;  ///< --listen ADDR:PORT
  double deadman_s = 0.5;
  double idle_timeout_s = 30.0;
};

inline void add_live_options(CLI::App* sub, LiveCliOptions& o) {
  sub->add_option("--live", o.port,
                  "Serve the ground station (page and Foxglove WebSocket) on 127.0.0.1:PORT (no PORT: a free one); prints 'live: URL'")
      ->expected(0, 1)
      ->type_name("[PORT]");
  sub->add_option("--listen", o.listen, "Serve the ground station on ADDR:PORT (exposed: every request needs the run's token)")
      ->type_name("ADDR:PORT");
  sub->add_option("--deadman", o.deadman_s, "Ground-station driving: hold this long after the last drive command [s]")
      ->capture_default_str();
  sub->add_option("--idle-timeout", o.idle_timeout_s,
                  "Ground station: close a connection silent this long (a WebSocket that answers no ping) [s]")
      ->capture_default_str();
}

/// The station options, or nothing without --live and --listen.
/// @throws UsageError for a bad value.
inline std::optional<StationOptions> live_station_options(const CLI::App* sub, const LiveCliOptions& o) {
  const bool live = sub->count("--live") > 0, listen = sub->count("--listen") > 0;
  if (!live && !listen) {
    if (sub->count("--deadman") > 0) throw UsageError("--deadman needs --live or --listen");
    if (sub->count("--idle-timeout") > 0) throw UsageError("--idle-timeout needs --live or --listen");
    return std::nullopt;
  }
  StationOptions so;
  if (!(o.deadman_s > 0.0 && o.deadman_s <= 10.0)) throw UsageError("--deadman must be in (0, 10] s, got " + bb::num_text(o.deadman_s));
  so.deadman_s = o.deadman_s;
  if (!(o.idle_timeout_s >= 1.0 && o.idle_timeout_s <= 3600.0))
    throw UsageError("--idle-timeout must be in [1, 3600] s, got " + bb::num_text(o.idle_timeout_s));
  so.idle_timeout_s = o.idle_timeout_s;
  if (listen) {
    if (live && !o.port.empty()) throw UsageError("give the port either with --live PORT or with --listen ADDR:PORT, not both");
    try {
      parse_listen(o.listen, so);
    } catch (const StationOptionError& e) {
      throw UsageError(e.text([](std::string_view) { return std::string("--listen"); }));
    }
  } else if (!o.port.empty()) {
    unsigned v = 0;
    auto [end, ec] = std::from_chars(o.port.data(), o.port.data() + o.port.size(), v);
    if (ec != std::errc{} || end != o.port.data() + o.port.size() || v > 65535)
      throw UsageError("--live " + o.port + ": the port must be a number in [0, 65535]");
    so.port = static_cast<std::uint16_t>(v);
  }
  return so;
}

}  // namespace bb::app
