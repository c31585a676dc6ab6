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
///   taken as 0 where it is not available. Topics without any such row are left out.
///
/// Message log and publish times are the row's t in nanoseconds.

#include "balancebot/io/telemetry_csv.hpp"

#include <cstdint>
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

/// Writes `log` to `path`.
/// @throws std::runtime_error if the file cannot be written.
McapExportResult write_telemetry_mcap(const TelemetryLog& log, const std::string& path);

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
/// The JSON schema of foxglove.PoseInFrame.
std::string pose_in_frame_json_schema();

}  // namespace bb
