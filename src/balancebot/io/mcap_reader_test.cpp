// The MCAP reader (mcap_reader.hpp) against the writer: records, metadata and
// attachments back as written, uncompressed and zstd; the telemetry export
// read back into the same rows bit for bit; and damaged files (every
// truncation, every flipped byte of the data section, a foreign compression)
// refused with McapError naming the file, never a crash.
#include "balancebot/core/test_files.hpp"
#include "balancebot/io/mcap_reader.hpp"
#include "balancebot/io/mcap_writer.hpp"
#include "balancebot/io/telemetry_mcap.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <fstream>
#include <sstream>

namespace bb {
namespace {

std::string write_sample(McapCompression compression, std::size_t chunk_bytes = 300) {
  const std::string path = test_own_path(std::string("reader_") + to_string(compression) + ".mcap");
  McapWriterOptions o;
  o.chunk_bytes = chunk_bytes;
  o.compression = compression;
  McapWriter w(path, o);
  const auto s = w.add_schema("s", "jsonschema", "{\"type\":\"object\"}");
  const auto a = w.add_channel(s, "/a", "json", {{"columns", "t,x"}});
  const auto b = w.add_channel(s, "/b", "json");
  w.add_metadata("balancebot", {{"seed", "7"}, {"scenario", "push"}});
  for (std::uint32_t i = 0; i < 50; ++i) w.write_message(i % 2 ? a : b, i, 1000u * i, 1000u * i + 1, "{\"v\":" + std::to_string(i) + "}");
  w.add_attachment("config.yaml", "application/yaml", "robot:\n  wheel_radius_m: 0.04\n", 5, 6);
  w.close();
  return path;
}

TEST(McapReader, ReadsWhatTheWriterWrote) {
  for (const auto compression : {McapCompression::none, McapCompression::zstd}) {
    SCOPED_TRACE(to_string(compression));
    const std::string path = write_sample(compression);
    EXPECT_TRUE(is_mcap_file(path));
    const McapContents c = read_mcap(path);
    EXPECT_EQ(c.library, std::string("balancebot ") + BB_VERSION);
    ASSERT_EQ(c.schemas.size(), 1u);
    EXPECT_EQ(c.schemas.at(1).data, "{\"type\":\"object\"}");
    ASSERT_NE(c.channel("/a"), nullptr);
    EXPECT_EQ(c.channel("/a")->metadata.at("columns"), "t,x");
    ASSERT_EQ(c.messages.size(), 50u);
    for (std::uint32_t i = 0; i < 50; ++i) {
      EXPECT_EQ(c.messages[i].channel_id, c.channel(i % 2 ? "/a" : "/b")->id);
      EXPECT_EQ(c.messages[i].sequence, i);
      EXPECT_EQ(c.messages[i].log_time, 1000u * i);
      EXPECT_EQ(c.messages[i].publish_time, 1000u * i + 1);
      EXPECT_EQ(c.messages[i].data, "{\"v\":" + std::to_string(i) + "}");
    }
    ASSERT_NE(c.metadata_named("balancebot"), nullptr);
    EXPECT_EQ(c.metadata_named("balancebot")->entries.at("seed"), "7");
    ASSERT_NE(c.attachment("config.yaml"), nullptr);
    EXPECT_EQ(c.attachment("config.yaml")->data, "robot:\n  wheel_radius_m: 0.04\n");
    EXPECT_EQ(c.attachment("config.yaml")->media_type, "application/yaml");
    EXPECT_EQ(c.attachment("config.yaml")->create_time, 6u);
    EXPECT_GE(c.chunk_compressions.size(), 3u);
    for (const auto& z : c.chunk_compressions) EXPECT_EQ(z, compression == McapCompression::zstd ? "zstd" : "");
  }
}

TEST(McapReader, KeepsOnlyTheTopicsAskedFor) {
  const McapContents c = read_mcap(write_sample(McapCompression::zstd), {"/a"});
  ASSERT_EQ(c.messages.size(), 25u);
  for (const auto& m : c.messages) EXPECT_EQ(m.channel_id, c.channel("/a")->id);
  EXPECT_EQ(c.messages[3].data, "{\"v\":7}");
}

TEST(McapReader, ZstdChunksAreSmaller) {
  const auto none = file_bytes(write_sample(McapCompression::none, 1u << 20));
  const auto zstd = file_bytes(write_sample(McapCompression::zstd, 1u << 20));
  EXPECT_LT(zstd.size(), none.size());
}

TEST(McapReader, TelemetryReadsBackBitForBit) {
  TelemetryLog log;
  log.columns = {"t", "theta", "x", "y", "psi", "mode", "reason", "true_x"};  // not all columns, not in every row
  const double hard[] = {0.1 + 0.2, -0.0, DBL_MAX, -DBL_MIN, 5e-324, 2.0 / 3.0, -1e23, 123456789.12345679};
  for (int i = 0; i < 300; ++i) {
    TelemetryRow r;
    r.t = 0.01 * i;
    r.theta = hard[i % 8];
    r.x = hard[(i + 3) % 8];
    if (i % 7) r.y = -0.0;
    r.psi = 0.5;
    r.mode = i < 100 ? 0 : 2;
    r.reason = i < 100 ? 0 : 3;
    if (i > 5) r.true_x = hard[(i + 5) % 8];
    log.rows.push_back(r);
  }
  for (const auto compression : {McapCompression::none, McapCompression::zstd}) {
    const std::string path = test_own_path("telemetry_back.mcap");
    McapExportOptions o;
    o.compression = compression;
    (void)write_telemetry_mcap(log, path, o);
    const TelemetryLog back = telemetry_from_mcap(read_mcap(path), path);
    EXPECT_EQ(back.columns, log.columns);
    ASSERT_EQ(back.rows.size(), log.rows.size());
    for (std::size_t k = 0; k < log.rows.size(); ++k)
      for (const auto& c : kTelemetryColumns) {
        const double want = log.rows[k].*(c.member), got = back.rows[k].*(c.member);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(got)) << k << " " << c.name;
        } else {
          EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want)) << k << " " << c.name;
        }
      }
  }
}

TEST(McapReader, EveryTruncationIsRefusedWithTheFileName) {
  for (const auto compression : {McapCompression::none, McapCompression::zstd}) {
    const std::string good = file_bytes(write_sample(compression));
    ASSERT_NO_THROW((void)parse_mcap(good, "good.mcap"));
    for (std::size_t n = 0; n < good.size(); ++n) {
      try {
        (void)parse_mcap(std::string_view(good).substr(0, n), "cut.mcap");
        ADD_FAILURE() << "a file cut to " << n << " of " << good.size() << " bytes was read";
      } catch (const McapError& e) {
        EXPECT_EQ(std::string(e.what()).rfind("cut.mcap: ", 0), 0u) << e.what();
      }
    }
  }
}

TEST(McapReader, EveryDamagedByteOfTheDataSectionIsRefused) {
  // DataEnd's CRC covers every byte before it; the summary after it is not read.
  for (const auto compression : {McapCompression::none, McapCompression::zstd}) {
    const std::string good = file_bytes(write_sample(compression));
    const McapContents c = parse_mcap(good, "good.mcap");
    (void)c;
    // The DataEnd record: the last 0x0F record before the summary (found by
    // walking the records from the start).
    std::size_t at = 8, data_end = 0;
    while (at + 9 <= good.size()) {
      std::uint64_t len = 0;
      for (int i = 0; i < 8; ++i) len |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(good[at + 1 + static_cast<std::size_t>(i)])) << (8 * i);
      if (static_cast<std::uint8_t>(good[at]) == 0x0F) {
        data_end = at;
        break;
      }
      at += 9 + static_cast<std::size_t>(len);
    }
    ASSERT_GT(data_end, 0u);
    int refused = 0;
    for (std::size_t i = 0; i < data_end + 9 + 4; ++i) {
      std::string bad = good;
      bad[i] = static_cast<char>(bad[i] ^ 0x20);
      try {
        (void)parse_mcap(bad, "bad.mcap");
        ADD_FAILURE() << "byte " << i << " of " << good.size() << " flipped was not noticed";
      } catch (const McapError& e) {
        ++refused;
        EXPECT_EQ(std::string(e.what()).rfind("bad.mcap: ", 0), 0u) << e.what();
      }
    }
    EXPECT_EQ(static_cast<std::size_t>(refused), data_end + 13);
  }
}

// The offset of the first top-level record with opcode `op` (0 if none).
std::size_t record_at(const std::string& f, std::uint8_t op) {
  std::size_t at = 8;
  while (at + 9 <= f.size()) {
    std::uint64_t len = 0;
    for (std::size_t i = 0; i < 8; ++i) len |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(f[at + 1 + i])) << (8 * i);
    if (static_cast<std::uint8_t>(f[at]) == op) return at;
    at += 9 + static_cast<std::size_t>(len);
  }
  return 0;
}

TEST(McapReader, EachChecksumCatchesDamageOnItsOwn) {
  // With the data-section CRC left out (0: "not computed", as the
  // specification allows), a damaged message is caught by its chunk's CRC
  // and a damaged attachment by the attachment's.
  std::string f = file_bytes(write_sample(McapCompression::none));
  const std::size_t data_end = record_at(f, 0x0F);
  ASSERT_GT(data_end, 0u);
  f.replace(data_end + 9, 4, std::string(4, '\0'));
  ASSERT_NO_THROW((void)parse_mcap(f, "x.mcap"));
  auto error_of = [](std::string bytes, std::size_t at) {
    bytes[at] = static_cast<char>(bytes[at] ^ 0x04);
    try {
      (void)parse_mcap(bytes, "x.mcap");
    } catch (const McapError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  EXPECT_NE(error_of(f, f.find("{\"v\":7}") + 5).find("chunk CRC mismatch"), std::string::npos);
  EXPECT_NE(error_of(f, f.find("wheel_radius_m")).find("attachment config.yaml: CRC mismatch"), std::string::npos);
}

TEST(McapReader, SaysWhyItRefuses) {
  auto error_of = [](std::string_view bytes) {
    try {
      (void)parse_mcap(bytes, "x.mcap");
    } catch (const McapError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  EXPECT_EQ(error_of("t,theta\n0,0\n"), "x.mcap: not an MCAP file (no MCAP magic at the start)");
  const std::string good = file_bytes(write_sample(McapCompression::zstd));
  EXPECT_NE(error_of(good.substr(0, good.size() - 3)).find("no Footer and closing magic after the DataEnd record (truncated?)"), std::string::npos);
  EXPECT_NE(error_of(good.substr(0, 200)).find("(truncated?)"), std::string::npos);
  // A chunk compressed with lz4 (not supported): the compression field patched, same length.
  std::string lz4 = file_bytes(write_sample(McapCompression::zstd));
  const std::size_t z = lz4.find("zstd");
  ASSERT_NE(z, std::string::npos);
  lz4.replace(z, 4, "lz4!");
  EXPECT_NE(error_of(lz4).find("chunk compression 'lz4!' is not supported (zstd or none)"), std::string::npos) << error_of(lz4);
  // A telemetry file without /telemetry.
  EXPECT_THROW((void)telemetry_from_mcap(parse_mcap(good, "x.mcap"), "x.mcap"), McapError);
}

}  // namespace
}  // namespace bb
