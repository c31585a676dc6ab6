#include "balancebot/core/test_files.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

namespace bb {
namespace {


TEST(TelemetryCsv, RoundTripsEveryColumnAndNaN) {
  const std::string path = test_temp_file("rt.csv");
  {
    CsvTelemetryWriter w(path);
    for (int i = 0; i < 3; ++i) {
      TelemetryRow r;
      r.t = 0.01 * i;
      r.theta = 0.1 / 3.0 * i;
      r.enc_left = -1234567.0 + i;
      w.write(r);
    }
    w.close();
  }
  const TelemetryLog log = read_telemetry_csv(path);
  EXPECT_FALSE(log.stopped_early) << log.problem;
  ASSERT_EQ(log.rows.size(), 3u);
  EXPECT_EQ(log.columns.size(), kTelemetryColumnCount);
  EXPECT_EQ(log.rows[2].theta, 0.1 / 3.0 * 2);  // shortest round-trip form is exact
  EXPECT_EQ(log.rows[1].enc_left, -1234566.0);
  EXPECT_TRUE(std::isnan(log.rows[0].psi));
}

// The writers' formatter keeps each column's last text: a row must read the
// same as the plain formatter's, whatever it repeats, changes or leaves NaN,
// and -0 and 0 (equal, but printed apart) must not share a text.
TEST(TelemetryCsv, TheCachingFormatterWritesWhatThePlainOneDoes) {
  const double values[] = {0.0, -0.0, 0.0, 1.5, 1.5, NAN, 1.5, -1e-300, 7.0, 7.0, NAN, NAN, 0.1 + 0.2};
  TelemetryCsvFormatter cached;
  std::string plain, out;
  std::size_t k = 0;
  for (const double v : values) {
    TelemetryRow r;
    r.t = 0.01 * static_cast<double>(k);  // a column that changes every row
    r.theta = v;                           // one that repeats, flips sign of zero, goes NaN
    r.mode = k < 6 ? 2.0 : 3.0;            // one that holds, then changes once
    r.psi = static_cast<double>(k % 2);    // one that alternates
    format_telemetry_csv_row(r, plain);
    out.clear();
    cached.append(r, out);
    EXPECT_EQ(out, plain) << "row " << k;
    ++k;
  }
  EXPECT_NE(plain.find(",0.30000000000000004,"), std::string::npos) << plain;  // the last row's theta, shortest form
}

TEST(TelemetryCsv, TruncatedFileReadsUpToTheLastCompleteRow) {
  const std::string path = test_temp_file("cut.csv");
  {
    CsvTelemetryWriter w(path);
    TelemetryRow r;
    r.t = 1.0;
    w.write(r);
    w.write(r);
    w.close();
  }
  { std::ofstream(path, std::ios::app) << "2.5,0.1"; }  // half a row, no newline
  const TelemetryLog log = read_telemetry_csv(path);
  EXPECT_EQ(log.rows.size(), 2u);
  EXPECT_TRUE(log.stopped_early);
  EXPECT_NE(log.problem.find(":4:"), std::string::npos) << log.problem;
}

TEST(TelemetryCsv, AColumnGivenTwiceIsRefusedNamingBoth) {
  const std::string path = test_temp_file("twice.csv");
  { std::ofstream(path) << "t,theta,phi,theta\n0,1,2,3\n"; }
  try {
    (void)read_telemetry_csv(path);
    FAIL() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(":1: column 'theta' appears twice in the header (columns 2 and 4)"), std::string::npos)
        << e.what();
  }
}

TEST(TelemetryCsv, CorruptedFieldStopsWithLineAndColumn) {
  const std::string path = test_temp_file("bad.csv");
  { std::ofstream(path) << "t,theta\n0,1\n0.01,zz\n0.02,3\n"; }
  const TelemetryLog log = read_telemetry_csv(path);
  EXPECT_EQ(log.rows.size(), 1u);
  EXPECT_NE(log.problem.find(":3: column theta"), std::string::npos) << log.problem;
}

}  // namespace
}  // namespace bb
