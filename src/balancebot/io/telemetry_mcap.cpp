#include "balancebot/io/telemetry_mcap.hpp"

#include "balancebot/io/foxglove_schemas.hpp"
#include "balancebot/io/mcap_writer.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <set>
#include <unordered_map>

namespace bb {

namespace {

void append_number(std::string& out, double v) {
  // -0 as "-0.0": JSON readers that take "-0" for the integer 0 (nlohmann) keep the sign.
  if (v == 0.0 && std::signbit(v)) {
    out += "-0.0";
    return;
  }
  std::array<char, 32> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  if (ec == std::errc{}) out.append(buf.data(), end);
}

}  // namespace

std::uint64_t telemetry_time_ns(double t_s) { return t_s <= 0.0 ? 0 : static_cast<std::uint64_t>(std::llround(t_s * 1e9)); }

void append_telemetry_json(std::string& msg, const TelemetryRow& row) {
  msg += '{';
  bool first = true;
  for (const auto& c : kTelemetryColumns) {
    const double v = row.*(c.member);
    if (!std::isfinite(v)) continue;
    if (!first) msg += ',';
    first = false;
    msg += '"';
    msg += c.name;
    msg += "\":";
    append_number(msg, v);
  }
  msg += '}';
}

namespace {

void append_timestamp(std::string& msg, std::uint64_t t_ns) {
  msg += "{\"sec\":";
  msg += std::to_string(t_ns / 1'000'000'000ULL);
  msg += ",\"nsec\":";
  msg += std::to_string(t_ns % 1'000'000'000ULL);
  msg += '}';
}

// q = q_z(psi) * q_y(theta) as {"x":..,"y":..,"z":..,"w":..}
void append_quaternion(std::string& msg, double psi, double theta) {
  const double ca = std::cos(psi / 2), sa = std::sin(psi / 2), cb = std::cos(theta / 2), sb = std::sin(theta / 2);
  msg += "{\"x\":";
  append_number(msg, -sa * sb);
  msg += ",\"y\":";
  append_number(msg, ca * sb);
  msg += ",\"z\":";
  append_number(msg, sa * cb);
  msg += ",\"w\":";
  append_number(msg, ca * cb);
  msg += '}';
}

void append_vector(std::string& msg, double x, double y, double z) {
  msg += "{\"x\":";
  append_number(msg, x);
  msg += ",\"y\":";
  append_number(msg, y);
  msg += ",\"z\":";
  append_number(msg, z);
  msg += '}';
}

std::string schema_file(std::string_view name) {
  const std::string_view s = foxglove_schema_file(name);
  if (s.empty()) throw std::logic_error(std::string("no embedded Foxglove schema ") + std::string(name));
  return std::string(s);
}

}  // namespace

void append_pose_json(std::string& msg, std::uint64_t t_ns, double x, double y, double psi, double theta) {
  msg += "{\"timestamp\":";
  append_timestamp(msg, t_ns);
  msg += ",\"frame_id\":\"world\",\"pose\":{\"position\":";
  append_vector(msg, x, y, 0.0);
  msg += ",\"orientation\":";
  append_quaternion(msg, psi, theta);
  msg += "}}";
}

void append_frame_transform_json(std::string& msg, std::uint64_t t_ns, double x, double y, double z, double psi, double theta) {
  msg += "{\"timestamp\":";
  append_timestamp(msg, t_ns);
  msg += ",\"parent_frame_id\":\"world\",\"child_frame_id\":\"body\",\"translation\":";
  append_vector(msg, x, y, z);
  msg += ",\"rotation\":";
  append_quaternion(msg, psi, theta);
  msg += '}';
}

void append_log_json(std::string& msg, const McapLogEntry& e) {
  msg += "{\"timestamp\":";
  append_timestamp(msg, e.t_ns);
  msg += ",\"level\":";
  msg += std::to_string(static_cast<int>(e.level));
  msg += ",\"message\":";
  msg += nlohmann::json(e.message).dump();
  msg += ",\"name\":";
  msg += nlohmann::json(e.name).dump();
  msg += ",\"file\":\"\",\"line\":0}";
}

std::string telemetry_json_schema() {
  nlohmann::ordered_json props = nlohmann::ordered_json::object();
  for (const auto& c : kTelemetryColumns) {
    std::string doc(c.doc);
    if (!c.unit.empty()) doc += " [" + std::string(c.unit) + "]";
    props[std::string(c.name)] = {{"type", "number"}, {"description", doc}};
  }
  nlohmann::ordered_json s = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
                              {"title", "balancebot.Telemetry"},
                              {"description", "One control tick of balancebot telemetry; columns without a value are left out"},
                              {"type", "object"},
                              {"properties", props}};
  return s.dump();
}

std::string pose_in_frame_json_schema() { return schema_file("PoseInFrame.json"); }

std::vector<McapPoseTopic> mcap_pose_topics(const TelemetryLog& log) {
  std::vector<McapPoseTopic> out;
  std::unordered_map<std::string, double TelemetryRow::*> member;
  for (const auto& c : kTelemetryColumns) member.emplace(std::string(c.name), c.member);
  auto has = [&](const std::string& c) { return log.has_column(c) && member.count(c) > 0; };
  // A topic exists when its columns do and at least one row has a whole pose.
  auto add = [&](std::string topic, const std::string& prefix, std::string theta) {
    if (!has(prefix + "x") || !has(prefix + "y") || !has(prefix + "psi")) return;
    const auto mx = member.at(prefix + "x"), my = member.at(prefix + "y"), mpsi = member.at(prefix + "psi");
    bool any = false;
    for (const auto& r : log.rows)
      if (std::isfinite(r.*mx) && std::isfinite(r.*my) && std::isfinite(r.*mpsi)) {
        any = true;
        break;
      }
    if (any) out.push_back({std::move(topic), prefix + "x", prefix + "y", prefix + "psi", has(theta) ? theta : std::string()});
  };
  add("/pose/truth", "true_", "true_theta");
  add("/pose/odometry", "", "theta");
  add("/pose/reference", "ref_", "");
  std::set<std::string> models;  // odo_<model>_x with _y and _psi beside it
  for (const auto& c : log.columns)
    if (c.size() > 6 && c.rfind("odo_", 0) == 0 && c.compare(c.size() - 2, 2, "_x") == 0) models.insert(c.substr(4, c.size() - 6));
  for (const auto& m : models) add("/pose/" + m, "odo_" + m + "_", "theta");
  return out;
}

McapExportResult write_telemetry_mcap(const TelemetryLog& log, const std::string& path, const McapExportOptions& options) {
  McapWriterOptions writer_options;
  writer_options.compression = options.compression;
  McapWriter w(path, writer_options);
  const auto telemetry_schema = w.add_schema("balancebot.Telemetry", "jsonschema", telemetry_json_schema());
  McapExportResult result;
  std::string columns;
  for (const auto& c : log.columns) columns += (columns.empty() ? "" : ",") + c;
  const auto telemetry_channel = w.add_channel(telemetry_schema, "/telemetry", "json", {{"columns", columns}});
  result.topic_messages.emplace_back("/telemetry", 0);

  std::unordered_map<std::string, double TelemetryRow::*> member;
  for (const auto& c : kTelemetryColumns) member.emplace(std::string(c.name), c.member);
  struct Pose {
    std::uint16_t channel;
    double TelemetryRow::*x, TelemetryRow::*y, TelemetryRow::*psi, TelemetryRow::*theta;
    std::uint32_t seq = 0;
    std::size_t result_index = 0;
  };
  std::vector<Pose> poses;
  const auto pose_topics = mcap_pose_topics(log);
  const auto pose_schema = pose_topics.empty() ? std::uint16_t{0} : w.add_schema("foxglove.PoseInFrame", "jsonschema", pose_in_frame_json_schema());
  for (const auto& p : pose_topics) {
    poses.push_back({w.add_channel(pose_schema, p.topic, "json"), member.at(p.x), member.at(p.y), member.at(p.psi),
                     p.theta.empty() ? nullptr : member.at(p.theta), 0, result.topic_messages.size()});
    result.topic_messages.emplace_back(p.topic, 0);
  }
  // /tf: the body frame from the ground truth, else from the odometry in use.
  std::optional<Pose> tf;
  for (const char* source : {"/pose/truth", "/pose/odometry"}) {
    for (const auto& p : poses)
      if (pose_topics[p.result_index - 1].topic == source) tf = p;
    if (tf) break;
  }
  if (tf) {
    const auto tf_schema = w.add_schema("foxglove.FrameTransform", "jsonschema", schema_file("FrameTransform.json"));
    tf->channel = w.add_channel(tf_schema, "/tf", "json");
    tf->seq = 0;
    tf->result_index = result.topic_messages.size();
    result.topic_messages.emplace_back("/tf", 0);
  }
  std::uint16_t log_channel = 0;
  std::size_t log_index = 0;
  if (!options.log.empty()) {
    const auto log_schema = w.add_schema("foxglove.Log", "jsonschema", schema_file("Log.json"));
    log_channel = w.add_channel(log_schema, "/log", "json");
    log_index = result.topic_messages.size();
    result.topic_messages.emplace_back("/log", 0);
  }
  for (const auto& [name, entries] : options.metadata) w.add_metadata(name, entries);
  for (const auto& a : options.attachments) w.add_attachment(a.name, a.media_type, a.data);

  std::string msg;
  msg.reserve(2048);
  std::uint32_t seq = 0, log_seq = 0;
  std::size_t next_log = 0;
  auto write_log_until = [&](std::uint64_t t_ns, bool all) {
    for (; next_log < options.log.size() && (all || options.log[next_log].t_ns <= t_ns); ++next_log) {
      msg.clear();
      append_log_json(msg, options.log[next_log]);
      w.write_message(log_channel, log_seq++, options.log[next_log].t_ns, options.log[next_log].t_ns, msg);
      ++result.topic_messages[log_index].second;
    }
  };
  auto whole_pose = [](const Pose& p, const TelemetryRow& row, double& x, double& y, double& psi, double& theta) {
    x = row.*(p.x), y = row.*(p.y), psi = row.*(p.psi);
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(psi)) return false;
    theta = p.theta ? row.*(p.theta) : 0.0;
    if (!std::isfinite(theta)) theta = 0.0;
    return true;
  };
  for (const auto& row : log.rows) {
    const std::uint64_t t_ns = telemetry_time_ns(row.t);
    msg.clear();
    append_telemetry_json(msg, row);
    w.write_message(telemetry_channel, seq++, t_ns, t_ns, msg);
    ++result.topic_messages[0].second;
    double x = 0, y = 0, psi = 0, theta = 0;
    for (Pose& p : poses) {
      if (!whole_pose(p, row, x, y, psi, theta)) continue;
      msg.clear();
      append_pose_json(msg, t_ns, x, y, psi, theta);
      w.write_message(p.channel, p.seq++, t_ns, t_ns, msg);
      ++result.topic_messages[p.result_index].second;
    }
    if (tf && whole_pose(*tf, row, x, y, psi, theta)) {
      msg.clear();
      append_frame_transform_json(msg, t_ns, x, y, options.body_height_m, psi, theta);
      w.write_message(tf->channel, tf->seq++, t_ns, t_ns, msg);
      ++result.topic_messages[tf->result_index].second;
    }
    if (!options.log.empty()) write_log_until(t_ns, false);
  }
  if (!options.log.empty()) write_log_until(0, true);
  w.close();
  return result;
}

TelemetryLog telemetry_from_mcap(const McapContents& mcap, const std::string& name) {
  const McapChannelRecord* ch = mcap.channel("/telemetry");
  if (!ch) throw McapError(name + ": no /telemetry channel (is it a telemetry.mcap written by balancebot?)");
  if (ch->message_encoding != "json") throw McapError(name + ": /telemetry messages are '" + ch->message_encoding + "', not json");
  std::unordered_map<std::string, double TelemetryRow::*> member;
  for (const auto& c : kTelemetryColumns) member.emplace(std::string(c.name), c.member);
  TelemetryLog log;
  std::set<std::string> seen;
  std::size_t k = 0;
  for (const auto& m : mcap.messages) {
    if (m.channel_id != ch->id) continue;
    ++k;
    const auto where = [&] { return name + ": /telemetry message " + std::to_string(k) + " (log time " + std::to_string(m.log_time) + " ns)"; };
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(m.data);
    } catch (const nlohmann::json::parse_error& e) {
      throw McapError(where() + " is not JSON: " + e.what());
    }
    if (!j.is_object()) throw McapError(where() + " is not a JSON object");
    TelemetryRow row;
    for (const auto& [key, value] : j.items()) {
      const auto it = member.find(key);
      if (it == member.end()) continue;
      if (!value.is_number()) throw McapError(where() + ": " + key + " is not a number");
      const double v = value.get<double>();
      if (!std::isfinite(v)) throw McapError(where() + ": " + key + " is not a finite number");
      row.*(it->second) = v;
      seen.insert(key);
    }
    log.rows.push_back(row);
  }
  const auto meta = ch->metadata.find("columns");
  if (meta != ch->metadata.end()) {
    std::size_t at = 0;
    const std::string& s = meta->second;
    while (at <= s.size() && !s.empty()) {
      const std::size_t comma = std::min(s.find(',', at), s.size());
      log.columns.push_back(s.substr(at, comma - at));
      at = comma + 1;
    }
  } else {
    for (const auto& c : kTelemetryColumns)
      if (seen.count(std::string(c.name))) log.columns.emplace_back(c.name);
  }
  return log;
}

}  // namespace bb
