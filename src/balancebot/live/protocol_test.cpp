#include "balancebot/live/protocol.hpp"
#include "balancebot/live/token.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>

namespace bb::live {
namespace {

using nlohmann::json;

TEST(LiveProtocol, MessageDataHeaderIsLittleEndianOpcodeSubscriptionTime) {
  // Spec: u8 0x01 | u32 subscription id | u64 timestamp ns, little-endian.
  const std::string f = encode_message_data(0x04030201u, 0x0c0b0a0908070605ull, "{}");
  ASSERT_EQ(f.size(), 13u + 2u);
  const unsigned char expect[13] = {1, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  for (std::size_t i = 0; i < 13; ++i) EXPECT_EQ(static_cast<unsigned char>(f[i]), expect[i]) << i;
  EXPECT_EQ(f.substr(13), "{}");
  const MessageData m = decode_message_data(f);
  EXPECT_EQ(m.subscription_id, 0x04030201u);
  EXPECT_EQ(m.receive_time_ns, 0x0c0b0a0908070605ull);
  EXPECT_EQ(m.payload, "{}");
}

TEST(LiveProtocol, MessageDataRejectsShortOrForeignFrames) {
  EXPECT_THROW(decode_message_data(std::string(12, '\1')), ProtocolError);
  std::string f = encode_message_data(1, 2, "x");
  f[0] = 2;
  EXPECT_THROW(decode_message_data(f), ProtocolError);
}

TEST(LiveProtocol, ClientBinaryRoundTripAndErrors) {
  const std::string f = encode_client_message_data(7, R"({"v":1})");
  ASSERT_EQ(f.size(), 5u + 7u);
  EXPECT_EQ(static_cast<unsigned char>(f[1]), 7);
  const ClientMessageData m = decode_client_binary(f);
  EXPECT_EQ(m.channel_id, 7u);
  EXPECT_EQ(m.payload, R"({"v":1})");
  EXPECT_THROW(decode_client_binary(""), ProtocolError);
  EXPECT_THROW(decode_client_binary(std::string("\x01\x02\x00", 3)), ProtocolError);     // short header
  EXPECT_THROW(decode_client_binary(std::string("\x02\0\0\0\0\0\0\0\0", 9)), ProtocolError);  // service call
  EXPECT_THROW(decode_client_binary(std::string("\x09\0\0\0\0", 5)), ProtocolError);     // unknown opcode
}

TEST(LiveProtocol, ServerJsonMessagesHaveTheSpecFields) {
  const json info = json::parse(server_info_json("bb", {"parameters"}, {"json"}, "42"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "bb");
  EXPECT_EQ(info["capabilities"], json::array({"parameters"}));
  EXPECT_EQ(info["supportedEncodings"], json::array({"json"}));
  EXPECT_EQ(info["sessionId"], "42");

  Channel c;
  c.id = 3;
  c.topic = "/telemetry";
  c.schema_name = "balancebot.Telemetry";
  c.schema = R"({"type":"object"})";
  const json adv = json::parse(advertise_json({c}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  EXPECT_EQ(adv["channels"][0]["id"], 3);
  EXPECT_EQ(adv["channels"][0]["topic"], "/telemetry");
  EXPECT_EQ(adv["channels"][0]["encoding"], "json");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "balancebot.Telemetry");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "jsonschema");

  const json st = json::parse(status_json(2, "bad \"thing\""));
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  EXPECT_EQ(st["message"], "bad \"thing\"");

  const json pv = json::parse(parameter_values_json(
      {{"a", ParameterType::float64, {1.5}}, {"b", ParameterType::boolean, {1}},
       {"c", ParameterType::float64_array, {1, 2}}},
      std::string("req-1")));
  EXPECT_EQ(pv["op"], "parameterValues");
  EXPECT_EQ(pv["id"], "req-1");
  EXPECT_EQ(pv["parameters"][0], json({{"name", "a"}, {"value", 1.5}, {"type", "float64"}}));
  EXPECT_EQ(pv["parameters"][1], json({{"name", "b"}, {"value", true}}));
  EXPECT_EQ(pv["parameters"][2], json({{"name", "c"}, {"value", {1.0, 2.0}}, {"type", "float64_array"}}));
  EXPECT_FALSE(json::parse(parameter_values_json({}, std::nullopt)).contains("id"));
}

TEST(LiveProtocol, ParsesEveryClientOp) {
  const auto sub = std::get<Subscribe>(parse_client_text(
      R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":1,"channelId":5}]})"));
  ASSERT_EQ(sub.subscriptions.size(), 2u);
  EXPECT_EQ(sub.subscriptions[1].id, 1u);
  EXPECT_EQ(sub.subscriptions[1].channel_id, 5u);
  EXPECT_EQ(std::get<Unsubscribe>(parse_client_text(R"({"op":"unsubscribe","subscriptionIds":[0,1]})")).subscription_ids,
            (std::vector<std::uint32_t>{0, 1}));
  const auto adv = std::get<ClientAdvertise>(parse_client_text(
      R"({"op":"advertise","channels":[{"id":2,"topic":"/cmd","encoding":"json","schemaName":"Cmd"}]})"));
  EXPECT_EQ(adv.channels.at(0).topic, "/cmd");
  EXPECT_EQ(std::get<ClientUnadvertise>(parse_client_text(R"({"op":"unadvertise","channelIds":[2]})")).channel_ids,
            (std::vector<std::uint32_t>{2}));
  const auto get = std::get<GetParameters>(parse_client_text(R"({"op":"getParameters","parameterNames":["a"],"id":"x"})"));
  EXPECT_EQ(get.names, (std::vector<std::string>{"a"}));
  EXPECT_EQ(get.id, "x");
  EXPECT_TRUE(std::get<GetParameters>(parse_client_text(R"({"op":"getParameters","parameterNames":[]})")).names.empty());
  const auto set = std::get<SetParameters>(parse_client_text(
      R"({"op":"setParameters","id":"r","parameters":[{"name":"a","value":3},{"name":"b","value":true},)"
      R"({"name":"c","value":[1,2.5],"type":"float64_array"},{"name":"d","value":2,"type":"float64"},{"name":"e"}]})"));
  ASSERT_EQ(set.parameters.size(), 5u);
  EXPECT_EQ(set.parameters[0].value->type, ParameterType::float64);
  EXPECT_EQ(set.parameters[0].value->values, (std::vector<double>{3}));
  EXPECT_EQ(set.parameters[1].value->type, ParameterType::boolean);
  EXPECT_EQ(set.parameters[2].value->values, (std::vector<double>{1, 2.5}));
  EXPECT_EQ(set.parameters[3].value->type, ParameterType::float64);
  EXPECT_FALSE(set.parameters[4].value.has_value());
  EXPECT_FALSE(set.confirm);
  EXPECT_TRUE(std::get<SetParameters>(parse_client_text(
                  R"({"op":"setParameters","confirm":true,"parameters":[{"name":"a","value":-5}]})")).confirm);
  EXPECT_EQ(std::get<SubscribeParameterUpdates>(
                parse_client_text(R"({"op":"subscribeParameterUpdates","parameterNames":["a","b"]})")).names.size(), 2u);
  EXPECT_TRUE(std::get<UnsubscribeParameterUpdates>(
                  parse_client_text(R"({"op":"unsubscribeParameterUpdates","parameterNames":[]})")).names.empty());
}

TEST(LiveProtocol, MalformedClientTextThrowsWithAReason) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"not json", "not valid JSON"},
      {"[1,2]", "must be a JSON object"},
      {R"({"x":1})", "missing field \"op\""},
      {R"({"op":5})", "must be a string"},
      {R"({"op":"launch"})", "unknown op"},
      {R"({"op":"subscribe"})", "missing field \"subscriptions\""},
      {R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})", "must be in [0, 4294967295]"},
      {R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})", "must be an integer"},
      {R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})", "must be in [0, 4294967295]"},
      {R"({"op":"setParameters","parameters":[{"name":"a","value":"text"}]})", "must be a number, a boolean"},
      {R"({"op":"setParameters","parameters":[{"name":"a","value":[1,"x"]}]})", "a[1]: must be a number"},
      {R"({"op":"setParameters","parameters":[{"name":"a","value":1,"type":"byte_array"}]})", "not supported"},
      {R"({"op":"setParameters","parameters":[{"name":"a","value":[1],"type":"float64"}]})", "needs a number"},
      {R"({"op":"setParameters","confirm":"yes","parameters":[{"name":"a","value":1}]})", "confirm: must be true or false"},
      {R"({"op":"callService"})", "not supported"},
      // nlohmann's parser ends its input at a NUL: without the check this was accepted.
      {std::string(R"({"op":"unsubscribe","subscriptionIds":[]})") + std::string(1, '\0') + "junk", "a NUL byte"},
  };
  for (const auto& [text, reason] : cases) {
    try {
      parse_client_text(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ProtocolError& e) {
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << text << " -> " << e.what();
    }
  }
}

TEST(LiveToken, IsThirtyTwoHexDigitsAndDiffersEachTime) {
  std::set<std::string> seen;
  for (int i = 0; i < 50; ++i) {
    const std::string t = make_token();
    ASSERT_EQ(t.size(), 32u);
    for (char c : t) EXPECT_TRUE((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f')) << t;
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 50u);
}

TEST(LiveToken, ConstantTimeEqualIsEquality) {
  EXPECT_TRUE(constant_time_equal("abc", "abc"));
  EXPECT_FALSE(constant_time_equal("abc", "abd"));
  EXPECT_FALSE(constant_time_equal("abc", "ab"));
  EXPECT_FALSE(constant_time_equal("", "a"));
  EXPECT_TRUE(constant_time_equal("", ""));
}

TEST(LiveToken, RequestParts) {
  EXPECT_EQ(query_parameter("/?token=abc&x=1", "token"), "abc");
  EXPECT_EQ(query_parameter("/live.js?x=1&token=zz", "token"), "zz");
  EXPECT_FALSE(query_parameter("/?tokens=abc", "token").has_value());
  EXPECT_FALSE(query_parameter("/", "token").has_value());
  EXPECT_EQ(cookie_value("a=1; bb_live_token=ff; c=3", "bb_live_token"), "ff");
  EXPECT_FALSE(cookie_value("a=1", "bb_live_token").has_value());
  EXPECT_EQ(target_path("/live.js?token=1"), "/live.js");
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.8.9.10"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("192.168.7.2"));
  EXPECT_FALSE(is_loopback_address("localhost"));
}

TEST(LiveToken, ListenAddress) {
  const auto a = parse_listen_address("0.0.0.0:8765");
  EXPECT_EQ(a.address, "0.0.0.0");
  EXPECT_EQ(a.port, 8765);
  const auto b = parse_listen_address("[::1]:0");
  EXPECT_EQ(b.address, "::1");
  EXPECT_EQ(b.port, 0);
  EXPECT_THROW(parse_listen_address("8765"), std::invalid_argument);
  EXPECT_THROW(parse_listen_address("1.2.3.4:70000"), std::invalid_argument);
  EXPECT_THROW(parse_listen_address("1.2.3.4:x"), std::invalid_argument);
  EXPECT_THROW(parse_listen_address("robot.local:80"), std::invalid_argument);
}

}  // namespace
}  // namespace bb::live
