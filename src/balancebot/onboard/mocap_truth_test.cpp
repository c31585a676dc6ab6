// MocapTruthBackend over a real UDP socket on loopback, fed by PilMocapRelay:
// the relay's NED frame comes back as REP-103 truth, the first pose becomes
// the origin, a stall turns the truth absent, and the inner backend's
// samples and commands pass through unchanged.
#include "balancebot/onboard/mocap_truth.hpp"

#include "balancebot/analysis/run_metrics.hpp"
#include "balancebot/runtime/telemetry_map.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

namespace bb {
namespace {

struct ClockBackend final : Backend {
  SensorSample read() override {
    SensorSample s;
    s.t_s = now;
    ++reads;
    return s;
  }
  void write(const ActuatorCommand& c) override { last = c; }
  void halt() noexcept override { ++halts; }
  [[nodiscard]] double now_s() const override { return now; }
  double now = 0.0;
  int reads = 0, halts = 0;
  ActuatorCommand last;
};

MocapSourceOptions udp_options(MocapOrigin origin) {
  MocapSourceOptions o;
  o.udp = "127.0.0.1:0";
  o.origin = origin;
  o.timeout_s = 0.1;
  return o;
}

GroundTruth pose(double x, double y, double psi, double theta = 0.0) {
  GroundTruth g;
  g.x_m = x;
  g.y_m = y;
  g.psi_rad = psi;
  g.theta_rad = theta;
  return g;
}

/// Reads until a frame has arrived (loopback delivers at once; the loop
/// bounds the wait for a loaded machine).
SensorSample read_after(MocapTruthBackend& m, std::uint64_t frames_before) {
  SensorSample s = m.read();
  for (int i = 0; i < 200 && m.counters().frames == frames_before; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    m.update();
  }
  return s;
}

TEST(MocapTruth, WorldOriginGivesTheRelaysPoseInRep103Axes) {
  ClockBackend inner;
  MocapTruthBackend m(inner, udp_options(MocapOrigin::world));
  ASSERT_NE(m.udp_port(), 0);
  PilMocapRelay relay(m.udp_port());
  // Leaning forward 0.3 rad while heading 2.5 rad: the yaw survives the pitch.
  relay.send(pose(1.25, -0.5, 2.5, 0.3), 0.0);
  inner.now = 0.01;
  read_after(m, 0);
  ASSERT_TRUE(m.truth().has_value());
  const GroundTruth g = *m.truth();
  EXPECT_TRUE(g.pose_only);
  EXPECT_NEAR(g.x_m, 1.25, 1e-6);
  EXPECT_NEAR(g.y_m, -0.5, 1e-6);
  EXPECT_NEAR(g.psi_rad, 2.5, 1e-6);
  EXPECT_DOUBLE_EQ(g.t_s, 0.01);  // stamped with the backend's clock on arrival
  EXPECT_EQ(relay.sent(), 1U);
  EXPECT_EQ(inner.reads, 1);
}

TEST(MocapTruth, FirstOriginMakesTheStartPoseZero) {
  ClockBackend inner;
  MocapTruthBackend m(inner, udp_options(MocapOrigin::first));
  PilMocapRelay relay(m.udp_port());
  const double x0 = 2.0, y0 = 1.0, psi0 = 0.5;
  relay.send(pose(x0, y0, psi0), 0.0);
  read_after(m, 0);
  ASSERT_TRUE(m.truth().has_value());
  EXPECT_NEAR(m.truth()->x_m, 0.0, 1e-6);
  EXPECT_NEAR(m.truth()->y_m, 0.0, 1e-6);
  EXPECT_NEAR(m.truth()->psi_rad, 0.0, 1e-6);
  // 0.3 m ahead of the start along its heading, and 0.2 m to its left, turned
  // by 3 rad (past pi: wrapped): (0.3, 0.2, 3 - 2 pi)... in the start's frame.
  const double c = std::cos(psi0), s = std::sin(psi0);
  relay.send(pose(x0 + 0.3 * c - 0.2 * s, y0 + 0.3 * s + 0.2 * c, psi0 + 3.0), 0.01);
  inner.now = 0.01;
  read_after(m, 1);
  ASSERT_TRUE(m.truth().has_value());
  EXPECT_NEAR(m.truth()->x_m, 0.3, 1e-6);
  EXPECT_NEAR(m.truth()->y_m, 0.2, 1e-6);
  EXPECT_NEAR(m.truth()->psi_rad, 3.0, 1e-6);
  ASSERT_TRUE(m.stats().origin.has_value());
  EXPECT_NEAR(m.stats().origin->x_m, x0, 1e-6);
  EXPECT_EQ(m.stats().ticks_with_truth, 2U);
}

TEST(MocapTruth, AStalledStreamMakesTheTruthAbsentAfterTheTimeout) {
  ClockBackend inner;
  MocapTruthBackend m(inner, udp_options(MocapOrigin::world));
  m.read();
  EXPECT_FALSE(m.truth().has_value());  // no pose yet
  EXPECT_EQ(m.stats().ticks_without_truth, 0U);  // not counted before the first pose
  PilMocapRelay relay(m.udp_port());
  relay.send(pose(0.1, 0.0, 0.0), 0.0);
  read_after(m, 0);
  ASSERT_TRUE(m.truth().has_value());
  inner.now = 0.1;  // exactly the timeout: still fresh
  m.read();
  EXPECT_TRUE(m.truth().has_value());
  inner.now = 0.11;
  m.read();
  EXPECT_FALSE(m.truth().has_value());
  EXPECT_EQ(m.stats().ticks_without_truth, 1U);
}

TEST(MocapTruth, CommandsAndHaltReachTheInnerBackend) {
  ClockBackend inner;
  MocapTruthBackend m(inner, udp_options(MocapOrigin::first));
  ActuatorCommand c;
  c.duty_left = 0.25;
  c.motors_enabled = true;
  m.write(c);
  m.halt();
  EXPECT_DOUBLE_EQ(inner.last.duty_left, 0.25);
  EXPECT_EQ(inner.halts, 1);
  inner.now = 4.5;
  EXPECT_DOUBLE_EQ(m.now_s(), 4.5);
}

TEST(MocapTruth, BadEndpointsAreRefusedWithTheOptionNamed) {
  EXPECT_THROW(parse_udp_endpoint("5005", "--mocap-udp"), std::invalid_argument);
  EXPECT_THROW(parse_udp_endpoint(":5005", "--mocap-udp"), std::invalid_argument);
  EXPECT_THROW(parse_udp_endpoint("0.0.0.0:", "--mocap-udp"), std::invalid_argument);
  EXPECT_THROW(parse_udp_endpoint("0.0.0.0:65536", "--mocap-udp"), std::invalid_argument);
  EXPECT_THROW(parse_udp_endpoint("0.0.0.0:-1", "--mocap-udp"), std::invalid_argument);
  EXPECT_THROW(parse_udp_endpoint("0.0.0.0:99999999999999999999", "--mocap-udp"), std::invalid_argument);
  try {
    parse_udp_endpoint("host", "--mocap-udp");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--mocap-udp"), std::string::npos);
  }
  const auto [addr, port] = parse_udp_endpoint("0.0.0.0:65535", "--mocap-udp");
  EXPECT_EQ(addr, "0.0.0.0");
  EXPECT_EQ(port, 65535);
  ClockBackend inner;
  MocapSourceOptions both = udp_options(MocapOrigin::first);
  both.serial = "/dev/null";
  EXPECT_THROW(MocapTruthBackend(inner, both), std::invalid_argument);
}

TEST(MocapTruth, PoseOnlyTruthLeavesPitchAndWheelColumnsEmpty) {
  GroundTruth g = pose(0.5, 0.25, 1.0, 0.0);
  g.pose_only = true;
  TelemetryRow row;
  map_truth(g, row);
  EXPECT_DOUBLE_EQ(row.true_x, 0.5);
  EXPECT_DOUBLE_EQ(row.true_y, 0.25);
  EXPECT_DOUBLE_EQ(row.true_psi, 1.0);
  EXPECT_TRUE(std::isnan(row.true_theta));
  EXPECT_TRUE(std::isnan(row.true_phi));
  EXPECT_TRUE(std::isnan(row.true_fallen));
  g.pose_only = false;
  map_truth(g, row);
  EXPECT_DOUBLE_EQ(row.true_theta, 0.0);
  EXPECT_DOUBLE_EQ(row.true_fallen, 0.0);
}

TEST(MocapTruth, HoldMetricsLeaveOutRowsWithoutTruth) {
  TelemetryRows rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].t = static_cast<double>(i);
  rows[0].true_x = 0.03;
  rows[0].true_y = 0.04;  // 0.05 m
  // rows[1]: a dropout, every true_* NaN
  rows[2].true_x = 0.01;
  rows[2].true_y = 0.0;   // no true_theta: motion capture
  const HoldMetrics m = hold_metrics(rows, 0.0);
  EXPECT_NEAR(m.max_displacement_m, 0.05, 1e-12);
  EXPECT_NEAR(m.rms_displacement_m, std::sqrt((0.05 * 0.05 + 0.01 * 0.01) / 2), 1e-12);
  EXPECT_DOUBLE_EQ(m.max_abs_theta_rad, 0.0);
}

}  // namespace
}  // namespace bb
