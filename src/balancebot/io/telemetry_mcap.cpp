#include "balancebot/io/telemetry_mcap.hpp"

#include "balancebot/io/mcap_writer.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <charconv>
#include <cmath>
#include <set>
#include <unordered_map>

namespace bb {

namespace {

void append_number(std::string& out, double v) {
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

void append_pose_json(std::string& msg, std::uint64_t t_ns, double x, double y, double psi, double theta) {
  const double ca = std::cos(psi / 2), sa = std::sin(psi / 2), cb = std::cos(theta / 2), sb = std::sin(theta / 2);
  msg += "{\"timestamp\":{\"sec\":";
  msg += std::to_string(t_ns / 1'000'000'000ULL);
  msg += ",\"nsec\":";
  msg += std::to_string(t_ns % 1'000'000'000ULL);
  msg += "},\"frame_id\":\"world\",\"pose\":{\"position\":{\"x\":";
  append_number(msg, x);
  msg += ",\"y\":";
  append_number(msg, y);
  msg += ",\"z\":0},\"orientation\":{\"x\":";
  append_number(msg, -sa * sb);  // q_z(psi) * q_y(theta)
  msg += ",\"y\":";
  append_number(msg, ca * sb);
  msg += ",\"z\":";
  append_number(msg, sa * cb);
  msg += ",\"w\":";
  append_number(msg, ca * cb);
  msg += "}}}";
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

std::string pose_in_frame_json_schema() {
  auto num = [](const char* d) { return nlohmann::ordered_json{{"type", "number"}, {"description", d}}; };
  nlohmann::ordered_json vec3 = {{"title", "foxglove.Vector3"},
                                 {"type", "object"},
                                 {"properties", {{"x", num("x coordinate length")}, {"y", num("y coordinate length")}, {"z", num("z coordinate length")}}}};
  nlohmann::ordered_json quat = {{"title", "foxglove.Quaternion"},
                                 {"type", "object"},
                                 {"properties",
                                  {{"x", num("x value")}, {"y", num("y value")}, {"z", num("z value")}, {"w", num("w value")}}}};
  nlohmann::ordered_json s = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"title", "foxglove.PoseInFrame"},
      {"description", "A timestamped pose for an object or reference frame in 3D space"},
      {"type", "object"},
      {"properties",
       {{"timestamp",
         {{"type", "object"},
          {"title", "time"},
          {"properties", {{"sec", {{"type", "integer"}, {"minimum", 0}}}, {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}}},
        {"frame_id", {{"type", "string"}, {"description", "Frame of reference for pose position and orientation"}}},
        {"pose",
         {{"title", "foxglove.Pose"},
          {"type", "object"},
          {"properties", {{"position", vec3}, {"orientation", quat}}}}}}}};
  return s.dump();
}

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

McapExportResult write_telemetry_mcap(const TelemetryLog& log, const std::string& path) {
  McapWriter w(path);
  const auto telemetry_schema = w.add_schema("balancebot.Telemetry", "jsonschema", telemetry_json_schema());
  const auto pose_schema = w.add_schema("foxglove.PoseInFrame", "jsonschema", pose_in_frame_json_schema());
  McapExportResult result;
  const auto telemetry_channel = w.add_channel(telemetry_schema, "/telemetry", "json");
  result.topic_messages.emplace_back("/telemetry", 0);

  std::unordered_map<std::string, double TelemetryRow::*> member;
  for (const auto& c : kTelemetryColumns) member.emplace(std::string(c.name), c.member);
  struct Pose {
    std::uint16_t channel;
    double TelemetryRow::*x, TelemetryRow::*y, TelemetryRow::*psi, TelemetryRow::*theta;
    std::uint32_t seq = 0;
  };
  std::vector<Pose> poses;
  for (const auto& p : mcap_pose_topics(log)) {
    poses.push_back({w.add_channel(pose_schema, p.topic, "json"), member.at(p.x), member.at(p.y), member.at(p.psi),
                     p.theta.empty() ? nullptr : member.at(p.theta)});
    result.topic_messages.emplace_back(p.topic, 0);
  }

  std::string msg;
  msg.reserve(2048);
  std::uint32_t seq = 0;
  for (const auto& row : log.rows) {
    const std::uint64_t t_ns = telemetry_time_ns(row.t);
    msg.clear();
    append_telemetry_json(msg, row);
    w.write_message(telemetry_channel, seq++, t_ns, t_ns, msg);
    ++result.topic_messages[0].second;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      Pose& p = poses[k];
      const double x = row.*(p.x), y = row.*(p.y), psi = row.*(p.psi);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(psi)) continue;
      double theta = p.theta ? row.*(p.theta) : 0.0;
      if (!std::isfinite(theta)) theta = 0.0;
      msg.clear();
      append_pose_json(msg, t_ns, x, y, psi, theta);
      w.write_message(p.channel, p.seq++, t_ns, t_ns, msg);
      ++result.topic_messages[k + 1].second;
    }
  }
  w.close();
  return result;
}

}  // namespace bb
