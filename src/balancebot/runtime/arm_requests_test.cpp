#include "balancebot/runtime/startup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <initializer_list>
#include <thread>
#include <vector>

namespace bb {
namespace {

using R = ArmRequests::Request;

TEST(ArmRequests, NothingPendingIsNone) {
  ArmRequests r;
  EXPECT_EQ(r.take(), R::none);
}

/// What the loop takes, tick after tick up to the first none (8 at the most),
/// after `requests` (arm or disarm) were made in one period, in that order.
std::vector<R> taken_after(std::initializer_list<R> requests) {
  ArmRequests r;
  for (const R q : requests) {
    if (q == R::arm) r.request_arm();
    if (q == R::disarm) r.request_disarm();
  }
  std::vector<R> taken;
  do {
    taken.push_back(r.take());
  } while (taken.back() != R::none && taken.size() < 8);
  return taken;
}

TEST(ArmRequests, DisarmThenArmInOnePeriodDisarmsThenArms) {
  // The older first, the newer at the next tick.
  EXPECT_EQ(taken_after({R::disarm, R::arm}), (std::vector<R>{R::disarm, R::arm, R::none}));
}

TEST(ArmRequests, ArmThenDisarmInOnePeriodEndsDisarmed) {
  EXPECT_EQ(taken_after({R::arm, R::disarm}), (std::vector<R>{R::arm, R::disarm, R::none}));
}

TEST(ArmRequests, ARepeatedRequestCountsOnce) {
  EXPECT_EQ(taken_after({R::arm, R::arm}), (std::vector<R>{R::arm, R::none}));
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
