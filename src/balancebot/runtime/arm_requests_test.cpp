#include "balancebot/runtime/startup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace bb {
namespace {

using R = ArmRequests::Request;

TEST(ArmRequests, NothingPendingIsNone) {
  ArmRequests r;
  EXPECT_EQ(r.take(), R::none);
}

TEST(ArmRequests, DisarmThenArmInOnePeriodDisarmsThenArms) {
  ArmRequests r;
  r.request_disarm();
  r.request_arm();
  EXPECT_EQ(r.take(), R::disarm);  // the older first
  EXPECT_EQ(r.take(), R::arm);     // the newer at the next tick
  EXPECT_EQ(r.take(), R::none);
}

TEST(ArmRequests, ArmThenDisarmInOnePeriodEndsDisarmed) {
  ArmRequests r;
  r.request_arm();
  r.request_disarm();
  EXPECT_EQ(r.take(), R::arm);
  EXPECT_EQ(r.take(), R::disarm);
  EXPECT_EQ(r.take(), R::none);
}

TEST(ArmRequests, ARepeatedRequestCountsOnce) {
  ArmRequests r;
  r.request_arm();
  r.request_arm();
  EXPECT_EQ(r.take(), R::arm);
  EXPECT_EQ(r.take(), R::none);
}

TEST(ArmRequests, ARequestMadeWhileTheLoopTakesIsNeverLost) {
  // A producer alternates disarm and arm requests, each only after the loop
  // took the previous one; the loop must see every one, in order.
  ArmRequests r;
  constexpr int kN = 20000;
  std::atomic<int> taken{0};
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i) {
      if (i % 2) r.request_arm();
      else r.request_disarm();
      while (taken.load(std::memory_order_acquire) <= i) std::this_thread::yield();
    }
  });
  int in_order = 0;
  for (int i = 0; i < kN;) {
    const R got = r.take();
    if (got == R::none) {
      std::this_thread::yield();
      continue;
    }
    in_order += got == (i % 2 ? R::arm : R::disarm);
    taken.store(++i, std::memory_order_release);
  }
  producer.join();
  EXPECT_EQ(in_order, kN);
  EXPECT_EQ(r.take(), R::none);
}

}  // namespace
}  // namespace bb
