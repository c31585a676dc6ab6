#include "balancebot/io/telemetry_tap.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace bb {
namespace {

struct Collect : TelemetrySink {
  std::vector<double> t;
  int flushes = 0, closes = 0;
  void write(const TelemetryRow& row) override { t.push_back(row.t); }
  void flush() override { ++flushes; }
  void close() override { ++closes; }
};

TelemetryRow at(double t) {
  TelemetryRow r;
  r.t = t;
  return r;
}

TEST(LatestRowTap, PassesEveryRowOnAndOffersTheNewest) {
  Collect inner;
  LatestRowTap tap(&inner, 8);
  TelemetryRow got = at(-1.0);
  EXPECT_FALSE(tap.take_newest(got));  // nothing written yet
  EXPECT_EQ(got.t, -1.0);
  for (int i = 0; i < 5; ++i) tap.write(at(0.01 * i));
  ASSERT_TRUE(tap.take_newest(got));
  EXPECT_DOUBLE_EQ(got.t, 0.04);
  EXPECT_FALSE(tap.take_newest(got));  // nothing new since
  EXPECT_EQ(inner.t, (std::vector<double>{0.0, 0.01, 0.02, 0.03, 0.04}));
  tap.flush();
  tap.close();
  EXPECT_EQ(inner.flushes, 1);
  EXPECT_EQ(inner.closes, 1);
  EXPECT_EQ(tap.dropped(), 0u);
}

TEST(LatestRowTap, AFullRingDropsTheCopyNeverTheInnerRow) {
  Collect inner;
  LatestRowTap tap(&inner, 4);
  for (int i = 0; i < 10; ++i) tap.write(at(i));
  EXPECT_EQ(inner.t.size(), 10u);  // the real sink got everything
  EXPECT_EQ(tap.dropped(), 6u);    // the reader's copies beyond the ring's 4
  TelemetryRow got;
  ASSERT_TRUE(tap.take_newest(got));
  EXPECT_EQ(got.t, 3.0);  // the newest the ring holds
  tap.write(at(10.0));    // room again: the next tick's row gets through
  ASSERT_TRUE(tap.take_newest(got));
  EXPECT_EQ(got.t, 10.0);
}

TEST(LatestRowTap, AReaderThreadSeesRowsInOrderAndEndsOnTheLast) {
  LatestRowTap tap(nullptr, 16);
  constexpr int kN = 100'000;
  std::atomic<bool> done{false};
  double last = -1.0;
  bool ordered = true;
  std::thread reader([&] {
    TelemetryRow r;
    for (;;) {
      const bool finished = done.load(std::memory_order_acquire);
      while (tap.take_newest(r)) {
        ordered = ordered && r.t > last;
        last = r.t;
      }
      if (finished) return;
      std::this_thread::yield();
    }
  });
  for (int i = 0; i < kN; ++i) tap.write(at(i));  // some copies dropped when the reader lags
  // A last row, offered until the ring takes it: the reader must end on it.
  for (;;) {
    const auto before = tap.dropped();
    tap.write(at(kN));
    if (tap.dropped() == before) break;
    std::this_thread::yield();
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(last, kN);
}

}  // namespace
}  // namespace bb
