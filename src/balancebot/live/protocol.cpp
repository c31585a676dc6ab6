#include "balancebot/live/protocol.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

namespace bb::live {

using nlohmann::json;

namespace {

void put_le(unsigned char* out, std::uint64_t v, int bytes) noexcept {
  for (int i = 0; i < bytes; ++i) out[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xffu);
}

std::uint64_t get_le(std::string_view s, std::size_t at, int bytes) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[at + static_cast<std::size_t>(i)])) << (8 * i);
  return v;
}

const json& field(const json& obj, const char* key, std::string_view op) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw ProtocolError(std::string(op) + ": missing field \"" + key + "\"");
  return *it;
}

std::uint32_t as_u32(const json& v, std::string_view what) {
  if (!v.is_number_integer() && !v.is_number_unsigned())
    throw ProtocolError(std::string(what) + ": must be an integer");
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > std::numeric_limits<std::uint32_t>::max())
      throw ProtocolError(std::string(what) + ": must be in [0, 4294967295]");
    return static_cast<std::uint32_t>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < 0 || i > std::int64_t{std::numeric_limits<std::uint32_t>::max()})
    throw ProtocolError(std::string(what) + ": must be in [0, 4294967295]");
  return static_cast<std::uint32_t>(i);
}

std::string as_string(const json& v, std::string_view what) {
  if (!v.is_string()) throw ProtocolError(std::string(what) + ": must be a string");
  return v.get<std::string>();
}

const json& as_array(const json& v, std::string_view what) {
  if (!v.is_array()) throw ProtocolError(std::string(what) + ": must be an array");
  return v;
}

std::vector<std::string> string_list(const json& obj, const char* key, std::string_view op, bool required) {
  std::vector<std::string> out;
  const auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) throw ProtocolError(std::string(op) + ": missing field \"" + key + "\"");
    return out;
  }
  const std::string what = std::string(op) + "." + key;
  for (const auto& s : as_array(*it, what)) out.push_back(as_string(s, what + "[]"));
  return out;
}

/// The array at obj[key], every element a u32 ("OP.KEY" and "OP.KEY[]" in the errors).
std::vector<std::uint32_t> u32_list(const json& obj, const char* key, std::string_view op) {
  std::vector<std::uint32_t> out;
  const std::string what = std::string(op) + "." + key;
  for (const auto& e : as_array(field(obj, key, op), what)) out.push_back(as_u32(e, what + "[]"));
  return out;
}

std::optional<std::string> optional_id(const json& obj, std::string_view op) {
  const auto it = obj.find("id");
  if (it == obj.end() || it->is_null()) return std::nullopt;
  return as_string(*it, std::string(op) + ".id");
}

double finite_number(const json& v, const std::string& what) {
  if (!v.is_number()) throw ProtocolError(what + ": must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw ProtocolError(what + ": must be finite");
  return d;
}

ParameterValue parse_value(const std::string& name, const json& value, const json* type) {
  ParameterValue p;
  p.name = name;
  const std::string what = "setParameters: " + name;
  std::string type_name;
  if (type != nullptr && !type->is_null()) type_name = as_string(*type, what + ".type");
  if (!type_name.empty() && type_name != "float64" && type_name != "float64_array")
    throw ProtocolError(what + ": type \"" + type_name + "\" is not supported (float64, float64_array)");
  if (value.is_boolean()) {
    if (!type_name.empty()) throw ProtocolError(what + ": a boolean value cannot have type " + type_name);
    p.type = ParameterType::boolean;
    p.values.push_back(value.get<bool>() ? 1.0 : 0.0);
  } else if (value.is_number()) {
    if (type_name == "float64_array") throw ProtocolError(what + ": type float64_array needs an array value");
    p.type = ParameterType::float64;
    p.values.push_back(finite_number(value, what));
  } else if (value.is_array()) {
    if (type_name == "float64") throw ProtocolError(what + ": type float64 needs a number value");
    p.type = ParameterType::float64_array;
    std::size_t i = 0;
    for (const auto& e : value) p.values.push_back(finite_number(e, what + "[" + std::to_string(i++) + "]"));
  } else {
    throw ProtocolError(what + ": value must be a number, a boolean or an array of numbers");
  }
  return p;
}

}  // namespace

void write_message_data_header(unsigned char* out, std::uint32_t subscription_id,
                               std::uint64_t receive_time_ns) noexcept {
  out[0] = kOpMessageData;
  put_le(out + 1, subscription_id, 4);
  put_le(out + 5, receive_time_ns, 8);
}

std::string encode_message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                                std::string_view payload) {
  std::string out(kMessageDataHeaderBytes + payload.size(), '\0');
  unsigned char header[kMessageDataHeaderBytes];
  write_message_data_header(header, subscription_id, receive_time_ns);
  for (std::size_t i = 0; i < kMessageDataHeaderBytes; ++i) out[i] = static_cast<char>(header[i]);
  out.replace(kMessageDataHeaderBytes, payload.size(), payload);
  return out;
}

MessageData decode_message_data(std::string_view frame) {
  if (frame.size() < kMessageDataHeaderBytes)
    throw ProtocolError("message data: " + std::to_string(frame.size()) + " bytes, the header alone is 13");
  if (static_cast<unsigned char>(frame[0]) != kOpMessageData)
    throw ProtocolError("message data: opcode " + std::to_string(static_cast<unsigned char>(frame[0])) + ", expected 1");
  MessageData m;
  m.subscription_id = static_cast<std::uint32_t>(get_le(frame, 1, 4));
  m.receive_time_ns = get_le(frame, 5, 8);
  m.payload = frame.substr(kMessageDataHeaderBytes);
  return m;
}

ClientMessageData decode_client_binary(std::string_view frame) {
  if (frame.empty()) throw ProtocolError("binary message: empty");
  const auto op = static_cast<unsigned char>(frame[0]);
  if (op == kOpServiceCallRequest) throw ProtocolError("binary message: services are not supported");
  if (op != kOpMessageData) throw ProtocolError("binary message: unknown opcode " + std::to_string(op));
  if (frame.size() < kClientMessageHeaderBytes)
    throw ProtocolError("client message data: " + std::to_string(frame.size()) + " bytes, the header alone is 5");
  ClientMessageData m;
  m.channel_id = static_cast<std::uint32_t>(get_le(frame, 1, 4));
  m.payload = frame.substr(kClientMessageHeaderBytes);
  return m;
}

std::string encode_client_message_data(std::uint32_t channel_id, std::string_view payload) {
  std::string out(kClientMessageHeaderBytes, '\0');
  unsigned char header[kClientMessageHeaderBytes];
  header[0] = kOpMessageData;
  put_le(header + 1, channel_id, 4);
  for (std::size_t i = 0; i < kClientMessageHeaderBytes; ++i) out[i] = static_cast<char>(header[i]);
  out.append(payload);
  return out;
}

std::string server_info_json(std::string_view name, const std::vector<std::string>& capabilities,
                             const std::vector<std::string>& supported_encodings,
                             std::string_view session_id) {
  json j = {{"op", "serverInfo"},
            {"name", std::string(name)},
            {"capabilities", capabilities},
            {"sessionId", std::string(session_id)},
            {"metadata", json::object()}};
  if (!supported_encodings.empty()) j["supportedEncodings"] = supported_encodings;
  return j.dump();
}

std::string advertise_json(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels)
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string status_json(int level, std::string_view message) {
  return json{{"op", "status"}, {"level", level}, {"message", std::string(message)}}.dump();
}

std::string parameter_values_json(const std::vector<ParameterValue>& parameters,
                                  const std::optional<std::string>& id) {
  json list = json::array();
  for (const auto& p : parameters) {
    json e = {{"name", p.name}};
    switch (p.type) {
      case ParameterType::float64:
        e["value"] = p.values.empty() ? 0.0 : p.values[0];
        e["type"] = "float64";
        break;
      case ParameterType::boolean:
        e["value"] = !p.values.empty() && p.values[0] != 0.0;
        break;
      case ParameterType::float64_array:
        e["value"] = p.values;
        e["type"] = "float64_array";
        break;
    }
    list.push_back(std::move(e));
  }
  json j = {{"op", "parameterValues"}, {"parameters", list}};
  if (id) j["id"] = *id;
  return j.dump();
}

ClientOp parse_client_text(std::string_view text) {
  // nlohmann's parser ends its input at a NUL: "{...}\0junk" would pass.
  if (text.find('\0') != std::string_view::npos) throw ProtocolError("text message is not valid JSON (a NUL byte)");
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw ProtocolError("text message is not valid JSON");
  if (!j.is_object()) throw ProtocolError("text message must be a JSON object");
  const std::string op = as_string(field(j, "op", "message"), "message.op");

  if (op == "subscribe") {
    Subscribe s;
    for (const auto& e : as_array(field(j, "subscriptions", op), "subscribe.subscriptions")) {
      if (!e.is_object()) throw ProtocolError("subscribe.subscriptions[]: must be an object");
      s.subscriptions.push_back({as_u32(field(e, "id", op), "subscribe.subscriptions[].id"),
                                 as_u32(field(e, "channelId", op), "subscribe.subscriptions[].channelId")});
    }
    return s;
  }
  if (op == "unsubscribe") {
    Unsubscribe u;
    u.subscription_ids = u32_list(j, "subscriptionIds", op);
    return u;
  }
  if (op == "advertise") {
    ClientAdvertise a;
    for (const auto& e : as_array(field(j, "channels", op), "advertise.channels")) {
      if (!e.is_object()) throw ProtocolError("advertise.channels[]: must be an object");
      ClientChannel c;
      c.id = as_u32(field(e, "id", op), "advertise.channels[].id");
      c.topic = as_string(field(e, "topic", op), "advertise.channels[].topic");
      c.encoding = as_string(field(e, "encoding", op), "advertise.channels[].encoding");
      c.schema_name = as_string(field(e, "schemaName", op), "advertise.channels[].schemaName");
      a.channels.push_back(std::move(c));
    }
    return a;
  }
  if (op == "unadvertise") {
    ClientUnadvertise u;
    u.channel_ids = u32_list(j, "channelIds", op);
    return u;
  }
  if (op == "getParameters") return GetParameters{string_list(j, "parameterNames", op, false), optional_id(j, op)};
  if (op == "setParameters") {
    SetParameters s;
    s.id = optional_id(j, op);
    if (const auto c = j.find("confirm"); c != j.end() && !c->is_null()) {
      if (!c->is_boolean()) throw ProtocolError("setParameters.confirm: must be true or false");
      s.confirm = c->get<bool>();
    }
    for (const auto& e : as_array(field(j, "parameters", op), "setParameters.parameters")) {
      if (!e.is_object()) throw ProtocolError("setParameters.parameters[]: must be an object");
      SetParameters::Item item;
      item.name = as_string(field(e, "name", op), "setParameters.parameters[].name");
      const auto v = e.find("value");
      const auto t = e.find("type");
      if (v != e.end() && !v->is_null()) item.value = parse_value(item.name, *v, t == e.end() ? nullptr : &*t);
      s.parameters.push_back(std::move(item));
    }
    return s;
  }
  if (op == "subscribeParameterUpdates")
    return SubscribeParameterUpdates{string_list(j, "parameterNames", op, true)};
  if (op == "unsubscribeParameterUpdates")
    return UnsubscribeParameterUpdates{string_list(j, "parameterNames", op, true)};
  if (op == "callService" || op == "subscribeConnectionGraph" || op == "unsubscribeConnectionGraph" ||
      op == "fetchAsset")
    throw ProtocolError("op \"" + op + "\" is not supported by this server (see serverInfo.capabilities)");
  throw ProtocolError("unknown op \"" + op + "\"");
}

}  // namespace bb::live
