#include "balancebot/station/station.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/control/design.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/io/spsc_ring.hpp"
#include "balancebot/io/telemetry_mcap.hpp"
#include "balancebot/live/live_server.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <complex>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <list>
#include <map>
#include <mutex>
#include <thread>

namespace bb {

// Named, not anonymous: Station::Impl holds these types (-Wsubobject-linkage in a unity build).
namespace station_detail {

using live::ParameterType;

struct Tunable {
  const char* name;
  ParameterType type;
  std::size_t size;  // float64_array length
};

// Keys of the configuration a viewer may change while the loop runs. Each is
// checked by load_config_text (its own range and every cross-key rule).
constexpr Tunable kTunables[] = {
    {"control.pid.theta.kp", ParameterType::float64, 0},    {"control.pid.theta.ki", ParameterType::float64, 0},
    {"control.pid.theta.kd", ParameterType::float64, 0},    {"control.pid.phi.kp", ParameterType::float64, 0},
    {"control.pid.phi.ki", ParameterType::float64, 0},      {"control.pid.phi.kd", ParameterType::float64, 0},
    {"control.pid.heading.kp", ParameterType::float64, 0},  {"control.pid.heading.ki", ParameterType::float64, 0},
    {"control.pid.heading.kd", ParameterType::float64, 0},  {"control.pid.theta_trim_rad", ParameterType::float64, 0},
    {"control.lqr.q", ParameterType::float64_array, 4},     {"control.lqr.r", ParameterType::float64, 0},
    {"control.limits.duty_max", ParameterType::float64, 0}, {"estimation.theta_dot_cutoff_hz", ParameterType::float64, 0},
    {"estimation.phi_dot_cutoff_hz", ParameterType::float64, 0}, {"drive.max_speed_mps", ParameterType::float64, 0},
    {"drive.max_turn_rate_radps", ParameterType::float64, 0}, {"drive.max_accel_mps2", ParameterType::float64, 0},
    {"drive.max_lean_rad", ParameterType::float64, 0},
};

std::string number_text(double v) {
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::string("nan");
}

std::string value_text(const std::vector<double>& values, ParameterType type) {
  if (type == ParameterType::float64_array) {
    std::string s = "[";
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i) s += ',';
      s += number_text(values[i]);
    }
    return s + "]";
  }
  if (type == ParameterType::boolean) return values.empty() || values[0] == 0.0 ? "false" : "true";
  return values.empty() ? "nan" : number_text(values[0]);
}

/// The current value of a tunable key in `c` (empty: not offered).
std::vector<double> current_values(const Config& c, const Tunable& t);

struct Pose {
  live::LiveServer::ChannelId channel;
  double TelemetryRow::*x, TelemetryRow::*y, TelemetryRow::*psi, TelemetryRow::*theta;
};

}  // namespace station_detail
using namespace station_detail;

std::vector<std::string> station_parameter_names() {
  std::vector<std::string> n;
  for (const auto& t : kTunables) n.emplace_back(t.name);
  return n;
}

namespace {

std::string pole_text(std::complex<double> z) {
  std::string t = "z = " + num_text(z.real(), 4);
  if (z.imag() != 0.0) t += (z.imag() < 0 ? " - " : " + ") + num_text(std::abs(z.imag()), 4) + "i";
  return t + " (|z| = " + num_text(std::abs(z), 4) + ")";
}

/// The first pole with |z| >= 1 of `poles` (sorted by descending modulus), if any.
const std::complex<double>* unstable_pole(const std::vector<std::complex<double>>& poles) {
  for (const auto& z : poles)
    if (!(std::abs(z) < 1.0)) return &z;
  return nullptr;
}

}  // namespace

std::string unstable_change_reason(const Config& now, const Config& next, const std::string& what) {
  const DesignResult before = design(now), after = design(next);
  struct Loop {
    const char* name;
    const std::vector<std::complex<double>>& before;
    const std::vector<std::complex<double>>& after;
  };
  const Loop loops[] = {{"the PID cascade's closed loop", before.pid.closed_loop_poles, after.pid.closed_loop_poles},
                        {"the LQR's closed loop", before.lqr.closed_loop_poles, after.lqr.closed_loop_poles}};
  if (!after.pid.resolvable && before.pid.resolvable)
    return what + ": the PID cascade's closed loop would reach " + num_text(after.pid.closed_loop_size) +
           ", too large to resolve its poles (balancebot design's verdict: UNSTABLE)";
  for (const Loop& l : loops) {
    const std::complex<double>* z = unstable_pole(l.after);
    if (z == nullptr || l.after == l.before) continue;
    return what + ": " + l.name + " would be unstable, pole " + pole_text(*z) + " (balancebot design's verdict)";
  }
  return {};
}

void parse_listen(const std::string& text, StationOptions& o) {
  std::string addr, port;
  if (!text.empty() && text.front() == '[') {
    const std::size_t close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw StationOptionError("{listen} " + field_literal(text) + ": expected [ADDR]:PORT");
    addr = text.substr(1, close - 1);
    port = text.substr(close + 2);
  } else {
    const std::size_t colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0) throw StationOptionError("{listen} " + field_literal(text) + ": expected ADDR:PORT");
    addr = text.substr(0, colon);
    port = text.substr(colon + 1);
  }
  unsigned v = 0;
  auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
  if (port.empty() || ec != std::errc{} || end != port.data() + port.size() || v > 65535)
    throw StationOptionError("{listen} " + field_literal(text) + ": the port must be a number in [0, 65535]");
  o.address = addr;
  o.port = static_cast<std::uint16_t>(v);
}

StationCommand parse_station_command(std::uint32_t topic_index, std::string_view payload) {
  if (topic_index >= kStationTopicCount) throw StationCommandError("unknown topic");
  // nlohmann's parser ends its input at a NUL: "{...}\0junk" would pass.
  const nlohmann::json j = payload.find('\0') != std::string_view::npos
                               ? nlohmann::json(nlohmann::json::value_t::discarded)
                               : nlohmann::json::parse(payload, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw StationCommandError("the message is not a JSON object");
  // A string field, or "" when it is missing or not a string (json::value
  // would throw a type_error for a field of another type).
  const auto text = [&](const char* k) {
    const auto it = j.find(k);
    return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  StationCommand c;
  using K = StationCommand::Kind;
  switch (topic_index) {
    case 0: {
      const auto it = j.find("arm");
      if (it == j.end() || !it->is_boolean()) throw StationCommandError("expected {\"arm\": true|false}");
      c.kind = it->get<bool>() ? K::arm : K::disarm;
      return c;
    }
    case 1: {
      const std::string a = text("action");
      if (a != "start" && a != "stop") throw StationCommandError("expected {\"action\": \"start\"|\"stop\"}");
      c.kind = a == "start" ? K::mission_start : K::mission_stop;
      return c;
    }
    case 2: {
      c.controller = text("controller");
      if (!parse_controller_kind(c.controller)) throw StationCommandError("expected {\"controller\": \"pid\"|\"lqr\"}");
      c.kind = K::controller;
      return c;
    }
    case 3: {
      const auto num = [&](const char* k, double& out) {
        const auto it = j.find(k);
        if (it == j.end() || !it->is_number()) return false;
        out = it->get<double>();
        return std::isfinite(out) && out >= -1.0 && out <= 1.0;
      };
      if (!num("forward", c.forward) || !num("turn", c.turn))
        throw StationCommandError("expected {\"forward\": F, \"turn\": T}, each in [-1, 1]");
      c.kind = K::drive;
      return c;
    }
    default:
      c.kind = K::save;
      return c;
  }
}

struct Station::Impl final : TelemetrySink {
  StationOptions opt;
  std::string base_yaml;  // the run's configuration; every change is an override of it
  mutable std::mutex mutex;  // overrides, config (server thread validates, worker applies)
  std::map<std::string, std::string> overrides;  // key -> YAML value
  Config config;
  std::unique_ptr<live::LiveServer> server;
  SpscRing<TelemetryRow> rows{1024};
  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> accepted{0};
  TelemetrySink* inner = nullptr;
  ArmRequests arm;
  LiveControl control;
  std::thread worker;
  std::atomic<bool> stopping{false};
  bool started = false;

  // Worker state.
  std::list<std::unique_ptr<TunedController>> owned;  // in use by the loop, offered, and newer
  const TunedController* offered = nullptr;  // offered to the loop, not yet taken
  const TunedController* in_use = nullptr;   // taken by the loop (null: the run's own constants)
  bool rebuild = false;  // a change is waiting to be offered
  std::vector<std::string> pending_events;
  std::vector<Pose> poses;
  double last_t = 0.0;
  int last_mode = -1, last_reason = -1, last_warn = -1;
  std::string msg;

  Impl(StationOptions o, const Config& c) : opt(std::move(o)), base_yaml(dump_config_yaml(c)), config(c), control(opt.deadman_s, opt.gate_mission) {}

  // ---- TelemetrySink (loop thread) ---------------------------------------
  void write(const TelemetryRow& row) override {
    if (inner) inner->write(row);
    if (!rows.try_push(row)) dropped.fetch_add(1, std::memory_order_relaxed);
  }
  void flush() override {
    if (inner) inner->flush();
  }
  void close() override {
    if (inner) inner->close();
  }

  // ---- configuration -------------------------------------------------------
  /// The configuration with `extra` on top of the accepted overrides; throws ConfigError.
  Config candidate(const std::map<std::string, std::string>& extra) const {
    std::vector<std::string> sets;
    std::map<std::string, std::string> all = overrides;
    for (const auto& [k, v] : extra) all[k] = v;
    for (const auto& [k, v] : all) sets.push_back(k + "=" + v);
    return load_config_text(base_yaml, "live", sets);
  }

  static std::string reason_of(const std::exception& e) {
    if (const auto* ce = dynamic_cast<const ConfigError*>(&e)) {
      std::string r;
      for (const auto& i : ce->issues()) {
        if (!r.empty()) r += "; ";
        r += i.key;
        r += ": ";
        r += i.reason;
      }
      return r;
    }
    return e.what();
  }

  /// Server thread: the configuration's own rules, then the controller design.
  std::string validate(const live::ParameterValue& v) {
    std::lock_guard lock(mutex);
    try {
      const Config c = candidate({{v.name, value_text(v.values, v.type)}});
      (void)make_control_constants(c);
      return {};
    } catch (const std::exception& e) {
      // The server names the parameter already.
      std::string r = reason_of(e);
      if (r.rfind(v.name + ": ", 0) == 0) r.erase(0, v.name.size() + 2);
      return r;
    }
  }

  /// Server thread: a reason to confirm the whole request (an unstable design), or "".
  std::string caution(const std::vector<live::ParameterValue>& proposed) {
    std::lock_guard lock(mutex);
    std::map<std::string, std::string> extra;
    std::string what;
    for (const auto& v : proposed) {
      extra[v.name] = value_text(v.values, v.type);
      what += (what.empty() ? "" : ", ") + v.name + " = " + extra[v.name];
    }
    try {
      return unstable_change_reason(candidate({}), candidate(extra), what);
    } catch (const std::exception&) {
      return {};  // a design that fails is the validator's refusal, already given
    }
  }

  void event(const std::string& kind, const std::string& text, nlohmann::json extra = nlohmann::json::object()) {
    extra["t"] = last_t;
    extra["kind"] = kind;
    extra["text"] = text;
    if (server) server->publish(9, telemetry_time_ns(last_t), extra.dump());
  }

  /// Applies `changes` (key -> YAML value) if the whole set passes; an event either way.
  bool apply(const std::map<std::string, std::string>& changes, const std::string& what) {
    Config c;
    try {
      std::lock_guard lock(mutex);
      c = candidate(changes);
      auto t = std::make_unique<TunedController>();
      t->constants = make_control_constants(c);
      t->prototype = make_control_state(t->constants);
      for (const auto& [k, v] : changes) overrides[k] = v;
      config = c;
      owned.push_back(std::move(t));
    } catch (const std::exception& e) {
      event("error", what + ": refused, nothing changed: " + reason_of(e));
      return false;
    }
    rebuild = true;
    accepted.fetch_add(1, std::memory_order_relaxed);
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : changes) j[k] = nlohmann::json::parse(parse_controller_kind(v) ? "\"" + v + "\"" : v, nullptr, false);
    event("parameter", what, {{"changes", j}, {"switch", control.switches() + 1}});
    return true;
  }

  /// Offers the newest constants when the loop has taken the previous offer;
  /// frees the sets the loop no longer reads.
  void hand_over() {
    if (offered != nullptr) {
      if (control.offer_pending()) return;
      // The loop switched to `offered`: every older set is unused.
      in_use = offered;
      offered = nullptr;
      while (owned.front().get() != in_use) owned.pop_front();
    }
    if (rebuild) {
      // Offer only the newest; the ones built since the last offer were never seen by the loop.
      const auto newest = std::prev(owned.end());
      for (auto it = owned.begin(); it != newest;) it = it->get() == in_use ? std::next(it) : owned.erase(it);
      offered = owned.back().get();
      rebuild = false;
      control.offer_constants(offered);
    }
  }

  void publish_row(const TelemetryRow& row) {
    last_t = row.t;
    const std::uint64_t t_ns = telemetry_time_ns(row.t);
    if (server->has_subscribers(1)) {
      msg.clear();
      append_telemetry_json(msg, row);
      server->publish(1, t_ns, msg);
    }
    for (const Pose& p : poses) {
      if (!server->has_subscribers(p.channel)) continue;
      const double x = row.*(p.x), y = row.*(p.y), psi = row.*(p.psi);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(psi)) continue;
      double theta = p.theta ? row.*(p.theta) : 0.0;
      if (!std::isfinite(theta)) theta = 0.0;
      msg.clear();
      append_pose_json(msg, t_ns, x, y, psi, theta);
      server->publish(p.channel, t_ns, msg);
    }
    if (std::isfinite(row.mode) && std::isfinite(row.reason)) {
      const int mode = static_cast<int>(row.mode), reason = static_cast<int>(row.reason);
      const int warn = std::isfinite(row.warn) ? static_cast<int>(row.warn) : 0;
      if (mode != last_mode || reason != last_reason || warn != last_warn) {
        last_mode = mode;
        last_reason = reason;
        last_warn = warn;
        nlohmann::json w = nlohmann::json::array();
        if (warn & kWarnBatteryLow) w.push_back("battery_low");
        if (warn & kWarnBiasNotReady) w.push_back("bias_not_ready");
        if (warn & kWarnSoftStart) w.push_back("soft_start");
        if (warn & kWarnImuBridged) w.push_back("imu_bridged");
        nlohmann::json j = {{"t", row.t},
                            {"mode", mode},
                            {"mode_name", to_string(static_cast<SafetyMode>(mode))},
                            {"reason", reason},
                            {"reason_name", to_string(static_cast<SafetyReason>(reason))},
                            {"warn", warn},
                            {"warnings", w},
                            {"armed", mode != 0}};
        server->publish(8, t_ns, j.dump());
      }
    }
  }

  void handle_command(const live::ClientMessage& m) {
    const std::string topic = m.topic_index < kStationTopicCount ? kStationTopics[m.topic_index] : "?";
    StationCommand c;
    try {
      c = parse_station_command(m.topic_index, std::string_view(m.payload, std::min<std::size_t>(m.size, sizeof m.payload)));
    } catch (const StationCommandError& e) {
      event("error", topic + ": " + e.what());
      return;
    }
    using K = StationCommand::Kind;
    switch (c.kind) {
      case K::arm:
        arm.request_arm();
        event("command", "arm requested");
        return;
      case K::disarm:
        arm.request_disarm();
        event("command", "disarm requested");
        return;
      case K::mission_start:
      case K::mission_stop:
        if (c.kind == K::mission_start) {
          control.request_mission_start();
        } else {
          control.request_mission_stop();
        }
        event("command", c.kind == K::mission_start ? "mission start" : "mission stop");
        return;
      case K::controller:
        apply({{"control.controller", c.controller}}, "controller " + c.controller);
        return;
      case K::drive:
        control.drive(c.forward, c.turn);
        return;
      case K::save: {
        if (opt.save_path.empty()) return event("error", topic + ": saving is not available in this run");
        std::string text;
        {
          std::lock_guard lock(mutex);
          text = dump_config_yaml(config);
        }
        try {
          write_file_atomically(opt.save_path, text);
        } catch (const std::runtime_error& e) {
          return event("error", topic + ": " + e.what());
        }
        event("save", "wrote " + opt.save_path, {{"path", opt.save_path}});
        return;
      }
    }
  }

  void run_worker() {
    TelemetryRow row;
    live::ParameterChange pc;
    live::ClientMessage cm;
    while (!stopping.load(std::memory_order_relaxed)) {
      bool any = false;
      for (int n = 0; n < 256 && rows.try_pop(row); ++n) {
        publish_row(row);
        any = true;
      }
      std::map<std::string, std::string> changes;
      std::string names;
      while (server->poll_parameter_change(pc)) {
        std::vector<double> v(pc.values, pc.values + pc.count);
        changes[pc.name] = value_text(v, pc.type);
        if (!names.empty()) names += ", ";
        names += pc.name;
        names += " = ";
        names += changes[pc.name];
        any = true;
      }
      if (!changes.empty()) apply(changes, "set " + names);
      while (server->poll_client_message(cm)) {
        handle_command(cm);
        any = true;
      }
      hand_over();
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
};

Station::Station(StationOptions options, const Config& config) : impl_(std::make_unique<Impl>(std::move(options), config)) {
  Impl& s = *impl_;
  if (!(s.opt.deadman_s > 0.0) || !std::isfinite(s.opt.deadman_s)) throw std::invalid_argument("live: the deadman time must be > 0");
  live::LiveOptions lo;
  lo.address = s.opt.address;
  lo.port = s.opt.port;
  lo.name = s.opt.name;
  lo.idle_timeout_s = s.opt.idle_timeout_s;
  for (const char* t : kStationTopics) lo.client_topics.push_back({t, true});
  const std::string tschema = telemetry_json_schema(), pschema = pose_in_frame_json_schema();
  const std::string safety_schema = R"({"$schema":"https://json-schema.org/draft/2020-12/schema","title":"balancebot.Safety","description":"The safety state after each change","type":"object","properties":{"t":{"type":"number","description":"time since start [s]"},"mode":{"type":"integer"},"mode_name":{"type":"string"},"reason":{"type":"integer"},"reason_name":{"type":"string"},"warn":{"type":"integer"},"warnings":{"type":"array","items":{"type":"string"}},"armed":{"type":"boolean"}}})";
  const std::string event_schema = R"({"$schema":"https://json-schema.org/draft/2020-12/schema","title":"balancebot.Event","description":"A command, parameter change or refusal of the ground station","type":"object","properties":{"t":{"type":"number","description":"time of the last row [s]"},"kind":{"type":"string","description":"command, parameter, save or error"},"text":{"type":"string"},"changes":{"type":"object"},"switch":{"type":"integer","description":"value the tune column takes when the loop switches to this set"}}})";
  std::vector<live::ChannelSpec> ch = {{"/telemetry", "balancebot.Telemetry", tschema},
                                       {"/pose/truth", "foxglove.PoseInFrame", pschema},
                                       {"/pose/odometry", "foxglove.PoseInFrame", pschema},
                                       {"/pose/reference", "foxglove.PoseInFrame", pschema},
                                       {"/pose/arc", "foxglove.PoseInFrame", pschema},
                                       {"/pose/gyro", "foxglove.PoseInFrame", pschema},
                                       {"/pose/icr", "foxglove.PoseInFrame", pschema},
                                       {"/safety", "balancebot.Safety", safety_schema},
                                       {"/events", "balancebot.Event", event_schema}};
  using R = TelemetryRow;
  s.poses = {{2, &R::true_x, &R::true_y, &R::true_psi, &R::true_theta}, {3, &R::x, &R::y, &R::psi, &R::theta},
             {4, &R::ref_x, &R::ref_y, &R::ref_psi, nullptr},           {5, &R::odo_arc_x, &R::odo_arc_y, &R::odo_arc_psi, &R::theta},
             {6, &R::odo_gyro_x, &R::odo_gyro_y, &R::odo_gyro_psi, &R::theta},
             {7, &R::odo_icr_x, &R::odo_icr_y, &R::odo_icr_psi, &R::theta}};
  std::vector<live::ParameterSpec> params;
  for (const auto& t : kTunables) {
    live::ParameterSpec p;
    p.name = t.name;
    p.type = t.type;
    p.array_size = t.size;
    p.min = -1e9;
    p.max = 1e9;
    p.initial = current_values(config, t);
    if (p.initial.empty() || (t.size && p.initial.size() != t.size)) continue;  // e.g. a full 4x4 Q: not offered
    params.push_back(std::move(p));
  }
  s.server = std::make_unique<live::LiveServer>(
      std::move(lo), std::move(ch), std::move(params), [&s](const live::ParameterValue& v) { return s.validate(v); },
      [&s](const std::vector<live::ParameterValue>& v) { return s.caution(v); });
}

Station::~Station() { stop(); }

void Station::start() {
  Impl& s = *impl_;
  if (s.started) return;
  s.server->start();
  s.started = true;
  s.worker = std::thread([&s] { s.run_worker(); });
}

void Station::stop() {
  Impl& s = *impl_;
  if (!s.started) return;
  // Rows still in the ring reach the viewers first.
  for (int i = 0; i < 50 && s.rows.size() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  s.stopping.store(true);
  if (s.worker.joinable()) s.worker.join();
  s.server->stop();
  s.started = false;
}

std::string Station::url() const { return impl_->server->url(); }
std::uint16_t Station::port() const { return impl_->server->port(); }
TelemetrySink* Station::tee(TelemetrySink* inner) {
  impl_->inner = inner;
  return impl_.get();
}
ArmRequests& Station::arm_requests() { return impl_->arm; }
LiveControl& Station::control() { return impl_->control; }
Config Station::tuned_config() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->config;
}
std::uint64_t Station::rows_dropped() const { return impl_->dropped.load(); }
std::uint64_t Station::changes_accepted() const { return impl_->accepted.load(); }
nlohmann::json Station::summary() const {
  return {{"changes_accepted", changes_accepted()}, {"switches", impl_->control.switches()}, {"rows_dropped", rows_dropped()}};
}

std::unique_ptr<RunAttachment> attach_station(StationOptions options, const Config& config, const std::string& out_dir) {
  options.save_path = (std::filesystem::path(out_dir) / "tuned.yaml").string();
  auto station = std::make_unique<Station>(std::move(options), config);
  station->start();
  std::fprintf(stderr, "live: %s\n", station->url().c_str());
  std::fflush(stderr);
  return station;
}

namespace station_detail {
std::vector<double> current_values(const Config& c, const Tunable& t) {
  const std::string n = t.name;
  auto pid = [&](const PidGains& g, const std::string& k) -> std::vector<double> {
    if (k == "kp") return {g.kp};
    if (k == "ki") return {g.ki};
    if (k == "kd") return {g.kd};
    return {};
  };
  const auto& p = c.control.pid;
  if (n.rfind("control.pid.theta.", 0) == 0) return pid(p.theta, n.substr(18));
  if (n.rfind("control.pid.phi.", 0) == 0) return pid(p.phi, n.substr(16));
  if (n.rfind("control.pid.heading.", 0) == 0) return pid(p.heading, n.substr(20));
  if (n == "control.pid.theta_trim_rad") return {p.theta_trim_rad};
  if (n == "control.lqr.q") {
    const auto& q = c.control.lqr.q;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        if (i != j && q(i, j) != 0.0) return {};
    return {q(0, 0), q(1, 1), q(2, 2), q(3, 3)};
  }
  if (n == "control.lqr.r") return {c.control.lqr.r};
  if (n == "control.limits.duty_max") return {c.control.limits.duty_max};
  if (n == "estimation.theta_dot_cutoff_hz") return {c.estimation.theta_dot_cutoff_hz};
  if (n == "estimation.phi_dot_cutoff_hz") return {c.estimation.phi_dot_cutoff_hz};
  if (n == "drive.max_speed_mps") return {c.drive.max_speed_mps};
  if (n == "drive.max_turn_rate_radps") return {c.drive.max_turn_rate_radps};
  if (n == "drive.max_accel_mps2") return {c.drive.max_accel_mps2};
  if (n == "drive.max_lean_rad") return {c.drive.max_lean_rad};
  return {};
}
}  // namespace station_detail

}  // namespace bb
