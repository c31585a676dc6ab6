#include "balancebot/io/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace bb {
namespace {

TEST(SpscRing, CapacityRoundsUpToAPowerOfTwo) {
  EXPECT_EQ(SpscRing<int>(1).capacity(), 1u);
  EXPECT_EQ(SpscRing<int>(5).capacity(), 8u);
  EXPECT_EQ(SpscRing<int>(8).capacity(), 8u);
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
}

TEST(SpscRing, RefusesWhenFullAndKeepsFifoOrder) {
  SpscRing<int> r(4);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(r.try_push(i));
  EXPECT_FALSE(r.try_push(99));  // full: nothing overwritten
  EXPECT_EQ(r.size(), 4u);
  int v = -1;
  EXPECT_TRUE(r.try_pop(v));
  EXPECT_EQ(v, 0);
  EXPECT_TRUE(r.try_push(4));  // one slot freed
  for (int want = 1; want <= 4; ++want) {
    ASSERT_TRUE(r.try_pop(v));
    EXPECT_EQ(v, want);
  }
  EXPECT_FALSE(r.try_pop(v));
}

TEST(SpscRing, TwoThreadsPassEveryValueInOrder) {
  SpscRing<std::uint64_t> r(64);
  constexpr std::uint64_t kN = 200'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kN;) {
      if (r.try_push(i))
        ++i;
      else
        std::this_thread::yield();  // the machine may have fewer free cores than threads
    }
  });
  std::uint64_t expected = 0, v = 0;
  bool in_order = true;
  while (expected < kN) {
    if (!r.try_pop(v)) {
      std::this_thread::yield();
      continue;
    }
    in_order = in_order && v == expected;
    ++expected;
  }
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(r.size(), 0u);
}

}  // namespace
}  // namespace bb
