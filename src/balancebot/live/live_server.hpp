#pragma once
/// @file live_server.hpp
/// The live server: Foxglove WebSocket protocol (`foxglove.websocket.v1`) and
/// the built-in page over HTTP, on its own thread, fed by the tick loop
/// through lock-free bounded queues (docs/live.md).
///
/// Threads. start() runs one server thread (Boost.Asio event loop: accept,
/// HTTP, WebSocket reads and writes, parameter validation). The tick loop
/// ("the loop") is the only thread that may call the loop-side functions:
/// publish(), publish_with(), has_subscribers(), poll_parameter_change(),
/// poll_client_message(). They never block, lock or allocate: publish copies
/// the payload into a preallocated slot of a SlotRing and returns; when the
/// ring is full, or the payload does not fit a slot, the message is dropped
/// and counted (stats()). The server thread drains the ring every
/// `poll_period_ms` and queues a frame for each subscribed client; a client
/// whose queue is full (slow or stalled) loses that frame (counted per
/// client and in stats()), never the others and never the loop.
///
/// Parameters. Clients get, set and subscribe to the parameters declared in
/// the constructor. A set request is checked on the server thread: it must
/// carry the token (even on loopback), every name must be declared, the type
/// must match, each value must lie in [min, max] and the caller's validator
/// must accept it; then the confirm check judges the whole request, and a
/// reason it gives refuses it unless the request says `"confirm": true`. A
/// request is applied whole or not at all; refusals get an
/// error status with the reasons and, when the request had an id, a
/// parameterValues reply with the unchanged values. Accepted changes go to the
/// loop through a ring it drains with poll_parameter_change().
///
/// Client publish. Clients may advertise channels only on the topics declared
/// in LiveOptions::client_topics (encoding "json"); messages on topics marked
/// `command` need the token even on loopback. Accepted messages go to the loop
/// through a ring it drains with poll_client_message().
///
/// Connections. A request whose `Origin` header is not the server's own
/// origin (`http://` + its `Host`) is refused (403), on loopback as on an
/// exposed server, unless it carries the token itself (query or Authorization
/// header; the cookie, which a browser adds by itself, does not count);
/// requests without `Origin` (not from a web page) are served as before.
/// WebSocket slots are kept for token holders (LiveOptions::token_clients),
/// the open connections are bounded (max_connections) and silent ones closed
/// (idle_timeout_s).

#include "balancebot/live/protocol.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace bb::live {

/// A channel the server advertises (the loop publishes JSON messages on it).
struct ChannelSpec {
  std::string topic;        ///< e.g. "/telemetry"
  std::string schema_name;  ///< e.g. "balancebot.Telemetry"
  std::string schema;       ///< JSON Schema text of one message
};

/// A parameter clients may read and set.
struct ParameterSpec {
  std::string name;  ///< e.g. "control.pid.theta.kp"
  ParameterType type = ParameterType::float64;
  std::vector<double> initial;  ///< one value (float64, boolean 0/1) or array_size values
  double min = -1e300;          ///< every value must lie in [min, max] (float64, float64_array)
  double max = 1e300;
  std::size_t array_size = 0;   ///< float64_array: the required length (0: any length up to kMaxParameterValues)
};

/// A topic clients may publish on (client publish, encoding "json").
struct ClientTopic {
  std::string topic;     ///< e.g. "/cmd/drive"
  bool command = false;  ///< needs the token even on loopback (moves the robot, changes a mode)
};

inline constexpr std::size_t kMaxParameterName = 96;   ///< bytes, including the terminating zero
inline constexpr std::size_t kMaxParameterValues = 16;
inline constexpr std::size_t kMaxClientPayload = 1024; ///< bytes of one client message handed to the loop

/// One accepted parameter change, as the loop receives it (trivially copyable).
struct ParameterChange {
  char name[kMaxParameterName] = {};
  ParameterType type = ParameterType::float64;
  std::uint32_t count = 0;
  double values[kMaxParameterValues] = {};
};

/// One client message on a declared topic, as the loop receives it.
struct ClientMessage {
  std::uint32_t topic_index = 0;  ///< index into LiveOptions::client_topics
  std::uint32_t size = 0;
  std::uint64_t receive_time_ns = 0;  ///< CLOCK_MONOTONIC at arrival on the server thread
  char payload[kMaxClientPayload] = {};
};

struct LiveOptions {
  std::string address = "127.0.0.1";  ///< IPv4/IPv6 literal to bind; not loopback => token on every request
  std::uint16_t port = 0;             ///< 0: the kernel picks a free port (see LiveServer::port())
  std::string token;                  ///< empty: make_token() (128 random bits)
  std::string name = "balancebot";    ///< serverInfo.name
  std::size_t max_message_bytes = 64 * 1024;  ///< larger client messages get an error status (4x: closed, 1009)
  std::size_t publish_slots = 256;            ///< loop -> server ring
  std::size_t slot_payload_bytes = 4096;      ///< largest message the loop can publish
  std::size_t client_queue_frames = 256;      ///< per client; beyond it frames are dropped
  std::size_t client_queue_bytes = 4 * 1024 * 1024;
  /// WebSocket clients connected without the run's token (read-only viewers);
  /// one more gets 503.
  std::size_t max_clients = 8;
  /// WebSocket slots only connections with the token take, apart from
  /// max_clients, so token-less clients can never lock the operator out; when
  /// they are all taken, the oldest token holder's connection is closed for the
  /// new one.
  std::size_t token_clients = 8;
  /// Open connections (HTTP and WebSocket) at most; at the limit a new
  /// connection closes the oldest HTTP connection that has not shown the token.
  /// Must exceed max_clients + token_clients by at least 4.
  std::size_t max_connections = 64;
  /// A connection silent this long is closed [s]: an HTTP connection that has
  /// not sent a whole request (or is idle between requests), a WebSocket that
  /// does not answer the ping sent after half of it (half-open, stalled).
  double idle_timeout_s = 30.0;
  int poll_period_ms = 2;                     ///< how often the server thread drains the ring
  std::vector<ClientTopic> client_topics;
};

/// Accepts (returns "") or rejects (returns the reason) one proposed value.
/// Runs on the server thread, never on the loop.
using ParameterValidator = std::function<std::string(const ParameterValue& proposed)>;

/// Judges a whole set request whose every item the validator accepted: ""
/// accepts it; a reason (naming the key, the value and why) refuses it unless
/// the request carries `"confirm": true`. For changes the caller can apply but
/// advises against, such as gains whose closed loop is unstable. Runs on the
/// server thread.
using ParameterConfirmCheck = std::function<std::string(const std::vector<ParameterValue>& proposed)>;

struct LiveStats {
  std::uint64_t published = 0;                 ///< messages the loop handed over
  std::uint64_t dropped_ring_full = 0;         ///< loop side: ring full
  std::uint64_t dropped_too_large = 0;         ///< loop side: payload larger than a slot
  std::uint64_t frames_sent = 0;               ///< message frames queued to clients
  std::uint64_t frames_dropped_slow_client = 0;
  std::uint64_t clients_connected = 0;         ///< now
  std::uint64_t clients_total = 0;             ///< since start
  std::uint64_t http_refused = 0;              ///< requests refused (token, host, origin, method, path, 503)
  std::uint64_t connections_open = 0;          ///< TCP connections now (HTTP and WebSocket)
  std::uint64_t connections_evicted = 0;       ///< closed to make room for a new one (limits above)
  std::uint64_t connections_timed_out = 0;     ///< closed after idle_timeout_s of silence
  std::uint64_t protocol_errors = 0;           ///< client frames answered with an error status
  std::uint64_t parameter_changes = 0;         ///< accepted and queued to the loop
  std::uint64_t client_messages = 0;           ///< accepted and queued to the loop
};

class LiveServer {
 public:
  using ChannelId = std::uint32_t;

  /// Declares the channels (ids 1..n in order) and parameters; binds nothing
  /// yet. @throws std::invalid_argument for a bad option, a duplicate topic or
  /// parameter, or an initial value out of its own range.
  LiveServer(LiveOptions options, std::vector<ChannelSpec> channels, std::vector<ParameterSpec> parameters = {},
             ParameterValidator validator = {}, ParameterConfirmCheck confirm_check = {});
  ~LiveServer();  ///< stop()
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  /// Binds and starts the server thread. @throws std::runtime_error if the
  /// address cannot be bound (with the system's reason).
  void start();
  /// Closes every connection and joins the thread. Idempotent.
  void stop();

  [[nodiscard]] std::uint16_t port() const;
  [[nodiscard]] const std::string& token() const;
  /// "http://ADDR:PORT/?token=TOKEN" (the page; the WebSocket is the same URL with ws://).
  [[nodiscard]] std::string url() const;
  [[nodiscard]] bool exposed() const;  ///< bound to a non-loopback address

  // ---- loop side (one thread) -------------------------------------------

  /// Copies `payload` into a slot for channel `id` (1..n). Never blocks.
  /// False (and counted) if the ring is full, the payload is larger than a
  /// slot or the id is unknown.
  bool publish(ChannelId id, std::uint64_t time_ns, std::string_view payload) noexcept;

  /// Like publish(), but `fill(char* buf, std::size_t capacity) -> std::size_t`
  /// writes the payload straight into the slot and returns its length (a
  /// value > capacity means it did not fit: the message is dropped).
  template <class Fill>
  bool publish_with(ChannelId id, std::uint64_t time_ns, Fill&& fill) noexcept {
    unsigned char* slot = claim(id);
    if (slot == nullptr) return false;
    const std::size_t n = fill(reinterpret_cast<char*>(slot), slot_capacity());
    return commit(id, n, time_ns);
  }

  /// Whether any client is subscribed to `id` now (a relaxed read: lets the
  /// loop skip formatting a message nobody will see).
  [[nodiscard]] bool has_subscribers(ChannelId id) const noexcept;

  /// Messages published and not yet taken by the server thread (any thread).
  [[nodiscard]] std::size_t queued() const noexcept;

  /// The next accepted parameter change, if any.
  bool poll_parameter_change(ParameterChange& out) noexcept;
  /// The next accepted client message, if any.
  bool poll_client_message(ClientMessage& out) noexcept;

  /// Counters (any thread; each read is atomic, the set is not a snapshot).
  [[nodiscard]] LiveStats stats() const;

  /// The current value of a declared parameter (server's table; any thread).
  /// @throws std::out_of_range for an unknown name.
  [[nodiscard]] ParameterValue parameter(const std::string& name) const;

  struct Impl;

 private:
  unsigned char* claim(ChannelId id) noexcept;
  bool commit(ChannelId id, std::size_t size, std::uint64_t time_ns) noexcept;
  [[nodiscard]] std::size_t slot_capacity() const noexcept;

  std::unique_ptr<Impl> impl_;
};

}  // namespace bb::live
