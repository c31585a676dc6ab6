// Telemetry round trips at the worst-case doubles (issue 16): values that need
// all 17 significant digits (checked here: printed with 16 they read back as a
// different double), the extremes of the range, subnormals and signed zero, in
// every column. The CSV writer and reader must give back every bit.
#include "balancebot/core/test_files.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <gtest/gtest.h>

#include <string>

#include <unistd.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

namespace bb {
namespace {


/// True when printing with 16 significant digits loses the value.
bool needs_17_digits(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.16g", v);
  return std::strtod(buf, nullptr) != v;
}

/// Finite doubles that need 17 significant digits, of every magnitude (seeded).
std::vector<double> seventeen_digit_values(std::size_t n) {
  std::mt19937_64 rng(16);
  std::vector<double> out;
  while (out.size() < n) {
    const double v = std::bit_cast<double>(rng());
    if (std::isfinite(v) && v != 0.0 && needs_17_digits(v)) out.push_back(v);
  }
  return out;
}

std::vector<double> edge_values() {
  return {0.1 + 0.2,                                   // 0.30000000000000004
          std::nextafter(1.0, 2.0),                    // 1.0000000000000002
          std::nextafter(1.0, 0.0),                    // 0.99999999999999989
          DBL_MAX, -DBL_MAX, DBL_MIN, -DBL_MIN,
          std::numeric_limits<double>::denorm_min(),   // 5e-324
          std::nextafter(DBL_MIN, 0.0),                // largest subnormal
          -0.0, 0.0,
          9007199254740991.0, -9007199254740993.0 + 1.0,  // 2^53 - 1 and its negative neighbour
          1e23, 8.41e21, 5.0e-324 * 3, 2.0 / 3.0, -1.0 / 3.0, 123456789.12345679, 4.35, 0.01 * 3};
}

TEST(TelemetryRoundTrip, EveryColumnGivesBackEveryBitOfWorstCaseDoubles) {
  std::vector<double> values = edge_values();
  const std::vector<double> hard = seventeen_digit_values(400);
  values.insert(values.end(), hard.begin(), hard.end());
  std::size_t need17 = 0;
  for (double v : values) need17 += needs_17_digits(v) ? 1 : 0;
  ASSERT_GE(need17, 400u);  // the test really holds values 16 digits cannot carry
  ASSERT_TRUE(needs_17_digits(0.1 + 0.2));

  const std::string path = test_own_path("roundtrip17.csv");
  // Rows: each column takes the values in turn, shifted by one per column so
  // that every column sees every value.
  const std::size_t cols = kTelemetryColumnCount;
  const std::size_t rows = values.size();
  auto value_at = [&](std::size_t row, std::size_t col) { return values[(row + col) % values.size()]; };
  {
    CsvTelemetryWriter w(path);
    for (std::size_t i = 0; i < rows; ++i) {
      TelemetryRow r;
      std::size_t c = 0;
      for (const auto& col : kTelemetryColumns) r.*(col.member) = value_at(i, c++);
      w.write(r);
    }
    w.close();
  }
  const TelemetryLog log = read_telemetry_csv(path);
  ASSERT_FALSE(log.stopped_early) << log.problem;
  ASSERT_EQ(log.rows.size(), rows);
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    std::size_t c = 0;
    for (const auto& col : kTelemetryColumns) {
      const double want = value_at(i, c++);
      const double got = log.rows[i].*(col.member);
      if (std::bit_cast<std::uint64_t>(got) != std::bit_cast<std::uint64_t>(want)) {
        if (++mismatches <= 5)
          ADD_FAILURE() << "row " << i << " column " << col.name << ": wrote " << std::hexfloat << want << ", read " << got
                        << std::defaultfloat;
      }
    }
  }
  EXPECT_EQ(mismatches, 0u) << "of " << rows * cols << " values";
}

TEST(TelemetryRoundTrip, FieldsAreTheShortestExactForm) {
  // Round trip alone would also pass with 40 digits: the fields must be the
  // shortest text that reads back exactly (a 17-digit value takes 17 digits, 0.25 takes 4 characters).
  const std::string path = test_own_path("shortest.csv");
  TelemetryRow r;
  r.t = 0.25;
  r.theta = 0.1 + 0.2;
  r.psi = 1e23;
  {
    CsvTelemetryWriter w(path);
    w.write(r);
    w.close();
  }
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  char line[1 << 14];
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);  // header
  ASSERT_NE(std::fgets(line, sizeof line, f), nullptr);
  std::fclose(f);
  const std::string row(line);
  EXPECT_EQ(row.rfind("0.25,", 0), 0u) << row;
  EXPECT_NE(row.find(",0.30000000000000004,"), std::string::npos) << row;
  EXPECT_NE(row.find(",1e+23,"), std::string::npos) << row;
}

}  // namespace
}  // namespace bb
