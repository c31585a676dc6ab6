#include "balancebot/core/test_files.hpp"
#include "balancebot/io/telemetry_writer.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace bb {
namespace {


TelemetryRow sample_row(int i) {
  TelemetryRow r;
  r.t = 0.01 * i;
  r.theta = 0.001 * i - 0.3;
  r.u_left = i % 7 == 0 ? TelemetryRow::kNaN : 0.5 / (i + 1);
  r.enc_right = -3.0 * i;
  return r;
}

TEST(AsyncTelemetryWriter, WritesTheSameBytesAsTheSynchronousWriter) {
  const std::string a = test_temp_file("async.csv"), s = test_temp_file("sync.csv");
  {
    AsyncTelemetryWriter w(a, {.capacity_rows = 256, .overflow = AsyncTelemetryOptions::Overflow::wait});
    CsvTelemetryWriter c(s);
    for (int i = 0; i < 20000; ++i) {
      w.write(sample_row(i));
      c.write(sample_row(i));
    }
    w.close();
    c.close();
    EXPECT_EQ(w.dropped_rows(), 0u);
    EXPECT_EQ(w.rows_written(), 20000u);
  }
  const std::string bytes = file_bytes(a);
  EXPECT_EQ(bytes.size(), file_bytes(s).size());
  EXPECT_TRUE(bytes == file_bytes(s));
}

TEST(AsyncTelemetryWriter, FlushMakesEveryRowWrittenSoFarReadable) {
  const std::string p = test_temp_file("flush.csv");
  AsyncTelemetryWriter w(p, {.sync_to_disk = false});
  for (int i = 0; i < 5; ++i) w.write(sample_row(i));
  w.flush();
  const TelemetryLog log = read_telemetry_csv(p);  // read while the writer is still open
  EXPECT_FALSE(log.stopped_early) << log.problem;
  ASSERT_EQ(log.rows.size(), 5u);
  EXPECT_EQ(log.rows[4].t, 0.04);
  w.close();
}

TEST(AsyncTelemetryWriter, FlushesPeriodicallyWithoutBeingAsked) {
  const std::string p = test_temp_file("periodic.csv");
  AsyncTelemetryWriter w(p, {.flush_period_s = 0.05});
  for (int i = 0; i < 3; ++i) w.write(sample_row(i));
  // The rows must reach the file by themselves; 2 s is 40 flush periods.
  std::size_t seen = 0;
  for (int k = 0; k < 200 && seen < 3; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = read_telemetry_csv(p).rows.size();
  }
  EXPECT_EQ(seen, 3u);
  w.close();
}

// The writer thread is stalled on a pipe nobody reads (as on a stuck disk):
// write() must keep returning, counting what it could not keep.
TEST(AsyncTelemetryWriter, CountsDropsInsteadOfBlockingWhenTheRingIsFull) {
  const std::string fifo = test_temp_file("stall.fifo");
  ::unlink(fifo.c_str());
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  constexpr int kRows = 5000;
  std::uint64_t dropped = 0, written = 0;
  std::size_t lines = 0;
  {
    AsyncTelemetryWriter w(fifo, {.capacity_rows = 16, .sync_to_disk = false});
    for (int i = 0; i < kRows; ++i) w.write(sample_row(i));  // returns although nothing is read
    dropped = w.dropped_rows();
    EXPECT_GT(dropped, 0u);
    // Unstall: read everything the writer sends until it closes the pipe.
    std::thread drain([&] {
      ::fcntl(reader, F_SETFL, 0);
      char buf[65536];
      ssize_t n = 0;
      while ((n = ::read(reader, buf, sizeof buf)) > 0)
        for (ssize_t k = 0; k < n; ++k) lines += buf[k] == '\n';
    });
    w.close();
    drain.join();
    written = w.rows_written();
    EXPECT_EQ(w.dropped_rows(), dropped);  // nothing dropped after the producer stopped
  }
  ::close(reader);
  ::unlink(fifo.c_str());
  EXPECT_EQ(written + dropped, static_cast<std::uint64_t>(kRows));
  EXPECT_EQ(lines, written + 1);  // header + every row not dropped
}

TEST(AsyncTelemetryWriter, RefusesBadOptionsAndUnwritablePaths) {
  EXPECT_THROW(AsyncTelemetryWriter(test_temp_file("x.csv"), {.flush_period_s = 2.0}), std::invalid_argument);
  EXPECT_THROW(AsyncTelemetryWriter("/nonexistent-dir/t.csv"), std::runtime_error);
  EXPECT_THROW(AsyncTelemetryWriter("/dev/full"), std::runtime_error);  // header write fails
}

}  // namespace
}  // namespace bb
