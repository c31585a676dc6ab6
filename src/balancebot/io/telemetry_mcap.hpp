#pragma once
/// @file telemetry_mcap.hpp
/// telemetry.mcap: the run's telemetry as an MCAP file that Foxglove and
/// PlotJuggler open. JSON message encoding with JSON schemas ("jsonschema"):
///
/// - `/telemetry` (schema `balancebot.Telemetry`): one message per row with
///   every column of kTelemetryColumns that has a value (NaN columns left out);
/// - `/pose/truth`, `/pose/odometry`, `/pose/reference` and one
///   `/pose/<model>` per odometry estimate `odo_<model>_{x,y,psi}` (schema
///   `foxglove.PoseInFrame`, frame "world"): position (x, y, 0) and the
///   orientation quaternion q = q_z(psi) * q_y(theta) (REP-103: yaw about z,
///   then pitch about the body y axis, theta + leaning forward). A pose message
///   is written for each row whose x, y and psi are all finite; the pitch is
///   taken as 0 where it is not available. Topics without any such row are left out;
/// - `/tf` (schema `foxglove.FrameTransform`): the body frame `body` in `world`,
///   from the ground truth pose (true_x, true_y, true_psi, true_theta) where the
///   log has one, else from the odometry in use: translation (x, y, body_height_m),
///   rotation q_z(psi) * q_y(theta) as above;
/// - `/log` (schema `foxglove.Log`): McapExportOptions::log, e.g. the safety transitions.
///
/// The `/telemetry` channel's metadata "columns" lists the log's columns (the
/// CSV header), so the file reads back into the same TelemetryLog. Message log
/// and publish times are the row's t in nanoseconds. Foxglove schemas are the
/// npm package @foxglove/schemas' (foxglove_schemas.hpp). Metadata and
/// attachments (McapExportOptions) are written before the data end.

#include "balancebot/io/mcap_reader.hpp"
#include "balancebot/io/mcap_writer.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace bb {

/// One pose topic of the export and the columns it reads.
struct McapPoseTopic {
  std::string topic;
  std::string x, y, psi, theta;  ///< column names; theta may be empty
};

/// The pose topics a log supports, in export order: those whose columns exist
/// and hold a whole pose (finite x, y, psi) in at least one row.
std::vector<McapPoseTopic> mcap_pose_topics(const TelemetryLog& log);

struct McapExportResult {
  std::vector<std::pair<std::string, std::uint64_t>> topic_messages;  ///< topic -> message count
};

/// foxglove.Log levels.
enum class McapLogLevel : int { unknown = 0, debug = 1, info = 2, warning = 3, error = 4, fatal = 5 };

/// One `/log` message.
struct McapLogEntry {
  std::uint64_t t_ns = 0;
  McapLogLevel level = McapLogLevel::info;
  std::string name;  ///< the process or component ("safety")
  std::string message;
};

/// A file carried in the MCAP as an Attachment record.
struct McapFileAttachment {
  std::string name, media_type, data;
};

/// What the export writes besides the telemetry.
struct McapExportOptions {
  McapCompression compression = McapCompression::zstd;
  /// Metadata records: name -> key/value pairs (e.g. "balancebot" -> version, scenario, seed).
  std::map<std::string, std::map<std::string, std::string>> metadata;
  std::vector<McapFileAttachment> attachments;
  std::vector<McapLogEntry> log;  ///< `/log`, in time order; no channel when empty
  double body_height_m = 0.0;     ///< z of the `body` frame on `/tf` (the wheel radius)
};

/// Writes `log` to `path`.
/// @throws std::runtime_error if the file cannot be written.
McapExportResult write_telemetry_mcap(const TelemetryLog& log, const std::string& path, const McapExportOptions& options = {});

/// The `/telemetry` messages of `mcap` as a TelemetryLog: one row per message
/// in file order, each key of the message that is a telemetry column put into
/// its member (other keys ignored, as read_telemetry_csv ignores unknown
/// columns); columns from the channel's "columns" metadata, else those that
/// occur, in kTelemetryColumns order. `name` is used in error messages.
/// @throws McapError if there is no `/telemetry` channel with JSON messages, or
/// a message is not a JSON object of finite numbers.
TelemetryLog telemetry_from_mcap(const McapContents& mcap, const std::string& name);

/// Appends the `/telemetry` message of `row` to `out` (every finite column;
/// the same bytes the MCAP export writes and the live server publishes).
void append_telemetry_json(std::string& out, const TelemetryRow& row);
/// Appends a foxglove.PoseInFrame message (frame "world") for the pose (x, y, psi)
/// with pitch theta at time t_ns (see the file comment).
void append_pose_json(std::string& out, std::uint64_t t_ns, double x, double y, double psi, double theta);
/// The message time of a row's t (ns; 0 for t <= 0).
std::uint64_t telemetry_time_ns(double t_s);

/// The JSON schema of `/telemetry` (one number property per column, with unit).
std::string telemetry_json_schema();
/// The JSON schema of foxglove.PoseInFrame (the @foxglove/schemas package's).
std::string pose_in_frame_json_schema();
/// Appends a foxglove.FrameTransform message world -> body.
void append_frame_transform_json(std::string& out, std::uint64_t t_ns, double x, double y, double z, double psi, double theta);
/// Appends a foxglove.Log message.
void append_log_json(std::string& out, const McapLogEntry& entry);

}  // namespace bb
