#include "balancebot/core/test_files.hpp"
#include "balancebot/io/mcap_writer.hpp"
#include "balancebot/io/telemetry_mcap.hpp"

#include <gtest/gtest.h>

#include <string>

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace bb {
namespace {


std::uint64_t u64(const std::string& s, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<std::uint8_t>(s[at + static_cast<std::size_t>(i)]);
  return v;
}

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32_update(0, "123456789"), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32_update(crc32_update(0, "1234"), "56789"), 0xCBF43926u);
}

// Walks the records from the start, checking each record's length lands on the
// next opcode, the order of sections, and the footer's pointers.
TEST(Mcap, FileIsAWellFormedSequenceOfRecords) {
  const std::string path = test_own_path("t.mcap");
  {
    McapWriter w(path, "", 200);  // tiny chunks: several chunks and indexes
    const auto s = w.add_schema("s", "jsonschema", "{}");
    const auto c0 = w.add_channel(s, "/a", "json");
    const auto c1 = w.add_channel(s, "/b", "json");
    for (std::uint32_t i = 0; i < 50; ++i) w.write_message(i % 3 ? c0 : c1, i, 1000u * i, 1000u * i, "{\"v\":1}");
    w.close();
  }
  const std::string f = file_bytes(path);
  ASSERT_GT(f.size(), 16u);
  EXPECT_EQ(f.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(f.substr(f.size() - 8), std::string("\x89MCAP0\r\n", 8));
  std::vector<std::pair<int, std::size_t>> recs;  // opcode, offset
  std::size_t at = 8;
  while (at + 9 <= f.size() - 8) {
    recs.emplace_back(static_cast<std::uint8_t>(f[at]), at);
    at += 9 + static_cast<std::size_t>(u64(f, at + 1));
  }
  EXPECT_EQ(at, f.size() - 8);  // lengths chain exactly to the trailing magic
  ASSERT_FALSE(recs.empty());
  EXPECT_EQ(recs.front().first, 0x01);  // Header
  EXPECT_EQ(recs.back().first, 0x02);   // Footer
  int chunks = 0, chunk_indexes = 0, stats = 0;
  for (const auto& [op, off] : recs) {
    chunks += op == 0x06;
    chunk_indexes += op == 0x08;
    stats += op == 0x0B;
  }
  EXPECT_GT(chunks, 1);
  EXPECT_EQ(chunks, chunk_indexes);
  EXPECT_EQ(stats, 1);
  const std::size_t footer = recs.back().second;
  const auto summary_start = static_cast<std::size_t>(u64(f, footer + 9));
  const auto summary_offsets = static_cast<std::size_t>(u64(f, footer + 17));
  EXPECT_EQ(static_cast<std::uint8_t>(f[summary_start]), 0x03);    // summary opens with the schemas
  EXPECT_EQ(static_cast<std::uint8_t>(f[summary_offsets]), 0x0E);  // then the summary offsets
  EXPECT_EQ(static_cast<std::uint8_t>(f[summary_start - 13]), 0x0F);  // DataEnd (9 + 4 bytes) just before
}

TEST(Mcap, TelemetryExportWritesOnePoseMessagePerRowWithAPose) {
  TelemetryLog log;
  for (const auto& c : kTelemetryColumns) log.columns.emplace_back(c.name);
  for (int i = 0; i < 10; ++i) {
    TelemetryRow r;
    r.t = 0.01 * i;
    r.true_x = 0.1 * i;
    r.true_y = 0.0;
    r.true_psi = i < 5 ? 0.0 : TelemetryRow::kNaN;  // half the rows without a heading
    log.rows.push_back(r);
  }
  const auto res = write_telemetry_mcap(log, test_own_path("telemetry.mcap"));
  std::map<std::string, std::uint64_t> counts(res.topic_messages.begin(), res.topic_messages.end());
  EXPECT_EQ(counts.at("/telemetry"), 10u);
  EXPECT_EQ(counts.at("/pose/truth"), 5u);
  EXPECT_EQ(counts.count("/pose/odometry"), 0u);  // no estimates in the log: no topic
  EXPECT_TRUE(nlohmann::json::parse(telemetry_json_schema()).at("properties").contains("theta"));
}

}  // namespace
}  // namespace bb
