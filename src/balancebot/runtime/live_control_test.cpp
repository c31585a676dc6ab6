// LiveControl's lock-free hand-overs and LiveGatedMission, without a loop.
#include "balancebot/runtime/live_control.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

struct CountingMission final : Mission {
  int updates = 0;
  bool finished = false;
  MissionOutput update(const MissionInput&) override {
    ++updates;
    MissionOutput o;
    o.path_x_m = 1.0;
    return o;
  }
  [[nodiscard]] bool done() const override { return finished; }
};

TEST(LiveControl, DriveValuesAndSequence) {
  LiveControl live;
  std::uint32_t seq = 7;
  double f = 1.0, t = 1.0;
  live.read_drive(seq, f, t);
  EXPECT_EQ(seq, 0u);
  EXPECT_EQ(f, 0.0);
  live.drive(0.5, -0.25);
  live.read_drive(seq, f, t);
  EXPECT_EQ(seq, 1u);
  EXPECT_NEAR(f, 0.5, 1.0 / 32767);
  EXPECT_NEAR(t, -0.25, 1.0 / 32767);
  live.drive(3.0, std::nan(""));  // clamped; NaN reads 0
  live.read_drive(seq, f, t);
  EXPECT_EQ(seq, 2u);
  EXPECT_EQ(f, 1.0);
  EXPECT_EQ(t, 0.0);
  live.drive(-1.0, -1.0);
  live.read_drive(seq, f, t);
  EXPECT_EQ(f, -1.0);
  EXPECT_EQ(t, -1.0);
}

TEST(LiveControl, OneOfferAtATime) {
  LiveControl live;
  TunedController a, b;
  EXPECT_EQ(live.peek_offer(), nullptr);
  EXPECT_TRUE(live.offer_constants(&a));
  EXPECT_FALSE(live.offer_constants(&b));
  EXPECT_EQ(live.peek_offer(), &a);
  live.offer_taken();
  EXPECT_FALSE(live.offer_pending());
  EXPECT_EQ(live.switches(), 1u);
  EXPECT_TRUE(live.offer_constants(&b));
}

TEST(LiveControl, StartStopFlagsAreTakenOnce) {
  LiveControl live;
  EXPECT_FALSE(live.take_mission_start());
  live.request_mission_start();
  live.request_mission_stop();
  EXPECT_TRUE(live.take_mission_start());
  EXPECT_FALSE(live.take_mission_start());
  EXPECT_TRUE(live.take_mission_stop());
  EXPECT_FALSE(live.take_mission_stop());
}

TEST(LiveGatedMission, HoldsUntilRunning) {
  LiveControl live(0.5, false);
  EXPECT_FALSE(live.gates_mission());
  CountingMission inner;
  LiveGatedMission gated(inner, live);
  inner.finished = true;
  EXPECT_TRUE(std::isnan(gated.update({}).path_x_m));
  EXPECT_FALSE(gated.done());
  EXPECT_EQ(inner.updates, 0);
  live.set_mission_running(true);
  EXPECT_EQ(gated.update({}).path_x_m, 1.0);
  EXPECT_TRUE(gated.done());
  EXPECT_EQ(inner.updates, 1);
}

}  // namespace
}  // namespace bb
