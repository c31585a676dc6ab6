// The live server's network side, on Boost.Beast (HTTP/1.1 and WebSocket)
// over Boost.Asio: one io_context run by one thread. Only this file includes
// Beast, so the rest of the program does not pay its compile time.
// GCC 12's -Wnull-dereference fires inside Asio's scheduler once inlined
// here (boost/asio/detail/impl/scheduler.ipp); it is not about our code.
#pragma GCC diagnostic ignored "-Wnull-dereference"
// The armhf build of GCC 12 also sees Beast's zlib tables (inflate_stream.ipp,
// `base -= 257` on a pointer into lbase/lext) as out of bounds once inlined;
// zlib's own idiom, not reached with an index out of bounds.
#pragma GCC diagnostic ignored "-Warray-bounds"
// Beast's string_view is std::string_view (Boost 1.74 would use its own).
#define BOOST_BEAST_USE_STD_STRING_VIEW 1
#include "balancebot/live/live_server.hpp"

#include "balancebot/core/enum_names.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/io/embedded_files.hpp"
#include "balancebot/io/spsc_ring.hpp"
#include "balancebot/live/live_embedded_files.hpp"
#include "balancebot/live/slot_ring.hpp"
#include "balancebot/live/token.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <arpa/inet.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <utility>

namespace bb::live {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

// Named, not anonymous: LiveServer::Impl holds these types, and a class with a
// member of an anonymous namespace's type is refused where this file is one part
// of a unity build's translation unit (-Wsubobject-linkage).
namespace server_detail {

constexpr const char* kCookieName = "bb_live_token";

std::uint64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

/// One-writer counter: the owning thread increments without a locked
/// instruction, any thread may read.
void bump(std::atomic<std::uint64_t>& c, std::uint64_t by = 1) noexcept {
  c.store(c.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
}

constexpr EnumNames<ParameterType, 3> kParameterTypeNames{{{
    {"float64", ParameterType::float64}, {"boolean", ParameterType::boolean}, {"float64_array", ParameterType::float64_array}}}};

std::string parameter_type_name(ParameterType t) { return std::string(kParameterTypeNames.name(t)); }

class WsSession;
class HttpSession;

/// Counts one open connection while it lives (held by the HTTP session, then
/// by the WebSocket session its socket moved to). The count is shared, so a
/// slot may outlive the server's other members during teardown.
struct ConnectionSlot {
  explicit ConnectionSlot(std::shared_ptr<std::atomic<std::uint64_t>> c) : count(std::move(c)) { bump(*count); }
  ~ConnectionSlot() { count->store(count->load(std::memory_order_relaxed) - 1, std::memory_order_relaxed); }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;
  std::shared_ptr<std::atomic<std::uint64_t>> count;
};

std::string lower_ascii(std::string_view v) {
  std::string out(v);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return out;
}

}  // namespace server_detail
using namespace server_detail;

struct LiveServer::Impl {
  // Declared first: destroyed last, after every socket and handler.
  net::io_context ioc{1};

  LiveOptions opt;
  std::vector<Channel> channels;  // id = index + 1
  std::unique_ptr<std::atomic<std::uint32_t>[]> subscribers;
  std::vector<ParameterSpec> specs;
  mutable std::mutex params_mutex;  // guards params (server thread writes, parameter() reads)
  std::map<std::string, ParameterValue> params;
  ParameterValidator validator;
  ParameterConfirmCheck confirm_check;
  SlotRing ring;
  SpscRing<ParameterChange> parameter_ring{64};
  SpscRing<ClientMessage> client_ring{64};
  std::string token;
  bool exposed = false;
  std::string session_id;
  std::uint16_t bound_port = 0;

  std::optional<tcp::acceptor> acceptor;
  std::optional<net::steady_timer> pump_timer;
  std::optional<net::steady_timer> accept_timer;
  std::vector<std::shared_ptr<WsSession>> sessions;
  std::deque<std::weak_ptr<HttpSession>> http_sessions;  // in the order accepted
  std::shared_ptr<std::atomic<std::uint64_t>> connections_open = std::make_shared<std::atomic<std::uint64_t>>(0);
  std::thread thread;
  bool started = false;
  bool stopped = false;

  // Loop-side counters (written by the loop only).
  std::atomic<std::uint64_t> published{0}, dropped_ring_full{0}, dropped_too_large{0};
  // Server-side counters (written by the server thread only).
  std::atomic<std::uint64_t> frames_sent{0}, frames_dropped{0}, clients_connected{0}, clients_total{0},
      http_refused{0}, protocol_errors{0}, parameter_changes{0}, client_messages{0}, connections_evicted{0},
      connections_timed_out{0};

  explicit Impl(LiveOptions o) : opt(std::move(o)), ring(opt.publish_slots, opt.slot_payload_bytes) {}

  void accept_next();
  void pump();
  void shutdown_now();
  bool authorized(const http::request<http::string_body>& req) const;
  bool presents_token(const http::request<http::string_body>& req) const;
  bool host_allowed(const http::request<http::string_body>& req) const;
  bool origin_allowed(const http::request<http::string_body>& req) const;
  void remove_session(const WsSession* s);
  void make_room();
  /// Room for a new WebSocket client; "" or the reason it is refused.
  std::string ws_slot(bool authorized);
  [[nodiscard]] std::chrono::steady_clock::duration idle_timeout() const {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(opt.idle_timeout_s));
  }
};

namespace server_detail {

using Request = http::request<http::string_body>;

struct OutFrame {
  std::shared_ptr<const std::string> data;
  bool text = false;
  bool droppable = false;
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, LiveServer::Impl& s, bool authorized, std::shared_ptr<ConnectionSlot> slot)
      : ws_(std::move(socket)), s_(s), authorized_(authorized), slot_(std::move(slot)), sub_of_channel_(s.channels.size() + 1) {}

  void start(Request req) {
    // Silent for the idle timeout: closed. The ping after half of it is
    // answered by every live client (browsers, Foxglove) by itself, so only a
    // half-open or stalled connection times out.
    websocket::stream_base::timeout timeout{};
    timeout.handshake_timeout = s_.idle_timeout();
    timeout.idle_timeout = s_.idle_timeout();
    timeout.keep_alive_pings = true;
    ws_.set_option(timeout);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, std::string(kSubprotocol));
      res.set(http::field::server, "balancebot-live");
    }));
    // Messages above max_message_bytes get an error status; above 4x the
    // connection is closed (1009) so one client cannot make us buffer more.
    ws_.read_message_max(4 * s_.opt.max_message_bytes);
    ws_.async_accept(req, [self = shared_from_this()](beast::error_code ec) { self->on_accept(ec); });
  }

  bool subscribed(std::uint32_t channel, std::uint32_t& sub_id) const {
    const auto& v = sub_of_channel_[channel];
    if (!v) return false;
    sub_id = *v;
    return true;
  }

  /// A message frame: dropped (and counted) if this client's queue is full.
  void send_frame(std::shared_ptr<const std::string> frame) {
    if (gone_) return;
    if (frames_queued_ >= s_.opt.client_queue_frames || bytes_queued_ + frame->size() > s_.opt.client_queue_bytes) {
      ++dropped_;
      bump(s_.frames_dropped);
      return;
    }
    ++frames_queued_;
    bytes_queued_ += frame->size();
    queue_.push_back({std::move(frame), false, true});
    bump(s_.frames_sent);
    kick();
  }

  /// A control reply (status, parameterValues, ...): never dropped; a client
  /// that lets them pile up is disconnected.
  void send_text(std::string text) {
    if (gone_) return;
    if (queue_.size() > 4 * s_.opt.client_queue_frames + 64) {
      close();
      return;
    }
    bytes_queued_ += text.size();
    queue_.push_back({std::make_shared<const std::string>(std::move(text)), true, false});
    kick();
  }

  void error(const std::string& reason) {
    bump(s_.protocol_errors);
    send_text(status_json(2, reason));
  }

  bool parameter_subscribed(const std::string& name) const { return param_subs_.count(name) != 0; }
  bool authorized() const { return authorized_; }

  /// Closes the socket now (server stop, client misbehaving).
  void close() {
    if (gone_) return;
    detach();
    beast::error_code ec;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return detach();
    s_.sessions.push_back(shared_from_this());
    registered_ = true;
    bump(s_.clients_connected);
    bump(s_.clients_total);
    std::vector<std::string> caps{"parameters", "parametersSubscribe"};
    std::vector<std::string> encodings;
    if (!s_.opt.client_topics.empty()) {
      caps.emplace_back("clientPublish");
      encodings.emplace_back("json");
    }
    send_text(server_info_json(s_.opt.name, caps, encodings, s_.session_id));
    send_text(advertise_json(s_.channels));
    if (!authorized_)
      send_text(status_json(1, "connected without the run's token: parameter changes and command topics are refused"));
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t n) { self->on_read(ec, n); });
  }

  void on_read(beast::error_code ec, std::size_t n) {
    if (ec) {
      // message_too_big: Beast has already failed the connection with 1009.
      if (ec == beast::error::timeout) bump(s_.connections_timed_out);
      return detach();
    }
    const std::string data = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (n > s_.opt.max_message_bytes) {
      error("message of " + std::to_string(n) + " bytes exceeds the limit of " +
            std::to_string(s_.opt.max_message_bytes) + " bytes; ignored");
    } else {
      try {
        if (ws_.got_text())
          handle_text(data);
        else
          handle_binary(data);
      } catch (const ProtocolError& e) {
        error(e.what());
      } catch (const std::exception& e) {
        error(std::string("internal error: ") + e.what());
      }
    }
    if (!gone_) read();
  }

  void handle_text(const std::string& text) {
    const ClientOp op = parse_client_text(text);
    std::visit([this](const auto& m) { handle(m); }, op);
  }

  void handle(const Subscribe& m) {
    for (const auto& item : m.subscriptions) {
      if (item.channel_id == 0 || item.channel_id > s_.channels.size()) {
        error("subscribe: unknown channel id " + std::to_string(item.channel_id));
        continue;
      }
      if (channel_of_sub_.count(item.id) != 0) {
        error("subscribe: subscription id " + std::to_string(item.id) + " is already in use");
        continue;
      }
      if (sub_of_channel_[item.channel_id]) {
        error("subscribe: channel " + std::to_string(item.channel_id) + " is already subscribed (subscription " +
              std::to_string(*sub_of_channel_[item.channel_id]) + ")");
        continue;
      }
      channel_of_sub_[item.id] = item.channel_id;
      sub_of_channel_[item.channel_id] = item.id;
      s_.subscribers[item.channel_id].fetch_add(1, std::memory_order_relaxed);
    }
  }

  void handle(const Unsubscribe& m) {
    for (const auto id : m.subscription_ids) {
      const auto it = channel_of_sub_.find(id);
      if (it == channel_of_sub_.end()) {
        error("unsubscribe: unknown subscription id " + std::to_string(id));
        continue;
      }
      sub_of_channel_[it->second].reset();
      s_.subscribers[it->second].fetch_sub(1, std::memory_order_relaxed);
      channel_of_sub_.erase(it);
    }
  }

  void handle(const ClientAdvertise& m) {
    for (const auto& c : m.channels) {
      std::size_t index = s_.opt.client_topics.size();
      for (std::size_t i = 0; i < s_.opt.client_topics.size(); ++i)
        if (s_.opt.client_topics[i].topic == c.topic) index = i;
      if (index == s_.opt.client_topics.size()) {
        error("advertise: topic \"" + c.topic + "\" is not a client topic of this server");
        continue;
      }
      if (c.encoding != "json") {
        error("advertise: topic \"" + c.topic + "\": encoding \"" + c.encoding + "\" is not supported (json)");
        continue;
      }
      if (client_channels_.count(c.id) != 0) {
        error("advertise: client channel id " + std::to_string(c.id) + " is already advertised");
        continue;
      }
      client_channels_[c.id] = static_cast<std::uint32_t>(index);
    }
  }

  void handle(const ClientUnadvertise& m) {
    for (const auto id : m.channel_ids)
      if (client_channels_.erase(id) == 0) error("unadvertise: unknown client channel id " + std::to_string(id));
  }

  std::vector<ParameterValue> values_of(const std::vector<std::string>& names) {
    std::vector<ParameterValue> out;
    std::lock_guard lock(s_.params_mutex);
    if (names.empty()) {
      for (const auto& [n, v] : s_.params) out.push_back(v);
      return out;
    }
    for (const auto& n : names) {
      const auto it = s_.params.find(n);
      if (it != s_.params.end()) out.push_back(it->second);
    }
    return out;
  }

  std::vector<std::string> unknown_names(const std::vector<std::string>& names) {
    std::vector<std::string> out;
    std::lock_guard lock(s_.params_mutex);
    for (const auto& n : names)
      if (s_.params.count(n) == 0) out.push_back(n);
    return out;
  }

  void handle(const GetParameters& m) {
    for (const auto& n : unknown_names(m.names)) error("getParameters: unknown parameter \"" + n + "\"");
    send_text(parameter_values_json(values_of(m.names), m.id));
  }

  void handle(const SubscribeParameterUpdates& m) {
    for (const auto& n : unknown_names(m.names)) error("subscribeParameterUpdates: unknown parameter \"" + n + "\"");
    for (const auto& v : values_of(m.names)) param_subs_.insert(v.name);
  }

  void handle(const UnsubscribeParameterUpdates& m) {
    if (m.names.empty()) param_subs_.clear();
    for (const auto& n : m.names) param_subs_.erase(n);
  }

  /// The reason `v` cannot be set, or "" if it can.
  std::string check(const SetParameters::Item& item, const ParameterSpec*& spec_out) {
    spec_out = nullptr;
    for (const auto& sp : s_.specs)
      if (sp.name == item.name) spec_out = &sp;
    if (spec_out == nullptr) return "unknown parameter \"" + item.name + "\"";
    const ParameterSpec& sp = *spec_out;
    if (!item.value) return item.name + ": a value is required (parameters cannot be unset)";
    const ParameterValue& v = *item.value;
    if (v.type != sp.type)
      return item.name + ": expected a " + parameter_type_name(sp.type) + " value, got " + parameter_type_name(v.type);
    if (sp.type == ParameterType::float64_array) {
      if (sp.array_size != 0 && v.values.size() != sp.array_size)
        return item.name + ": expected " + std::to_string(sp.array_size) + " values, got " +
               std::to_string(v.values.size());
      if (v.values.size() > kMaxParameterValues || v.values.empty())
        return item.name + ": expected 1 to " + std::to_string(kMaxParameterValues) + " values";
    }
    if (sp.type != ParameterType::boolean)
      for (std::size_t i = 0; i < v.values.size(); ++i)
        if (!(v.values[i] >= sp.min && v.values[i] <= sp.max))
          return item.name + (v.values.size() > 1 ? "[" + std::to_string(i) + "]" : std::string()) +
                 ": must be in [" + num_text(sp.min, 12) + ", " + num_text(sp.max, 12) + "], got " +
                 num_text(v.values[i], 12);
    if (s_.validator) {
      const std::string reason = s_.validator(v);
      if (!reason.empty()) return item.name + ": " + reason;
    }
    return {};
  }

  void handle(const SetParameters& m) {
    std::vector<std::string> names;
    for (const auto& item : m.parameters) names.push_back(item.name);
    if (!authorized_) {
      error("setParameters: refused: changing parameters needs the run's token (connect with ?token=...)");
      if (m.id) send_text(parameter_values_json(values_of(names), m.id));
      return;
    }
    std::vector<std::string> reasons;
    std::set<std::string> seen;
    for (const auto& item : m.parameters) {
      if (!seen.insert(item.name).second) {
        reasons.push_back(item.name + ": given twice");
        continue;
      }
      const ParameterSpec* spec = nullptr;
      const std::string r = check(item, spec);
      if (!r.empty()) reasons.push_back(r);
    }
    if (reasons.empty() && s_.confirm_check && !m.confirm) {
      std::vector<ParameterValue> proposed;
      for (const auto& item : m.parameters) proposed.push_back(*item.value);
      const std::string r = s_.confirm_check(proposed);
      if (!r.empty()) reasons.push_back(r + "; send it again with \"confirm\": true to apply it anyway");
    }
    const std::size_t room = s_.parameter_ring.capacity() - s_.parameter_ring.size();
    if (reasons.empty() && m.parameters.size() > room)
      reasons.push_back("the control loop has not yet taken the previous changes; try again");
    if (!reasons.empty()) {
      std::string all = "setParameters: refused, nothing changed: ";
      for (std::size_t i = 0; i < reasons.size(); ++i) all += (i ? "; " : "") + reasons[i];
      error(all);
      if (m.id) send_text(parameter_values_json(values_of(names), m.id));
      return;
    }
    std::vector<ParameterValue> applied;
    {
      std::lock_guard lock(s_.params_mutex);
      for (const auto& item : m.parameters) {
        ParameterChange c;
        std::snprintf(c.name, sizeof c.name, "%s", item.name.c_str());
        c.type = item.value->type;
        c.count = static_cast<std::uint32_t>(item.value->values.size());
        for (std::size_t i = 0; i < item.value->values.size(); ++i) c.values[i] = item.value->values[i];
        s_.parameter_ring.try_push(c);  // room checked above; this thread is the only producer
        bump(s_.parameter_changes);
        s_.params[item.name].values = item.value->values;
        applied.push_back(s_.params[item.name]);
      }
    }
    if (m.id) send_text(parameter_values_json(applied, m.id));
    const auto sessions = s_.sessions;  // send_text() may close a session, which edits s_.sessions
    for (const auto& session : sessions) {
      std::vector<ParameterValue> mine;
      for (const auto& v : applied)
        if (session->parameter_subscribed(v.name)) mine.push_back(v);
      if (!mine.empty()) session->send_text(parameter_values_json(mine, std::nullopt));
    }
  }

  void handle_binary(const std::string& data) {
    const ClientMessageData m = decode_client_binary(data);
    const auto it = client_channels_.find(m.channel_id);
    if (it == client_channels_.end())
      throw ProtocolError("client message on unadvertised channel id " + std::to_string(m.channel_id));
    const ClientTopic& topic = s_.opt.client_topics[it->second];
    if (topic.command && !authorized_)
      throw ProtocolError("\"" + topic.topic + "\" is a command topic: refused without the run's token");
    if (m.payload.size() > kMaxClientPayload)
      throw ProtocolError("\"" + topic.topic + "\": message of " + std::to_string(m.payload.size()) +
                          " bytes exceeds " + std::to_string(kMaxClientPayload));
    if (!nlohmann::json::accept(m.payload))
      throw ProtocolError("\"" + topic.topic + "\": message is not valid JSON");
    ClientMessage out;
    out.topic_index = it->second;
    out.size = static_cast<std::uint32_t>(m.payload.size());
    out.receive_time_ns = monotonic_ns();
    std::memcpy(out.payload, m.payload.data(), m.payload.size());
    if (!s_.client_ring.try_push(out))
      throw ProtocolError("\"" + topic.topic + "\": the control loop is not taking messages; dropped");
    bump(s_.client_messages);
  }

  void kick() {
    if (writing_ || queue_.empty() || gone_) return;
    writing_ = true;
    ws_.text(queue_.front().text);
    ws_.async_write(net::buffer(*queue_.front().data),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(beast::error_code ec) {
    writing_ = false;
    if (ec) return detach();
    const OutFrame& f = queue_.front();
    bytes_queued_ -= f.data->size();
    if (f.droppable) --frames_queued_;
    queue_.pop_front();
    kick();
  }

  void detach() {
    if (gone_) return;
    gone_ = true;
    for (const auto& [sub, ch] : channel_of_sub_) s_.subscribers[ch].fetch_sub(1, std::memory_order_relaxed);
    channel_of_sub_.clear();
    for (auto& v : sub_of_channel_) v.reset();
    if (registered_) {
      s_.clients_connected.store(s_.clients_connected.load() - 1, std::memory_order_relaxed);
      s_.remove_session(this);
    }
    slot_.reset();
  }

  websocket::stream<beast::tcp_stream> ws_;
  LiveServer::Impl& s_;
  bool authorized_;
  std::shared_ptr<ConnectionSlot> slot_;
  beast::flat_buffer buffer_;
  std::map<std::uint32_t, std::uint32_t> channel_of_sub_;
  std::vector<std::optional<std::uint32_t>> sub_of_channel_;
  std::map<std::uint32_t, std::uint32_t> client_channels_;  // client channel id -> client topic index
  std::set<std::string> param_subs_;
  std::deque<OutFrame> queue_;
  std::size_t frames_queued_ = 0;
  std::size_t bytes_queued_ = 0;
  std::uint64_t dropped_ = 0;
  bool writing_ = false;
  bool gone_ = false;
  bool registered_ = false;
};

struct StaticFile {
  std::string_view data;
  const char* type;
};

std::optional<StaticFile> static_file(std::string_view path) {
  if (path == "/" || path == "/index.html") return StaticFile{live_embedded_file("index.html"), "text/html; charset=utf-8"};
  if (path == "/live.js") return StaticFile{live_embedded_file("live.js"), "text/javascript; charset=utf-8"};
  if (path == "/live.css") return StaticFile{live_embedded_file("live.css"), "text/css; charset=utf-8"};
  // uPlot: the very bytes the report embeds (io/embedded_files.hpp), not a second copy.
  if (path == "/uPlot.iife.min.js")
    return StaticFile{embedded_file("node_modules/uplot/dist/uPlot.iife.min.js"), "text/javascript; charset=utf-8"};
  if (path == "/uPlot.min.css")
    return StaticFile{embedded_file("node_modules/uplot/dist/uPlot.min.css"), "text/css; charset=utf-8"};
  return std::nullopt;
}

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, LiveServer::Impl& s)
      : stream_(std::move(socket)), s_(s), slot_(std::make_shared<ConnectionSlot>(s.connections_open)) {}

  void run() { read(); }

  /// Still an HTTP connection holding its slot (not evicted, not a WebSocket).
  bool holds_slot() const { return slot_ != nullptr; }
  /// A request on it carried the token.
  bool shown_token() const { return authorized_; }

  /// Closes the connection now to make room for a new one.
  void evict() {
    if (!slot_) return;
    slot_.reset();
    stream_.close();
  }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(8 * 1024);
    parser_->body_limit(s_.opt.max_message_bytes);
    stream_.expires_after(s_.idle_timeout());
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream) return shutdown();
    if (ec == beast::error::timeout && slot_) bump(s_.connections_timed_out);
    if (ec) {
      // Malformed request line or headers, header or body too large: answer 400 once and close.
      if (ec != net::error::operation_aborted && ec != beast::error::timeout && ec != net::error::eof &&
          ec != net::error::connection_reset) {
        bump(s_.http_refused);
        Request dummy;
        dummy.version(11);
        return respond(dummy, http::status::bad_request, "bad request: " + ec.message() + "\n", false);
      }
      return shutdown();
    }
    Request req = parser_->release();
    if (!s_.host_allowed(req))
      return refuse(req, http::status::forbidden, "Host not allowed: the server listens on loopback only\n");
    if (!s_.origin_allowed(req))
      return refuse(req, http::status::forbidden,
                    "Origin not allowed: a page from another origin may not use this server (open the server's own URL)\n");
    const bool authorized = s_.authorized(req);
    authorized_ = authorized_ || authorized;
    if (s_.exposed && !authorized)
      return refuse(req, http::status::unauthorized, "this server needs the run's token (?token=...)\n");

    if (websocket::is_upgrade(req)) {
      const std::string offered(req[http::field::sec_websocket_protocol]);
      bool has = false;
      std::string_view rest = offered;
      while (!rest.empty()) {
        const auto comma = rest.find(',');
        std::string_view p = rest.substr(0, comma);
        while (!p.empty() && p.front() == ' ') p.remove_prefix(1);
        while (!p.empty() && p.back() == ' ') p.remove_suffix(1);
        has = has || p == kSubprotocol;
        if (comma == std::string_view::npos) break;
        rest = rest.substr(comma + 1);
      }
      if (!has) return refuse(req, http::status::bad_request, "WebSocket subprotocol foxglove.websocket.v1 required\n");
      const std::string full = s_.ws_slot(authorized);
      if (!full.empty()) return refuse(req, http::status::service_unavailable, full);
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), s_, authorized, std::move(slot_))->start(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head)
      return refuse(req, http::status::method_not_allowed, "only GET and HEAD\n");
    const auto file = static_file(target_path(req.target()));
    if (!file || file->data.empty()) return refuse(req, http::status::not_found, "not found\n");

    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
    res->set(http::field::content_type, file->type);
    res->set(http::field::cache_control, "no-store");
    res->set("X-Content-Type-Options", "nosniff");
    res->set("Referrer-Policy", "no-referrer");
    res->set("Content-Security-Policy",
             "default-src 'self'; connect-src 'self' ws: wss:; img-src 'self' data:; style-src 'self' 'unsafe-inline'; "
             "frame-ancestors 'none'");
    if (authorized)
      res->set(http::field::set_cookie, std::string(kCookieName) + "=" + s_.token + "; HttpOnly; SameSite=Strict; Path=/");
    if (req.method() == http::verb::get) res->body() = std::string(file->data);
    res->content_length(file->data.size());
    res->keep_alive(req.keep_alive());
    write(res);
  }

  void refuse(const Request& req, http::status status, std::string body) {
    bump(s_.http_refused);
    respond(req, status, std::move(body), false);
  }

  void respond(const Request& req, http::status status, std::string body, bool keep_alive) {
    auto res = std::make_shared<http::response<http::string_body>>(status, req.version() ? req.version() : 11);
    res->set(http::field::content_type, "text/plain; charset=utf-8");
    res->set(http::field::cache_control, "no-store");
    res->body() = std::move(body);
    res->prepare_payload();
    res->keep_alive(keep_alive);
    write(res);
  }

  void write(std::shared_ptr<http::response<http::string_body>> res) {
    stream_.expires_after(s_.idle_timeout());  // a client that does not read the answer
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
      if (ec || !res->keep_alive()) return self->shutdown();
      self->read();
    });
  }

  void shutdown() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  LiveServer::Impl& s_;
  std::shared_ptr<ConnectionSlot> slot_;  // null once evicted or handed to a WebSocket session
  bool authorized_ = false;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

}  // namespace server_detail

bool LiveServer::Impl::authorized(const Request& req) const {
  if (presents_token(req)) return true;
  const std::optional<std::string_view> cookie = cookie_value(req[http::field::cookie], kCookieName);
  return cookie && constant_time_equal(*cookie, token);
}

bool LiveServer::Impl::presents_token(const Request& req) const {
  std::optional<std::string_view> presented = query_parameter(req.target(), "token");
  const auto auth = req[http::field::authorization];
  if (!presented && auth.size() > 7 && auth.substr(0, 7) == "Bearer ") presented = auth.substr(7);
  return presented && constant_time_equal(*presented, token);
}

bool LiveServer::Impl::origin_allowed(const Request& req) const {
  // Browsers send Origin with every WebSocket upgrade and cross-origin request;
  // curl, Foxglove's native clients and the tests send none.
  const auto it = req.find(http::field::origin);
  if (it == req.end()) return true;
  const std::string origin = lower_ascii(it->value());
  const std::string host = lower_ascii(req[http::field::host]);
  if (!host.empty() && (origin == "http://" + host || origin == "https://" + host)) return true;
  // A page elsewhere that was given the token (Foxglove's web app opened with
  // the run's URL) may connect; the cookie does not count: a browser would send
  // it for any page of the same host.
  return presents_token(req);
}

void LiveServer::Impl::make_room() {
  std::erase_if(http_sessions, [](const std::weak_ptr<HttpSession>& w) { return w.expired(); });
  if (connections_open->load(std::memory_order_relaxed) < opt.max_connections) return;
  // The oldest connection that has not shown the token; else the oldest HTTP one.
  std::shared_ptr<HttpSession> victim, fallback;
  for (const auto& w : http_sessions) {
    const auto h = w.lock();
    if (!h || !h->holds_slot()) continue;
    if (!h->shown_token()) {
      victim = h;
      break;
    }
    if (!fallback) fallback = h;
  }
  if (!victim) victim = fallback;
  if (!victim) return;
  victim->evict();
  bump(connections_evicted);
}

bool LiveServer::Impl::host_allowed(const Request& req) const {
  if (exposed) return true;  // the token guards an exposed server
  // On loopback, refuse Host names other than the loopback ones, so a web page
  // that rebinds its own name to 127.0.0.1 (DNS rebinding) cannot read the page.
  const std::string_view host = req[http::field::host];
  const std::string p = ":" + std::to_string(bound_port);
  return host == "127.0.0.1" + p || host == "localhost" + p || host == "[::1]" + p || host == opt.address + p ||
         host == "[" + opt.address + "]" + p;
}

void LiveServer::Impl::remove_session(const WsSession* s) {
  for (auto it = sessions.begin(); it != sessions.end(); ++it)
    if (it->get() == s) {
      sessions.erase(it);
      return;
    }
}

std::string LiveServer::Impl::ws_slot(bool with_token) {
  std::size_t same = 0;
  std::shared_ptr<WsSession> oldest;
  for (const auto& w : sessions)
    if (w->authorized() == with_token && same++ == 0) oldest = w;
  if (!with_token && same >= opt.max_clients)
    return "too many clients without the run's token (" + std::to_string(opt.max_clients) +
           "); further slots are kept for connections with the token (?token=...)\n";
  if (with_token && same >= opt.token_clients && oldest) {
    oldest->close();  // the operator's newest page always connects
    bump(connections_evicted);
  }
  return {};
}

void LiveServer::Impl::accept_next() {
  acceptor->async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor->is_open()) return;
    if (ec) {
      // Out of descriptors (or another transient failure): try again shortly
      // rather than spinning on the failing accept.
      accept_timer->expires_after(std::chrono::milliseconds(50));
      accept_timer->async_wait([this](beast::error_code e) {
        if (!e && !stopped) accept_next();
      });
      return;
    }
    make_room();
    auto session = std::make_shared<HttpSession>(std::move(socket), *this);
    http_sessions.push_back(session);
    session->run();
    accept_next();
  });
}

void LiveServer::Impl::pump() {
  SlotRing::Header h;
  const unsigned char* payload = nullptr;
  while (ring.front(h, payload)) {
    if (h.channel >= 1 && h.channel <= channels.size() && subscribers[h.channel].load(std::memory_order_relaxed) != 0) {
      for (const auto& session : sessions) {
        std::uint32_t sub = 0;
        if (!session->subscribed(h.channel, sub)) continue;
        auto frame = std::make_shared<std::string>(kMessageDataHeaderBytes + h.size, '\0');
        write_message_data_header(reinterpret_cast<unsigned char*>(frame->data()), sub, h.time_ns);
        std::memcpy(frame->data() + kMessageDataHeaderBytes, payload, h.size);
        session->send_frame(std::move(frame));
      }
    }
    ring.pop();
  }
  pump_timer->expires_after(std::chrono::milliseconds(opt.poll_period_ms));
  pump_timer->async_wait([this](beast::error_code ec) {
    if (!ec && !stopped) pump();
  });
}

void LiveServer::Impl::shutdown_now() {
  stopped = true;
  beast::error_code ec;
  if (acceptor) acceptor->close(ec);
  if (pump_timer) pump_timer->cancel();
  if (accept_timer) accept_timer->cancel();
  for (const auto& w : http_sessions)
    if (const auto h = w.lock()) h->evict();
  http_sessions.clear();
  const auto all = sessions;  // close() removes from `sessions`
  for (const auto& s : all) s->close();
  sessions.clear();
  ioc.stop();
}

LiveServer::LiveServer(LiveOptions options, std::vector<ChannelSpec> channels, std::vector<ParameterSpec> parameters,
                       ParameterValidator validator, ParameterConfirmCheck confirm_check) {
  if (options.max_message_bytes < 64 || options.max_message_bytes > (std::size_t{64} << 20))
    throw std::invalid_argument("live: max_message_bytes must be in [64, 64 MiB]");
  if (options.client_queue_frames == 0) throw std::invalid_argument("live: client_queue_frames must be >= 1");
  if (options.poll_period_ms < 1 || options.poll_period_ms > 100)
    throw std::invalid_argument("live: poll_period_ms must be in [1, 100]");
  if (options.max_clients == 0) throw std::invalid_argument("live: max_clients must be >= 1");
  if (options.token_clients == 0) throw std::invalid_argument("live: token_clients must be >= 1");
  if (options.max_connections < options.max_clients + options.token_clients + 4)
    throw std::invalid_argument("live: max_connections must be at least max_clients + token_clients + 4");
  if (!(options.idle_timeout_s >= 0.05 && options.idle_timeout_s <= 86400.0))
    throw std::invalid_argument("live: idle_timeout_s must be in [0.05, 86400] s");
  in_addr v4{};
  in6_addr v6{};
  if (inet_pton(AF_INET, options.address.c_str(), &v4) != 1 && inet_pton(AF_INET6, options.address.c_str(), &v6) != 1)
    throw std::invalid_argument("live: address \"" + options.address + "\" is not an IPv4 or IPv6 address");
  impl_ = std::make_unique<Impl>(std::move(options));
  Impl& s = *impl_;
  std::set<std::string> topics;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    if (channels[i].topic.empty()) throw std::invalid_argument("live: channel " + std::to_string(i + 1) + " has no topic");
    if (!topics.insert(channels[i].topic).second)
      throw std::invalid_argument("live: topic \"" + channels[i].topic + "\" declared twice");
    if (!nlohmann::json::accept(channels[i].schema))
      throw std::invalid_argument("live: topic \"" + channels[i].topic + "\": schema is not valid JSON");
    Channel c;
    c.id = static_cast<std::uint32_t>(i + 1);
    c.topic = channels[i].topic;
    c.schema_name = channels[i].schema_name;
    c.schema = channels[i].schema;
    s.channels.push_back(std::move(c));
  }
  s.subscribers = std::make_unique<std::atomic<std::uint32_t>[]>(s.channels.size() + 1);
  for (const auto& p : parameters) {
    if (p.name.empty() || p.name.size() >= kMaxParameterName)
      throw std::invalid_argument("live: parameter name \"" + p.name + "\" must have 1 to " +
                                  std::to_string(kMaxParameterName - 1) + " bytes");
    if (s.params.count(p.name) != 0) throw std::invalid_argument("live: parameter \"" + p.name + "\" declared twice");
    const std::size_t n = p.initial.size();
    if ((p.type != ParameterType::float64_array && n != 1) ||
        (p.type == ParameterType::float64_array &&
         (n == 0 || n > kMaxParameterValues || (p.array_size != 0 && n != p.array_size))))
      throw std::invalid_argument("live: parameter \"" + p.name + "\": initial value has the wrong number of values");
    if (!(p.min <= p.max)) throw std::invalid_argument("live: parameter \"" + p.name + "\": min > max");
    for (const double v : p.initial)
      if (!std::isfinite(v) || (p.type != ParameterType::boolean && (v < p.min || v > p.max)))
        throw std::invalid_argument("live: parameter \"" + p.name + "\": initial value out of [min, max]");
    s.params[p.name] = ParameterValue{p.name, p.type, p.initial};
  }
  s.specs = std::move(parameters);
  s.validator = std::move(validator);
  s.confirm_check = std::move(confirm_check);
  s.token = s.opt.token.empty() ? make_token() : s.opt.token;
  s.exposed = !is_loopback_address(s.opt.address);
  s.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
}

LiveServer::~LiveServer() { stop(); }

void LiveServer::start() {
  Impl& s = *impl_;
  if (s.started) throw std::logic_error("live: start() called twice");
  beast::error_code ec;
  const auto address = net::ip::make_address(s.opt.address, ec);
  if (ec) throw std::runtime_error("live: address \"" + s.opt.address + "\": " + ec.message());
  const tcp::endpoint endpoint(address, s.opt.port);
  s.acceptor.emplace(s.ioc);
  s.acceptor->open(endpoint.protocol(), ec);
  if (!ec) s.acceptor->set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor->bind(endpoint, ec);
  if (!ec) s.acceptor->listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("live: cannot listen on " + s.opt.address + ":" + std::to_string(s.opt.port) + ": " +
                             ec.message());
  s.bound_port = s.acceptor->local_endpoint().port();
  s.pump_timer.emplace(s.ioc);
  s.accept_timer.emplace(s.ioc);
  s.accept_next();
  s.pump();
  s.started = true;
  s.thread = std::thread([&s] {
    for (;;) {
      try {
        s.ioc.run();
        return;
      } catch (const std::exception&) {
        // A handler threw outside the places that answer clients: keep serving.
        if (s.stopped) return;
      }
    }
  });
}

void LiveServer::stop() {
  if (!impl_) return;
  Impl& s = *impl_;
  if (!s.started || s.stopped) return;
  net::post(s.ioc, [&s] { s.shutdown_now(); });
  if (s.thread.joinable()) s.thread.join();
  s.stopped = true;
}

std::uint16_t LiveServer::port() const { return impl_->bound_port; }
const std::string& LiveServer::token() const { return impl_->token; }
bool LiveServer::exposed() const { return impl_->exposed; }

std::string LiveServer::url() const {
  const auto& a = impl_->opt.address;
  const std::string host = a.find(':') != std::string::npos ? "[" + a + "]" : a;
  return "http://" + host + ":" + std::to_string(port()) + "/?token=" + impl_->token;
}

unsigned char* LiveServer::claim(ChannelId id) noexcept {
  Impl& s = *impl_;
  if (id == 0 || id > s.channels.size()) return nullptr;
  unsigned char* slot = s.ring.try_claim();
  if (slot == nullptr) bump(s.dropped_ring_full);
  return slot;
}

bool LiveServer::commit(ChannelId id, std::size_t size, std::uint64_t time_ns) noexcept {
  Impl& s = *impl_;
  if (size > s.ring.payload_bytes()) {
    bump(s.dropped_too_large);
    return false;
  }
  s.ring.commit(id, static_cast<std::uint32_t>(size), time_ns);
  bump(s.published);
  return true;
}

std::size_t LiveServer::slot_capacity() const noexcept { return impl_->ring.payload_bytes(); }

bool LiveServer::publish(ChannelId id, std::uint64_t time_ns, std::string_view payload) noexcept {
  Impl& s = *impl_;
  if (payload.size() > s.ring.payload_bytes()) {
    bump(s.dropped_too_large);
    return false;
  }
  unsigned char* slot = claim(id);
  if (slot == nullptr) return false;
  std::memcpy(slot, payload.data(), payload.size());
  return commit(id, payload.size(), time_ns);
}

bool LiveServer::has_subscribers(ChannelId id) const noexcept {
  const Impl& s = *impl_;
  return id >= 1 && id <= s.channels.size() && s.subscribers[id].load(std::memory_order_relaxed) != 0;
}

std::size_t LiveServer::queued() const noexcept { return impl_->ring.size(); }

bool LiveServer::poll_parameter_change(ParameterChange& out) noexcept { return impl_->parameter_ring.try_pop(out); }
bool LiveServer::poll_client_message(ClientMessage& out) noexcept { return impl_->client_ring.try_pop(out); }

LiveStats LiveServer::stats() const {
  const Impl& s = *impl_;
  LiveStats st;
  st.published = s.published.load();
  st.dropped_ring_full = s.dropped_ring_full.load();
  st.dropped_too_large = s.dropped_too_large.load();
  st.frames_sent = s.frames_sent.load();
  st.frames_dropped_slow_client = s.frames_dropped.load();
  st.clients_connected = s.clients_connected.load();
  st.clients_total = s.clients_total.load();
  st.http_refused = s.http_refused.load();
  st.protocol_errors = s.protocol_errors.load();
  st.parameter_changes = s.parameter_changes.load();
  st.client_messages = s.client_messages.load();
  st.connections_open = s.connections_open->load();
  st.connections_evicted = s.connections_evicted.load();
  st.connections_timed_out = s.connections_timed_out.load();
  return st;
}

ParameterValue LiveServer::parameter(const std::string& name) const {
  std::lock_guard lock(impl_->params_mutex);
  return impl_->params.at(name);
}

}  // namespace bb::live
