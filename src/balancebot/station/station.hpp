#pragma once
/// @file station.hpp
/// The ground station of a running tick loop (docs/live.md): the live server
/// (live/live_server.hpp) attached to `balancebot sim --realtime --live` and
/// `balancebot run --live`.
///
/// Threads. The tick loop only touches lock-free structures of the station:
///   - the telemetry tee (tee()): each row is copied into a ring (no lock, no
///     allocation; a full ring drops the row for the viewers, counted);
///   - RuntimeOptions::requests (ArmRequests) and RuntimeOptions::live
///     (LiveControl: mission start/stop, driving, new constants).
/// A worker thread of the station does everything else: it drains the row ring
/// and publishes the same topics as telemetry.mcap (`/telemetry`, the
/// `/pose/...` topics) plus `/safety` (each change of the safety state, with
/// decoded reasons) and `/events` (commands, parameter changes, errors); it
/// takes the parameter changes and client commands from the server, checks
/// them with the configuration's own rules (load_config_text with the changes
/// as `--set` overrides, then make_control_constants: the LQR is re-solved
/// here), and offers the new constants to the loop whole.
///
/// Client topics (JSON; all need the run's token, even on loopback):
///   /cmd/arm        {"arm": true} or {"arm": false}
///   /cmd/mission    {"action": "start"} or {"action": "stop"}
///   /cmd/controller {"controller": "pid"} or {"controller": "lqr"}
///   /cmd/drive      {"forward": F, "turn": T}, each in [-1, 1]: send at least
///                   every deadman_s while driving; then the loop holds
///   /cmd/save       {} : writes the tuned configuration as YAML to save_path

#include "balancebot/core/field_error.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/runtime/live_control.hpp"
#include "balancebot/runtime/run_attachment.hpp"
#include "balancebot/runtime/startup.hpp"

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

struct StationOptions {
  std::string address = "127.0.0.1";  ///< --listen ADDR:PORT binds elsewhere
  std::uint16_t port = 0;             ///< 0: a free port
  double deadman_s = 0.5;             ///< driving stops (hold) this long after the last drive command
  double idle_timeout_s = 30.0;       ///< the server closes a connection silent this long (LiveOptions::idle_timeout_s)
  std::string save_path;              ///< where /cmd/save writes the tuned configuration (empty: refused)
  std::string name = "balancebot";
  bool gate_mission = true;           ///< LiveControl's gate_mission (run: false, it gates the inner mission)
};

/// A bad listening address (exit code 2): a field template
/// (core/field_error.hpp), the address named {listen}.
struct StationOptionError : FieldError {
  using FieldError::FieldError;
};

/// Parses a listening address ADDR:PORT ("[::1]:8080" for IPv6) into `o`.
/// @throws StationOptionError with the reason.
void parse_listen(const std::string& text, StationOptions& o);

/// The client topics of the station, in the order of their index (the live
/// server's ClientMessage::topic_index).
inline constexpr const char* kStationTopics[] = {"/cmd/arm", "/cmd/mission", "/cmd/controller", "/cmd/drive", "/cmd/save"};
inline constexpr std::uint32_t kStationTopicCount = 5;

/// One client command, checked (parse_station_command).
struct StationCommand {
  enum class Kind { arm, disarm, mission_start, mission_stop, controller, drive, save };
  Kind kind = Kind::save;
  std::string controller;            ///< Kind::controller: "pid" or "lqr"
  double forward = 0.0, turn = 0.0;  ///< Kind::drive: each finite, in [-1, 1]
};

/// A client message the station refuses; what() is the reason of its error event.
struct StationCommandError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Parses the JSON payload of a message on client topic `topic_index`
/// (kStationTopics). Every field is type- and range-checked here, so nothing
/// the client sends reaches the loop unchecked.
/// @throws StationCommandError with the reason ("the message is not a JSON
///         object", "expected {...}", "unknown topic").
StationCommand parse_station_command(std::uint32_t topic_index, std::string_view payload);

/// The parameters the station offers for live tuning: configuration keys
/// (control.pid.*, control.lqr.q/r, control.limits.duty_max, estimation cut-offs,
/// drive limits). Each is checked by the configuration's rules when set.
std::vector<std::string> station_parameter_names();

/// Why a live change from `now` to `next` (`what`: "KEY = VALUE, ...") is one
/// to confirm: the closed loop of `next`'s design (design(): the PID cascade's
/// and the LQR's discrete poles, the verdict of `balancebot design`) has a
/// pole on or outside the unit circle, and the change moved the poles (a
/// change that does not touch an already unstable loop passes). "" otherwise.
std::string unstable_change_reason(const Config& now, const Config& next, const std::string& what);

class Station final : public RunAttachment {
 public:
  /// @param config the controller's configuration of the run (the base of every change)
  /// @throws std::invalid_argument for bad options.
  Station(StationOptions options, const Config& config);
  ~Station() override;  ///< stop()
  Station(const Station&) = delete;
  Station& operator=(const Station&) = delete;

  /// Binds the server and starts its thread and the worker.
  /// @throws std::runtime_error if the address cannot be bound.
  void start();
  /// Stops the worker and the server. Idempotent.
  void stop() override;

  [[nodiscard]] std::string url() const;
  [[nodiscard]] std::uint16_t port() const;

  /// A sink that forwards each row to `inner` (may be null) and to the station.
  [[nodiscard]] TelemetrySink* tee(TelemetrySink* inner) override;
  [[nodiscard]] ArmRequests& arm_requests() override;
  [[nodiscard]] LiveControl& control() override;
  /// summary.json's "live": changes_accepted, switches, rows_dropped.
  [[nodiscard]] nlohmann::json summary() const override;

  /// The configuration with every accepted change (what /cmd/save writes).
  [[nodiscard]] Config tuned_config() const;
  /// Rows the viewers lost because the station's ring was full.
  [[nodiscard]] std::uint64_t rows_dropped() const;
  /// Parameter changes and controller switches accepted so far.
  [[nodiscard]] std::uint64_t changes_accepted() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// The station of a run writing into `out_dir` (its /cmd/save writes
/// out_dir/tuned.yaml), started, its address on stderr ("live: URL").
/// @throws as Station and Station::start.
std::unique_ptr<RunAttachment> attach_station(StationOptions options, const Config& config, const std::string& out_dir);

}  // namespace bb
