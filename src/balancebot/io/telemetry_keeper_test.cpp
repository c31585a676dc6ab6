#include "balancebot/io/telemetry_keeper.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bb {
namespace {

// The file writer's stand-in: what reached it, and the calls passed on.
class Recorder final : public TelemetrySink {
 public:
  void write(const TelemetryRow& row) override { rows.push_back(row.t); }
  void flush() override { ++flushes; }
  void close() override { ++closes; }
  std::vector<double> rows;
  int flushes = 0, closes = 0;
};

TelemetryRow row_at(double t) {
  TelemetryRow r;
  r.t = t;
  r.theta = -t;
  return r;
}

TEST(TelemetryKeeper, KeepsEveryRowItPassesOnWithTheFilesColumns) {
  Recorder file;
  TelemetryKeeper keep(file, 10, 3);
  for (int i = 0; i < 4; ++i) keep.write(row_at(0.01 * i));
  keep.flush();
  keep.close();
  EXPECT_EQ(file.rows.size(), 4u);
  EXPECT_EQ(file.flushes, 1);
  EXPECT_EQ(file.closes, 1);
  const auto log = keep.take();
  ASSERT_TRUE(log.has_value());
  ASSERT_EQ(log->rows.size(), 4u);
  EXPECT_DOUBLE_EQ(log->rows[3].theta, -0.03);
  ASSERT_EQ(log->columns.size(), kTelemetryColumnCount);
  EXPECT_EQ(log->columns.front(), "t");
  EXPECT_FALSE(keep.take().has_value()) << "the rows are handed over once";
}

TEST(TelemetryKeeper, ARunOfMoreRowsThanItMayKeepKeepsNoneAndStillPassesEveryRowOn) {
  Recorder file;
  TelemetryKeeper keep(file, 3, 100);
  for (int i = 0; i < 3; ++i) keep.write(row_at(i));
  keep.write(row_at(3));  // the fourth: past the cap
  keep.write(row_at(4));
  EXPECT_EQ(file.rows.size(), 5u);
  EXPECT_FALSE(keep.take().has_value());
}

TEST(TelemetryKeeper, ExactlyTheCapIsKept) {
  Recorder file;
  TelemetryKeeper keep(file, 3, 3);
  for (int i = 0; i < 3; ++i) keep.write(row_at(i));
  const auto log = keep.take();
  ASSERT_TRUE(log.has_value());
  EXPECT_EQ(log->rows.size(), 3u);
}

TEST(TelemetryKeeper, ACapOfZeroKeepsNothing) {
  Recorder file;
  TelemetryKeeper keep(file, 0, 10);
  keep.write(row_at(0));
  EXPECT_EQ(file.rows.size(), 1u);
  EXPECT_FALSE(keep.take().has_value());
}

}  // namespace
}  // namespace bb
