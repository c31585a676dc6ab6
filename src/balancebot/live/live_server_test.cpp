#include "balancebot/live/live_server.hpp"

#include "balancebot/io/embedded_files.hpp"
#include "balancebot/live/live_embedded_files.hpp"
#include "balancebot/live/ws_test_client.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <thread>

namespace bb::live {
namespace {

using nlohmann::json;
using test::WsClient;

const char* kSchema = R"({"type":"object","properties":{"t":{"type":"number"},"v":{"type":"number"}}})";

std::unique_ptr<LiveServer> make_server(LiveOptions opt = {}) {
  opt.client_topics = {{"/cmd/drive", true}, {"/ui/note", false}};
  if (opt.token.empty()) opt.token = "00112233445566778899aabbccddeeff";
  std::vector<ParameterSpec> params = {
      {"gain", ParameterType::float64, {1.0}, 0.0, 10.0, 0},
      {"enabled", ParameterType::boolean, {0.0}, 0.0, 1.0, 0},
      {"q", ParameterType::float64_array, {1, 2, 3}, 0.0, 100.0, 3},
  };
  auto validator = [](const ParameterValue& v) -> std::string {
    if (v.name == "gain" && v.values[0] == 7.0) return "7 is unlucky";
    return {};
  };
  // The caller's caution: a gain above 8 is possible but to be confirmed.
  auto caution = [](const std::vector<ParameterValue>& proposed) -> std::string {
    for (const auto& v : proposed)
      if (v.name == "gain" && v.values[0] > 8.0) return "gain = " + std::to_string(v.values[0]).substr(0, 3) + ": too hot";
    return {};
  };
  auto s = std::make_unique<LiveServer>(opt, std::vector<ChannelSpec>{{"/a", "A", kSchema}, {"/b", "B", kSchema}},
                                        params, validator, caution);
  s->start();
  return s;
}

std::string tok(const LiveServer& s) { return "/?token=" + s.token(); }

json next_json(WsClient& c, const std::string& op) {
  const auto t = c.recv_text_containing("\"op\":\"" + op + "\"");
  if (!t) return json();
  return json::parse(*t);
}

/// The next error status (level 2), skipping the rest (such as the level-1
/// notice a connection without the token gets).
json next_error(WsClient& c) {
  const auto t = c.recv_text_containing("\"level\":2");
  if (!t) return json();
  return json::parse(*t);
}

/// The body of a refused upgrade (what follows the headers, up to the close).
std::string refusal_body(WsClient& c) {
  std::string b = c.tcp().pending();
  for (std::string more; !(more = c.tcp().recv_some(4096, 1000)).empty();) b += more;
  return b;
}

/// Waits (bounded) until `pred` holds.
template <class P>
bool eventually(P pred, int ms = 3000) {
  for (int i = 0; i < ms / 5; ++i) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

TEST(LiveServer, ListensOnLoopbackByDefaultAndServesThePage) {
  auto s = make_server();
  EXPECT_FALSE(s->exposed());
  EXPECT_NE(s->port(), 0);
  EXPECT_EQ(s->url(), "http://127.0.0.1:" + std::to_string(s->port()) + "/?token=" + s->token());
  const std::string page = test::http_get(s->port(), "/");
  EXPECT_EQ(test::http_status(page), 200);
  EXPECT_NE(page.find(std::string(live_embedded_file("index.html")).substr(0, 200)), std::string::npos);
  EXPECT_NE(page.find("Content-Security-Policy"), std::string::npos);
  // uPlot: the same bytes as the report's embedded copy.
  const std::string uplot = test::http_get(s->port(), "/uPlot.iife.min.js");
  ASSERT_EQ(test::http_status(uplot), 200);
  const auto body = uplot.substr(uplot.find("\r\n\r\n") + 4);
  EXPECT_EQ(body, std::string(embedded_file("node_modules/uplot/dist/uPlot.iife.min.js")));
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/nope")), 404);
  // DNS rebinding: a foreign Host name is refused on a loopback server.
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/", "", "evil.example:80")), 403);
}

TEST(LiveServer, ExposedServerNeedsTheTokenOnEveryRequest) {
  LiveOptions o;
  o.address = "0.0.0.0";  // reached below only through 127.0.0.1
  auto s = make_server(o);
  EXPECT_TRUE(s->exposed());
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/")), 401);
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/?token=00112233445566778899aabbccddeefe")), 401);
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/live.js")), 401);
  const std::string ok = test::http_get(s->port(), tok(*s));
  EXPECT_EQ(test::http_status(ok), 200);
  EXPECT_NE(ok.find("Set-Cookie: bb_live_token=" + s->token()), std::string::npos);
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/live.js", "Cookie: bb_live_token=" + s->token() + "\r\n")), 200);
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/live.js", "Authorization: Bearer " + s->token() + "\r\n")), 200);
  WsClient bad(s->port(), "/");
  EXPECT_EQ(bad.status(), 401);
  WsClient good(s->port(), tok(*s));
  EXPECT_EQ(good.status(), 101);
  EXPECT_EQ(s->stats().http_refused, 4u);  // /, wrong token, /live.js, the upgrade
}

TEST(LiveServer, HandshakeNeedsTheSubprotocolAndSendsInfoAndChannels) {
  auto s = make_server();
  WsClient none(s->port(), "/", "");
  EXPECT_EQ(none.status(), 400);
  WsClient c(s->port(), "/");
  ASSERT_EQ(c.status(), 101);
  EXPECT_NE(c.response().find("Sec-WebSocket-Protocol: foxglove.websocket.v1"), std::string::npos);
  const json info = next_json(c, "serverInfo");
  ASSERT_FALSE(info.is_null());
  EXPECT_NE(std::find(info["capabilities"].begin(), info["capabilities"].end(), "parameters"), info["capabilities"].end());
  EXPECT_NE(std::find(info["capabilities"].begin(), info["capabilities"].end(), "clientPublish"),
            info["capabilities"].end());
  const json adv = next_json(c, "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][0]["topic"], "/a");
  EXPECT_EQ(adv["channels"][1]["id"], 2);
}

TEST(LiveServer, SubscribedClientReceivesWhatTheLoopPublished) {
  auto s = make_server();
  WsClient c(s->port(), "/");
  ASSERT_EQ(c.status(), 101);
  next_json(c, "advertise");
  EXPECT_FALSE(s->has_subscribers(2));
  c.send_text(R"({"op":"subscribe","subscriptions":[{"id":42,"channelId":2}]})");
  ASSERT_TRUE(eventually([&] { return s->has_subscribers(2); }));
  EXPECT_FALSE(s->has_subscribers(1));
  EXPECT_TRUE(s->publish(1, 5, R"({"t":0,"v":-1})"));  // nobody subscribed to /a: not sent
  for (int i = 0; i < 10; ++i) {
    const std::string p = R"({"t":)" + std::to_string(i) + R"(,"v":)" + std::to_string(i * i) + "}";
    ASSERT_TRUE(s->publish(2, 1000u + static_cast<unsigned>(i), p));
  }
  for (int i = 0; i < 10; ++i) {
    auto f = c.recv();
    while (f && f->opcode == 1) f = c.recv();  // skip status text
    ASSERT_TRUE(f.has_value());
    ASSERT_EQ(f->opcode, 2);
    const MessageData m = decode_message_data(f->data);
    EXPECT_EQ(m.subscription_id, 42u);
    EXPECT_EQ(m.receive_time_ns, 1000u + static_cast<unsigned>(i));
    EXPECT_EQ(m.payload, R"({"t":)" + std::to_string(i) + R"(,"v":)" + std::to_string(i * i) + "}");
  }
  c.send_text(R"({"op":"unsubscribe","subscriptionIds":[42]})");
  ASSERT_TRUE(eventually([&] { return !s->has_subscribers(2); }));
  EXPECT_EQ(s->stats().published, 11u);
}

TEST(LiveServer, PublishRefusesUnknownChannelsAndOversizedPayloads) {
  LiveOptions o;
  o.slot_payload_bytes = 16;
  auto s = make_server(o);
  EXPECT_FALSE(s->publish(0, 0, "{}"));
  EXPECT_FALSE(s->publish(3, 0, "{}"));
  EXPECT_FALSE(s->publish(1, 0, std::string(17, 'x')));
  EXPECT_TRUE(s->publish(1, 0, std::string(16, 'x')));
  EXPECT_FALSE(s->publish_with(1, 0, [](char*, std::size_t cap) { return cap + 1; }));
  EXPECT_EQ(s->stats().dropped_too_large, 2u);
}

TEST(LiveServer, ParameterSetNeedsTheTokenEvenOnLoopback) {
  auto s = make_server();
  WsClient c(s->port(), "/");  // loopback, no token: read-only
  next_json(c, "advertise");
  c.send_text(R"({"op":"getParameters","parameterNames":[],"id":"g"})");
  const json all = next_json(c, "parameterValues");
  ASSERT_EQ(all["parameters"].size(), 3u);
  EXPECT_EQ(all["id"], "g");
  c.send_text(R"({"op":"setParameters","parameters":[{"name":"gain","value":2}],"id":"s"})");
  const json err = next_error(c);
  EXPECT_EQ(err["level"], 2);
  EXPECT_NE(err["message"].get<std::string>().find("token"), std::string::npos);
  const json unchanged = next_json(c, "parameterValues");
  EXPECT_EQ(unchanged["parameters"][0]["value"], 1.0);
  ParameterChange pc;
  EXPECT_FALSE(s->poll_parameter_change(pc));
  EXPECT_EQ(s->parameter("gain").values[0], 1.0);
}

TEST(LiveServer, ParameterSetIsCheckedAppliedWholeAndReachesTheLoop) {
  auto s = make_server();
  WsClient c(s->port(), tok(*s));
  WsClient watcher(s->port(), "/");
  next_json(c, "advertise");
  next_json(watcher, "advertise");
  watcher.send_text(R"({"op":"subscribeParameterUpdates","parameterNames":["gain"]})");
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  const std::vector<std::pair<std::string, std::string>> refused = {
      {R"([{"name":"gain","value":11}])", "gain: must be in [0, 10], got 11"},
      {R"([{"name":"nope","value":1}])", "unknown parameter \"nope\""},
      {R"([{"name":"gain","value":true}])", "expected a float64 value, got boolean"},
      {R"([{"name":"q","value":[1,2]}])", "expected 3 values, got 2"},
      {R"([{"name":"q","value":[1,200,3]}])", "q[1]: must be in [0, 100], got 200"},
      {R"([{"name":"gain","value":7}])", "gain: 7 is unlucky"},
      {R"([{"name":"gain"}])", "a value is required"},
      {R"([{"name":"gain","value":2},{"name":"enabled","value":3}])", "expected a boolean value"},
  };
  for (const auto& [params, reason] : refused) {
    c.send_text(R"({"op":"setParameters","id":"r","parameters":)" + params + "}");
    const json st = next_error(c);
    ASSERT_FALSE(st.is_null()) << params;
    EXPECT_EQ(st["level"], 2);
    EXPECT_NE(st["message"].get<std::string>().find(reason), std::string::npos) << st["message"];
    const json pv = next_json(c, "parameterValues");
    EXPECT_EQ(pv["id"], "r");
  }
  ParameterChange pc;
  EXPECT_FALSE(s->poll_parameter_change(pc));  // nothing reached the loop
  EXPECT_EQ(s->parameter("gain").values[0], 1.0);

  c.send_text(R"({"op":"setParameters","id":"ok","parameters":[{"name":"gain","value":2.5},{"name":"q","value":[4,5,6]}]})");
  const json pv = next_json(c, "parameterValues");
  EXPECT_EQ(pv["id"], "ok");
  EXPECT_EQ(pv["parameters"][0]["value"], 2.5);
  ASSERT_TRUE(eventually([&] { return s->poll_parameter_change(pc); }));
  EXPECT_STREQ(pc.name, "gain");
  EXPECT_EQ(pc.count, 1u);
  EXPECT_EQ(pc.values[0], 2.5);
  ASSERT_TRUE(s->poll_parameter_change(pc));
  EXPECT_STREQ(pc.name, "q");
  EXPECT_EQ(pc.count, 3u);
  EXPECT_EQ(pc.values[2], 6.0);
  EXPECT_EQ(s->parameter("gain").values[0], 2.5);
  // The subscribed watcher hears about gain (not q, which it did not ask for).
  const json update = next_json(watcher, "parameterValues");
  ASSERT_EQ(update["parameters"].size(), 1u);
  EXPECT_EQ(update["parameters"][0]["name"], "gain");
  EXPECT_EQ(update["parameters"][0]["value"], 2.5);
}

TEST(LiveServer, BadFramesGetAnErrorStatusAndTheConnectionLives) {
  LiveOptions o;
  o.max_message_bytes = 1024;
  auto s = make_server(o);
  WsClient c(s->port(), tok(*s));
  next_json(c, "advertise");
  const std::vector<std::pair<int, std::string>> bad = {
      {1, "{not json"}, {1, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})"},
      {1, R"({"op":"teleport"})"}, {2, std::string("\x07", 1)}, {2, std::string("\x01\x05\x00\x00\x00{}", 7)},
      {1, std::string(2000, ' ')},  // oversized (limit 1024)
  };
  for (const auto& [op, data] : bad) {
    c.send(op, data);
    const json st = next_error(c);
    ASSERT_FALSE(st.is_null()) << data.substr(0, 40);
    EXPECT_EQ(st["level"], 2) << st;
  }
  // Still alive and serving.
  c.send_text(R"({"op":"getParameters","parameterNames":["gain"],"id":"alive"})");
  EXPECT_EQ(next_json(c, "parameterValues")["id"], "alive");
  EXPECT_GE(s->stats().protocol_errors, 6u);
  // Beyond 4x the limit the server closes the connection (1009) instead of buffering.
  c.send_text(std::string(5000, ' '));
  std::optional<test::WsFrame> f;
  do f = c.recv(); while (f && f->opcode != 8);
  ASSERT_TRUE(f.has_value());
  ASSERT_GE(f->data.size(), 2u);
  EXPECT_EQ((static_cast<unsigned char>(f->data[0]) << 8) | static_cast<unsigned char>(f->data[1]), 1009);
}

TEST(LiveServer, ClientPublishOnCommandTopicsNeedsTheToken) {
  auto s = make_server();
  WsClient anon(s->port(), "/");
  WsClient owner(s->port(), tok(*s));
  next_json(anon, "advertise");
  next_json(owner, "advertise");
  const std::string adv =
      R"({"op":"advertise","channels":[{"id":1,"topic":"/cmd/drive","encoding":"json","schemaName":"Drive"},)"
      R"({"id":2,"topic":"/ui/note","encoding":"json","schemaName":"Note"}]})";
  anon.send_text(adv);
  owner.send_text(adv);
  anon.send_text(R"({"op":"advertise","channels":[{"id":3,"topic":"/secret","encoding":"json","schemaName":"X"}]})");
  EXPECT_NE(next_error(anon)["message"].get<std::string>().find("not a client topic"), std::string::npos);
  anon.send_binary(encode_client_message_data(1, R"({"v":1})"));
  EXPECT_NE(next_error(anon)["message"].get<std::string>().find("command topic"), std::string::npos);
  anon.send_binary(encode_client_message_data(2, R"({"note":"hi"})"));
  owner.send_binary(encode_client_message_data(1, R"({"v":0.2,"w":0})"));
  ClientMessage m;
  std::vector<std::string> got;
  ASSERT_TRUE(eventually([&] {
    while (s->poll_client_message(m)) got.push_back(s->stats().client_messages ? std::string(m.payload, m.size) : "");
    return got.size() >= 2;
  }));
  EXPECT_EQ(got.size(), 2u);
  EXPECT_NE(std::find(got.begin(), got.end(), R"({"note":"hi"})"), got.end());
  EXPECT_NE(std::find(got.begin(), got.end(), R"({"v":0.2,"w":0})"), got.end());
  owner.send_binary(encode_client_message_data(1, "not json"));
  EXPECT_NE(next_error(owner)["message"].get<std::string>().find("not valid JSON"), std::string::npos);
}

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BB_LIVE_TEST_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define BB_LIVE_TEST_SANITIZED 1
#endif
#ifdef BB_LIVE_TEST_SANITIZED
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

TEST(LiveServer, StalledClientLosesFramesAndNeverDelaysTheProducer) {
  LiveOptions o;
  o.client_queue_frames = 64;
  o.client_queue_bytes = 256 * 1024;
  o.slot_payload_bytes = 4096;
  o.publish_slots = 1024;
  o.idle_timeout_s = 600;  // the test's clients answer no pings: keep them however slow the run
  auto s = make_server(o);
  WsClient stalled(s->port(), "/", "foxglove.websocket.v1", /*rcvbuf=*/4096);  // subscribes, then never reads
  WsClient healthy(s->port(), "/");
  next_json(stalled, "advertise");
  next_json(healthy, "advertise");
  stalled.send_text(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
  healthy.send_text(R"({"op":"subscribe","subscriptions":[{"id":9,"channelId":1}]})");
  ASSERT_TRUE(eventually([&] { return s->has_subscribers(1); }));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  // The healthy client reads on its own thread, as a browser would.
  std::atomic<int> received{0};
  std::atomic<bool> done{false};
  std::thread reader([&] {
    while (!done) {
      auto f = healthy.recv(200);
      if (f && f->opcode == 2) ++received;
    }
  });
  // Joined on every way out: a failed ASSERT below must report, not end the
  // binary with std::terminate (a joinable std::thread destroyed).
  struct Join {
    std::atomic<bool>& done;
    std::thread& t;
    ~Join() {
      done = true;
      if (t.joinable()) t.join();
    }
  } join{done, reader};
  const std::string payload(3000, 'x');
  const int n = 4000;  // 12 MB: far more than the stalled client's socket buffers hold
  double worst_us = 0, total_us = 0;
  int accepted = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    accepted += s->publish(1, static_cast<std::uint64_t>(i), payload) ? 1 : 0;
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    worst_us = std::max(worst_us, us);
    total_us += us;
    // 12 MB/s; a quarter of it under the sanitizers, whose reader thread
    // (frame decoding, ~3x slower) would otherwise be a slow client itself.
    std::this_thread::sleep_for(std::chrono::microseconds(kSanitized ? 1000 : 250));
  }
  // Every accepted frame reaches the fast client; on a loaded machine (or
  // under the sanitizers) its reader may take a while to drain them: the wait
  // ends as soon as it has, so a long bound costs nothing when it passes.
  ASSERT_TRUE(eventually([&] { return received.load() >= accepted; }, 30000))
      << "received " << received.load() << " of " << accepted << "; dropped for slow clients " << s->stats().frames_dropped_slow_client;
  done = true;
  reader.join();
  const LiveStats st = s->stats();
  EXPECT_EQ(accepted, n);                      // the ring never filled: the stall did not reach the loop
  EXPECT_EQ(received.load(), n);               // the healthy client lost nothing
  EXPECT_GT(st.frames_dropped_slow_client, 0u);  // the stalled one lost frames, counted
  // publish stayed a bounded copy: the mean, since a loaded machine may
  // preempt any single call (the worst is printed, not asserted).
  EXPECT_LT(total_us / n, 20.0);
  std::printf("stalled client: %llu frames dropped; publish mean %.2f us, worst %.1f us\n",
              static_cast<unsigned long long>(st.frames_dropped_slow_client), total_us / n, worst_us);
}

TEST(LiveServer, APageFromAnotherOriginIsRefusedOnLoopback) {
  auto s = make_server();
  const std::string port = std::to_string(s->port());
  const std::string own = "Origin: http://127.0.0.1:" + port + "\r\n";
  // Any web page the browser shows may try the port: its requests carry its
  // own Origin, which is not the server's.
  for (const std::string& origin : std::vector<std::string>{"http://evil.example", "http://127.0.0.1:1", "http://localhost:" + port, "null"})
    EXPECT_EQ(test::http_status(test::http_get(s->port(), "/", "Origin: " + origin + "\r\n")), 403) << origin;
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/", own)), 200);
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/", "Origin: http://LOCALHOST:" + port + "\r\n", "localhost:" + port)), 200);
  EXPECT_EQ(test::http_status(test::http_get(s->port(), "/")), 200);  // no Origin: curl, the tests
  // The WebSocket, which no same-origin rule protects, is where it matters.
  WsClient evil(s->port(), "/", "foxglove.websocket.v1", 0, "Origin: http://evil.example\r\n");
  EXPECT_EQ(evil.status(), 403);
  EXPECT_NE(refusal_body(evil).find("Origin not allowed"), std::string::npos);
  // The cookie a browser adds by itself does not make a foreign page the operator's.
  WsClient cookie(s->port(), "/", "foxglove.websocket.v1", 0,
                  "Origin: http://127.0.0.1:8000\r\nCookie: bb_live_token=" + s->token() + "\r\n");
  EXPECT_EQ(cookie.status(), 403);
  WsClient page(s->port(), "/", "foxglove.websocket.v1", 0, own);
  EXPECT_EQ(page.status(), 101);
  WsClient plain(s->port(), "/");
  EXPECT_EQ(plain.status(), 101);
  // A page elsewhere given the run's URL (Foxglove's web app) holds the token itself.
  WsClient given(s->port(), tok(*s), "foxglove.websocket.v1", 0, "Origin: https://app.foxglove.dev\r\n");
  EXPECT_EQ(given.status(), 101);
  // Exposed, the same rule.
  LiveOptions o;
  o.address = "0.0.0.0";
  auto x = make_server(o);
  WsClient xcookie(x->port(), "/", "foxglove.websocket.v1", 0,
                   "Origin: http://127.0.0.1:8000\r\nCookie: bb_live_token=" + x->token() + "\r\n");
  EXPECT_EQ(xcookie.status(), 403);
}

TEST(LiveServer, TokenLessClientsCannotLockTheOperatorOut) {
  auto s = make_server();  // max_clients 8, token_clients 8
  std::vector<std::unique_ptr<WsClient>> anon;
  for (int i = 0; i < 8; ++i) {
    anon.push_back(std::make_unique<WsClient>(s->port(), "/"));
    ASSERT_EQ(anon.back()->status(), 101) << i;
  }
  WsClient ninth(s->port(), "/");
  EXPECT_EQ(ninth.status(), 503);
  EXPECT_NE(refusal_body(ninth).find("without the run's token"), std::string::npos);
  // The operator's own page: its files and its WebSocket.
  EXPECT_EQ(test::http_status(test::http_get(s->port(), tok(*s))), 200);
  WsClient op(s->port(), tok(*s));
  ASSERT_EQ(op.status(), 101);
  next_json(op, "advertise");
  op.send_text(R"({"op":"setParameters","id":"s","parameters":[{"name":"gain","value":2}]})");
  EXPECT_EQ(next_json(op, "parameterValues")["parameters"][0]["value"], 2.0);
  // Token holders fill their own slots; when all are taken the oldest gives way.
  std::vector<std::unique_ptr<WsClient>> more;
  for (int i = 0; i < 7; ++i) {
    more.push_back(std::make_unique<WsClient>(s->port(), tok(*s)));
    ASSERT_EQ(more.back()->status(), 101) << i;
  }
  WsClient newest(s->port(), tok(*s));
  EXPECT_EQ(newest.status(), 101);
  EXPECT_TRUE(op.tcp().closed_within(3000));  // the oldest token holder
  EXPECT_EQ(s->stats().connections_evicted, 1u);
}

TEST(LiveServer, IdleAndHalfOpenConnectionsAreClosedAfterTheTimeout) {
  LiveOptions o;
  o.idle_timeout_s = 0.5;
  auto s = make_server(o);
  test::TcpClient silent(s->port());  // connects, never sends
  test::TcpClient slow(s->port());    // a request that never ends
  slow.send_all("GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s->port()) + "\r\n");
  WsClient half_open(s->port(), "/");  // upgraded, then answers nothing (not even pings)
  WsClient alive(s->port(), "/");      // answers pings, as a browser does
  ASSERT_EQ(half_open.status(), 101);
  ASSERT_EQ(alive.status(), 101);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(alive.answer_pings_for(2000));
  EXPECT_TRUE(silent.closed_within(1000));
  EXPECT_TRUE(slow.closed_within(1000));
  EXPECT_TRUE(half_open.tcp().closed_within(1000));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(waited, 4.0);
  // The live one is still served.
  alive.send_text(R"({"op":"getParameters","parameterNames":["gain"],"id":"alive"})");
  EXPECT_EQ(next_json(alive, "parameterValues")["id"], "alive");
  EXPECT_GE(s->stats().connections_timed_out, 3u);
  LiveOptions bad;
  bad.idle_timeout_s = 0.0;
  EXPECT_THROW(LiveServer(bad, {}), std::invalid_argument);
}

TEST(LiveServer, ConnectionsAreBoundedAndTheOperatorStillConnects) {
  LiveOptions o;
  o.max_connections = 24;
  auto s = make_server(o);
  std::vector<std::unique_ptr<test::TcpClient>> idle;
  for (int i = 0; i < 100; ++i) idle.push_back(std::make_unique<test::TcpClient>(s->port()));
  ASSERT_TRUE(eventually([&] { return s->stats().connections_evicted >= 76; }));
  EXPECT_LE(s->stats().connections_open, 24u);
  int closed = 0;
  for (auto& c : idle) closed += c->closed_within(20) ? 1 : 0;
  EXPECT_GE(closed, 76);
  // The operator's page and WebSocket get through the flood.
  EXPECT_EQ(test::http_status(test::http_get(s->port(), tok(*s))), 200);
  WsClient op(s->port(), tok(*s));
  EXPECT_EQ(op.status(), 101);
  LiveOptions bad;
  bad.max_connections = 19;  // below max_clients + token_clients + 4
  EXPECT_THROW(LiveServer(bad, {}), std::invalid_argument);
}

TEST(LiveServer, AChangeTheCallerCautionsAgainstNeedsConfirm) {
  auto s = make_server();
  WsClient c(s->port(), tok(*s));
  next_json(c, "advertise");
  c.send_text(R"({"op":"setParameters","id":"r","parameters":[{"name":"gain","value":9}]})");
  const std::string msg = next_error(c)["message"].get<std::string>();
  EXPECT_NE(msg.find("refused, nothing changed: gain = 9.0: too hot"), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"confirm\": true"), std::string::npos) << msg;
  EXPECT_EQ(next_json(c, "parameterValues")["parameters"][0]["value"], 1.0);
  ParameterChange pc;
  EXPECT_FALSE(s->poll_parameter_change(pc));
  c.send_text(R"({"op":"setParameters","id":"r","confirm":true,"parameters":[{"name":"gain","value":9}]})");
  EXPECT_EQ(next_json(c, "parameterValues")["parameters"][0]["value"], 9.0);
  ASSERT_TRUE(eventually([&] { return s->poll_parameter_change(pc); }));
  EXPECT_EQ(pc.values[0], 9.0);
  // confirm does not pass what the validator refuses.
  c.send_text(R"({"op":"setParameters","id":"r","confirm":true,"parameters":[{"name":"gain","value":7}]})");
  EXPECT_NE(next_error(c)["message"].get<std::string>().find("unlucky"), std::string::npos);
}

TEST(LiveServer, BadOptionsAndDeclarationsAreRefused) {
  LiveOptions o;
  o.address = "robot.local";
  EXPECT_THROW(LiveServer(o, {}), std::invalid_argument);
  EXPECT_THROW(LiveServer({}, {{"/a", "A", "{}"}, {"/a", "A", "{}"}}), std::invalid_argument);
  EXPECT_THROW(LiveServer({}, {{"/a", "A", "{not json"}}), std::invalid_argument);
  EXPECT_THROW(LiveServer({}, {}, {{"g", ParameterType::float64, {11}, 0, 10, 0}}), std::invalid_argument);
  EXPECT_THROW(LiveServer({}, {}, {{"g", ParameterType::float64_array, {1, 2}, 0, 10, 3}}), std::invalid_argument);
  // A port already in use: a clear error, not a crash.
  auto a = make_server();
  LiveOptions same;
  same.port = a->port();
  LiveServer b(same, {});
  try {
    b.start();
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot listen on 127.0.0.1:" + std::to_string(a->port())), std::string::npos);
  }
}

}  // namespace
}  // namespace bb::live
