/// FakeGpio as strict as the GPIO character device: edges only for
/// transitions while requested, EBUSY for a second request, a released line
/// back to an input that follows its driver or pull.
#include "balancebot/robot/gpio.hpp"

#include "balancebot/robot/sysfs.hpp"

#include <gtest/gtest.h>

#include <cerrno>

namespace bb {
namespace {

constexpr const char* kGpioChip = "481ae000.gpio";

GpioRef ref(int line, bool active_low = false) {
  GpioRef r;
  r.chip = kGpioChip;
  r.line = line;
  r.active_low = active_low;
  return r;
}

struct GpioRig {
  FakeGpio g;
  GpioRig() { g.add_chip(kGpioChip); }
};

TEST(FakeGpio, LineAlreadyActiveWhenRequestedGivesNoEdge) {
  GpioRig r;
  r.g.drive(kGpioChip, 21, false);  // an active-low INT already asserted
  auto e = r.g.edge(ref(21), Edge::falling, "test");
  EXPECT_EQ(e->wait(0.05), 0) << "the level at the request is no edge";
  r.g.drive(kGpioChip, 21, false);  // held: still no transition
  EXPECT_EQ(e->wait(0.05), 0);
  r.g.drive(kGpioChip, 21, true);   // released: a rising edge, not the one asked for
  EXPECT_EQ(e->wait(0.05), 0);
  r.g.drive(kGpioChip, 21, false);  // asserted again: the falling edge
  EXPECT_EQ(e->wait(0.05), 1);
  EXPECT_EQ(e->wait(0.05), 0);
}

TEST(FakeGpio, EdgesBeforeTheRequestAreNotSeen) {
  GpioRig r;
  for (int k = 0; k < 3; ++k) {
    r.g.drive(kGpioChip, 21, true);
    r.g.drive(kGpioChip, 21, false);
  }
  auto e = r.g.edge(ref(21), Edge::falling, "test");
  EXPECT_EQ(r.g.line(kGpioChip, 21).edges_pending, 0);
  EXPECT_EQ(e->wait(0.05), 0);
}

TEST(FakeGpio, RisingEdgesAreThePhysicalOnes) {
  GpioRig r;
  auto e = r.g.edge(ref(5, /*active_low=*/true), Edge::rising, "test");
  r.g.drive(kGpioChip, 5, true);
  r.g.drive(kGpioChip, 5, false);
  EXPECT_EQ(e->wait(0.05), 1);
  EXPECT_EQ(e->wait(0.05), 0);
}

TEST(FakeGpio, TheEventQueueHoldsSixteen) {
  GpioRig r;
  auto e = r.g.edge(ref(21), Edge::falling, "test");
  for (int k = 0; k < 20; ++k) {
    r.g.drive(kGpioChip, 21, true);
    r.g.drive(kGpioChip, 21, false);
  }
  int n = 0;
  while (e->wait(0.0) == 1) ++n;
  EXPECT_EQ(n, 16);
}

TEST(FakeGpio, LineRequestedTwiceIsRefusedWithEbusy) {
  GpioRig r;
  auto out = r.g.output(ref(20), false, "balancebot motor standby");
  try {
    (void)r.g.input(ref(20), "another program");
    FAIL() << "a second request was granted";
  } catch (const DeviceError& e) {
    EXPECT_EQ(e.error_number(), EBUSY);
    EXPECT_NE(std::string(e.what()).find("balancebot motor standby"), std::string::npos) << e.what();
  }
  out.reset();  // released: free for the next request
  EXPECT_NO_THROW((void)r.g.input(ref(20), "another program"));
}

TEST(FakeGpio, ReleasedLineFollowsItsPull) {
  GpioRig r;
  {
    auto out = r.g.output(ref(20), true, "standby");
    EXPECT_TRUE(r.g.active(kGpioChip, 20));
  }
  // The process ended: an input again, pulled down (the TB6612FNG's internal pull-downs).
  EXPECT_FALSE(r.g.line(kGpioChip, 20).requested);
  EXPECT_FALSE(r.g.line(kGpioChip, 20).output);
  EXPECT_FALSE(r.g.line(kGpioChip, 20).level);
  // A line pulled up reads high once released.
  r.g.set_pull(kGpioChip, 7, true);
  {
    auto out = r.g.output(ref(7), false, "test");
    EXPECT_FALSE(r.g.line(kGpioChip, 7).level);
  }
  EXPECT_TRUE(r.g.line(kGpioChip, 7).level);
  // A line an external chip drives follows that chip once released.
  r.g.drive(kGpioChip, 8, true);
  {
    auto out = r.g.output(ref(8), false, "test");
    EXPECT_FALSE(r.g.line(kGpioChip, 8).level);
  }
  EXPECT_TRUE(r.g.line(kGpioChip, 8).level);
  r.g.release_drive(kGpioChip, 8);
  EXPECT_FALSE(r.g.line(kGpioChip, 8).level);
}

TEST(FakeGpio, ReleasingAnEdgeRequestDropsItsEvents) {
  GpioRig r;
  {
    auto e = r.g.edge(ref(21), Edge::falling, "test");
    r.g.drive(kGpioChip, 21, true);
    r.g.drive(kGpioChip, 21, false);
    EXPECT_EQ(r.g.line(kGpioChip, 21).edges_pending, 1);
  }
  auto e = r.g.edge(ref(21), Edge::falling, "test");
  EXPECT_EQ(e->wait(0.05), 0);
}

TEST(FakeGpio, UnknownChipAndLineAreRefused) {
  GpioRig r;
  GpioRef bad = ref(3);
  bad.chip = "nosuch.gpio";
  try {
    (void)r.g.input(bad, "test");
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_EQ(e.error_number(), ENODEV);
  }
  try {
    (void)r.g.input(ref(32), "test");
    FAIL();
  } catch (const DeviceError& e) {
    EXPECT_EQ(e.error_number(), EINVAL);
  }
}

}  // namespace
}  // namespace bb
