#pragma once
/// @file protocol.hpp
/// Encoding and decoding of the Foxglove WebSocket protocol, subprotocol
/// `foxglove.websocket.v1` (docs/live.md lists what balancebot implements).
/// Pure functions over strings: no sockets, no threads, so every message shape
/// is unit-tested on its own (protocol_test.cpp).
///
/// Text frames are JSON objects with an `op` field; binary frames start with a
/// one-byte opcode and carry little-endian integers:
///
///   server Message Data (0x01): u8 op | u32 subscription id | u64 receive time [ns] | payload
///   client Message Data (0x01): u8 op | u32 client channel id | payload
///
/// Malformed client input throws ProtocolError with a reason that the server
/// sends back as an error status; it never changes any state.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace bb::live {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";
inline constexpr std::uint8_t kOpMessageData = 0x01;        ///< server and client binary opcode
inline constexpr std::uint8_t kOpServiceCallRequest = 0x02; ///< client binary opcode (not supported)
inline constexpr std::size_t kMessageDataHeaderBytes = 13;  ///< 1 + 4 + 8
inline constexpr std::size_t kClientMessageHeaderBytes = 5; ///< 1 + 4

/// A client message that breaks the protocol (bad JSON, missing or mistyped
/// field, unknown op, short binary frame). what() is the reason sent back.
struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// ---------------------------------------------------------------- binary

/// Writes the 13-byte Message Data header at `out` (which must have room).
void write_message_data_header(unsigned char* out, std::uint32_t subscription_id,
                               std::uint64_t receive_time_ns) noexcept;
/// Header + payload in one string.
std::string encode_message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                                std::string_view payload);

struct MessageData {
  std::uint32_t subscription_id = 0;
  std::uint64_t receive_time_ns = 0;
  std::string_view payload;  ///< points into the decoded frame
};
/// Decodes a server Message Data frame. @throws ProtocolError if it is not one.
MessageData decode_message_data(std::string_view frame);

struct ClientMessageData {
  std::uint32_t channel_id = 0;
  std::string_view payload;  ///< points into the decoded frame
};
/// Client binary frame (opcode 0x01). @throws ProtocolError for any other
/// opcode, an empty or short frame.
ClientMessageData decode_client_binary(std::string_view frame);
/// The inverse, for tests and for clients written in C++.
std::string encode_client_message_data(std::uint32_t channel_id, std::string_view payload);

// ---------------------------------------------------------------- server JSON

struct Channel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding = "json";
  std::string schema_name;
  std::string schema;                          ///< JSON Schema text
  std::string schema_encoding = "jsonschema";
};

/// Parameter value types the server offers (the spec's `type` field:
/// float64 -> "float64", float64_array -> "float64_array"; booleans untyped).
enum class ParameterType { float64, boolean, float64_array };

struct ParameterValue {
  std::string name;
  ParameterType type = ParameterType::float64;
  std::vector<double> values;  ///< one value for float64 and boolean (0 or 1)
};

std::string server_info_json(std::string_view name, const std::vector<std::string>& capabilities,
                             const std::vector<std::string>& supported_encodings,
                             std::string_view session_id);
std::string advertise_json(const std::vector<Channel>& channels);
/// level: 0 info, 1 warning, 2 error.
std::string status_json(int level, std::string_view message);
std::string parameter_values_json(const std::vector<ParameterValue>& parameters,
                                  const std::optional<std::string>& id);

// ---------------------------------------------------------------- client JSON

struct Subscribe {
  struct Item {
    std::uint32_t id;
    std::uint32_t channel_id;
  };
  std::vector<Item> subscriptions;
};
struct Unsubscribe {
  std::vector<std::uint32_t> subscription_ids;
};
struct ClientChannel {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;
  std::string schema_name;
};
struct ClientAdvertise {
  std::vector<ClientChannel> channels;
};
struct ClientUnadvertise {
  std::vector<std::uint32_t> channel_ids;
};
struct GetParameters {
  std::vector<std::string> names;  ///< empty: all
  std::optional<std::string> id;
};
struct SetParameters {
  struct Item {
    std::string name;
    /// Parsed value: numbers, a boolean (0/1) or a number array; nullopt when
    /// the client sent none (an unset request, which balancebot refuses).
    std::optional<ParameterValue> value;
  };
  std::vector<Item> parameters;
  std::optional<std::string> id;
  /// balancebot's extension `"confirm": true`: apply a change the server
  /// advises against (e.g. gains whose closed loop is unstable); absent: false.
  bool confirm = false;
};
struct SubscribeParameterUpdates {
  std::vector<std::string> names;  ///< empty: all
};
struct UnsubscribeParameterUpdates {
  std::vector<std::string> names;  ///< empty: all
};

using ClientOp = std::variant<Subscribe, Unsubscribe, ClientAdvertise, ClientUnadvertise, GetParameters,
                              SetParameters, SubscribeParameterUpdates, UnsubscribeParameterUpdates>;

/// Parses one client text frame. @throws ProtocolError with the reason.
ClientOp parse_client_text(std::string_view text);

}  // namespace bb::live
