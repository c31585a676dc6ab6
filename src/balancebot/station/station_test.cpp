// The station's client commands (parse_station_command): every accepted shape,
// and every refusal a StationCommandError with the station's reason. A field of
// the wrong type used to escape as nlohmann::json::type_error from the worker
// thread (std::terminate: the whole run aborted); found by fuzz/live_fuzz.cpp's
// review, kept here as the regression test.
#include "balancebot/station/station.hpp"
#include "balancebot/core/test_thrown.hpp"

#include "balancebot/live/ws_test_client.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>

namespace bb {
namespace {

using K = StationCommand::Kind;

std::string refusal(std::uint32_t topic, const std::string& payload) {
  return what_thrown<StationCommandError>([&] { (void)parse_station_command(topic, payload); }, "accepted");
}

TEST(StationCommand, TopicsAreTheDocumentedOnesInOrder) {
  ASSERT_EQ(sizeof kStationTopics / sizeof kStationTopics[0], kStationTopicCount);
  EXPECT_STREQ(kStationTopics[0], "/cmd/arm");
  EXPECT_STREQ(kStationTopics[3], "/cmd/drive");
  EXPECT_STREQ(kStationTopics[4], "/cmd/save");
}

TEST(StationCommand, AcceptedCommands) {
  EXPECT_EQ(parse_station_command(0, R"({"arm": true})").kind, K::arm);
  EXPECT_EQ(parse_station_command(0, R"({"arm": false})").kind, K::disarm);
  EXPECT_EQ(parse_station_command(1, R"({"action": "start"})").kind, K::mission_start);
  EXPECT_EQ(parse_station_command(1, R"({"action": "stop"})").kind, K::mission_stop);
  const StationCommand c = parse_station_command(2, R"({"controller": "lqr"})");
  EXPECT_EQ(c.kind, K::controller);
  EXPECT_EQ(c.controller, "lqr");
  const StationCommand d = parse_station_command(3, R"({"forward": -1, "turn": 0.25})");
  EXPECT_EQ(d.kind, K::drive);
  EXPECT_EQ(d.forward, -1.0);
  EXPECT_EQ(d.turn, 0.25);
  EXPECT_EQ(parse_station_command(4, "{}").kind, K::save);
}

TEST(StationCommand, FieldsOfTheWrongTypeAreRefusedNotThrownAsJsonErrors) {
  // Each of these threw nlohmann::json::type_error before (json::value on a
  // field of another type), which nothing on the worker thread caught.
  EXPECT_EQ(refusal(1, R"({"action": 5})"), R"(expected {"action": "start"|"stop"})");
  EXPECT_EQ(refusal(1, R"({"action": ["start"]})"), R"(expected {"action": "start"|"stop"})");
  EXPECT_EQ(refusal(2, R"({"controller": null})"), R"(expected {"controller": "pid"|"lqr"})");
  EXPECT_EQ(refusal(2, R"({"controller": {"pid": 1}})"), R"(expected {"controller": "pid"|"lqr"})");
  EXPECT_EQ(refusal(0, R"({"arm": "true"})"), R"(expected {"arm": true|false})");
}

TEST(StationCommand, DriveValuesAreRangeChecked) {
  const std::string want = R"(expected {"forward": F, "turn": T}, each in [-1, 1])";
  EXPECT_EQ(refusal(3, R"({"forward": 1.0000001, "turn": 0})"), want);
  EXPECT_EQ(refusal(3, R"({"forward": 0, "turn": -2})"), want);
  EXPECT_EQ(refusal(3, R"({"forward": 1e999, "turn": 0})"), "the message is not a JSON object");  // not JSON: out of double's range
  EXPECT_EQ(refusal(3, R"({"forward": "0.5", "turn": 0})"), want);
  EXPECT_EQ(refusal(3, R"({"forward": 0.5})"), want);
}

TEST(StationCommand, DriveRangeIncludesBothEndsForBothFields) {
  // [-1, 1] is closed: full stick each way is a command, a hair beyond is not.
  for (const char* f : {"forward", "turn"}) {
    const std::string other = std::string(f) == "forward" ? "turn" : "forward";
    for (const double v : {-1.0, 1.0}) {
      const std::string payload = "{\"" + std::string(f) + "\": " + (v > 0 ? "1" : "-1") + ", \"" + other + "\": 0}";
      const StationCommand c = parse_station_command(3, payload);
      EXPECT_EQ(c.kind, K::drive) << payload;
      EXPECT_EQ(std::string(f) == "forward" ? c.forward : c.turn, v) << payload;
    }
    for (const char* beyond : {"1.0000000001", "-1.0000000001"}) {
      const std::string payload = "{\"" + std::string(f) + "\": " + beyond + ", \"" + other + "\": 0}";
      EXPECT_EQ(refusal(3, payload), R"(expected {"forward": F, "turn": T}, each in [-1, 1])") << payload;
    }
  }
}

TEST(StationCommand, NotAnObjectOrAnUnknownTopic) {
  EXPECT_EQ(refusal(0, "[true]"), "the message is not a JSON object");
  EXPECT_EQ(refusal(0, "{\"arm\": tru"), "the message is not a JSON object");
  EXPECT_EQ(refusal(0, ""), "the message is not a JSON object");
  EXPECT_EQ(refusal(5, R"({"arm": true})"), "unknown topic");
  EXPECT_EQ(refusal(0xFFFFFFFFu, "{}"), "unknown topic");
  // A payload with a NUL inside is not JSON.
  const std::string nul("{\"arm\": true}\0x", 15);
  EXPECT_EQ(refusal(0, nul), "the message is not a JSON object");
}

// The station's live tuning, over loopback: a gain change whose design is
// unstable (what `balancebot design` calls UNSTABLE) is refused with the key,
// the value and the pole, unless the request confirms it.
TEST(LiveStation, AnUnstableGainChangeIsRefusedUnlessConfirmed) {
  const Config config = load_config("");
  Station station(StationOptions{}, config);
  station.start();
  const std::string url = station.url();
  live::test::WsClient c(station.port(), url.substr(url.find("/?token=")));
  ASSERT_EQ(c.status(), 101);
  const auto next = [&](const std::string& needle) {
    const auto t = c.recv_text_containing(needle);
    return t ? nlohmann::json::parse(*t) : nlohmann::json();
  };
  next("\"op\":\"advertise\"");
  c.send_text(R"({"op":"setParameters","id":"s","parameters":[{"name":"control.pid.theta.kp","value":-5}]})");
  const nlohmann::json err = next("\"level\":2");
  ASSERT_FALSE(err.is_null());
  const std::string msg = err["message"];
  // As docs/live.md and docs/commands.md show it.
  EXPECT_EQ(msg,
            "setParameters: refused, nothing changed: control.pid.theta.kp = -5: the PID cascade's closed loop would be "
            "unstable, pole z = 1.061 + 0.05526i (|z| = 1.062) (balancebot design's verdict); send it again with "
            "\"confirm\": true to apply it anyway");
  EXPECT_EQ(next("\"op\":\"parameterValues\"")["parameters"][0]["value"], config.control.pid.theta.kp);
  // A stable change passes without confirm; the unstable one with it.
  c.send_text(R"({"op":"setParameters","id":"s","parameters":[{"name":"control.pid.theta.kd","value":0.3}]})");
  EXPECT_EQ(next("\"op\":\"parameterValues\"")["parameters"][0]["value"], 0.3);
  c.send_text(R"({"op":"setParameters","id":"s","confirm":true,"parameters":[{"name":"control.pid.theta.kp","value":-5}]})");
  EXPECT_EQ(next("\"op\":\"parameterValues\"")["parameters"][0]["value"], -5.0);
  // The worker applies what it took together (one change or two).
  for (int i = 0; i < 600 && (station.tuned_config().control.pid.theta.kp != -5.0 || station.changes_accepted() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(station.tuned_config().control.pid.theta.kp, -5.0);
  EXPECT_EQ(station.tuned_config().control.pid.theta.kd, 0.3);
  EXPECT_GE(station.changes_accepted(), 1u);
  station.stop();
}

TEST(LiveStation, UnstableChangeReasonNamesTheLoopAndLeavesOtherChangesAlone) {
  const Config now = load_config("");
  EXPECT_EQ(unstable_change_reason(now, load_config("", {"control.pid.theta.kd=0.3"}), "k"), "");
  const std::string r = unstable_change_reason(now, load_config("", {"control.pid.theta.kp=-5"}), "control.pid.theta.kp = -5");
  EXPECT_EQ(r.rfind("control.pid.theta.kp = -5: the PID cascade's closed loop would be unstable, pole z = ", 0), 0u) << r;
  // Already unstable, a change that does not move the poles is not held up.
  const Config bad = load_config("", {"control.pid.theta.kp=-5"});
  EXPECT_EQ(unstable_change_reason(bad, load_config("", {"control.pid.theta.kp=-5", "drive.max_speed_mps=0.3"}), "d"), "");
}

TEST(LiveStation, AGainTooLargeToResolveThePolesIsRefused) {
  const std::string r =
      unstable_change_reason(load_config(""), load_config("", {"control.pid.theta.kp=1e308"}), "control.pid.theta.kp = 1e308");
  EXPECT_NE(r.find("too large to resolve its poles"), std::string::npos) << r;
}

}  // namespace
}  // namespace bb
