// The MCAP writer's checksums and indexes read back by a small reference reader
// written from the MCAP specification (issue 16), with its own table-less CRC-32:
// every chunk's CRC over its records, the data-section CRC in DataEnd over
// every byte before it, the summary CRC in the footer, the statistics, chunk
// indexes and message indexes; then the telemetry export's JSON messages
// against the rows they came from (worst-case doubles included).
#include "balancebot/core/test_files.hpp"
#include "balancebot/io/mcap_writer.hpp"
#include "balancebot/io/telemetry_mcap.hpp"

#include <algorithm>
#include <gtest/gtest.h>

#include <unistd.h>
#include <nlohmann/json.hpp>
#include <zstd.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace bb {
namespace {


/// CRC-32/ISO-HDLC bit by bit: reflected polynomial 0xEDB88320, init and final xor ~0.
std::uint32_t bitwise_crc32(std::string_view data) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : data) {
    crc ^= static_cast<std::uint8_t>(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

/// Little-endian field reader over a byte string; throws on reading past the end.
struct Cursor {
  std::string_view s;
  std::size_t at = 0;
  template <class T>
  T get() {
    if (at + sizeof(T) > s.size()) throw std::runtime_error("read past the end at " + std::to_string(at));
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(s[at + i])) << (8 * i);
    at += sizeof(T);
    return static_cast<T>(v);
  }
  // A 64-bit length from the file; checked against what is left before it
  // becomes a size_t (32 bits on armhf).
  std::string_view bytes(std::uint64_t n64) {
    if (n64 > s.size() - std::min(at, s.size())) throw std::runtime_error("read past the end at " + std::to_string(at));
    const auto n = static_cast<std::size_t>(n64);
    const std::string_view v = s.substr(at, n);
    at += n;
    return v;
  }
  std::string_view str() { return bytes(get<std::uint32_t>()); }
  [[nodiscard]] bool done() const { return at >= s.size(); }
};

struct Message {
  std::uint16_t channel = 0;
  std::uint64_t log_time = 0;
  std::string data;
  std::uint64_t chunk_offset = 0;   ///< file offset of the chunk holding it
  std::uint64_t in_chunk = 0;       ///< offset of its record within the chunk's records
};

struct RecordScan {
  std::vector<std::string> problems;
  std::vector<Message> messages;
  std::map<std::uint16_t, std::string> topics;  ///< channel id -> topic
  int chunks = 0;
  std::vector<std::string> compressions;  ///< per chunk
  std::uint32_t stats_attachments = 0, stats_metadata = 0;
  int attachments = 0, metadata = 0, attachment_indexes = 0, metadata_indexes = 0;
};

/// Reads a whole MCAP file and checks everything the specification lets a reader check.
RecordScan scan_mcap_records(const std::string& f) {
  RecordScan out;
  auto bad = [&](const std::string& p) { out.problems.push_back(p); };
  const std::string_view magic("\x89MCAP0\r\n", 8);
  if (f.size() < 16 || f.substr(0, 8) != magic || f.substr(f.size() - 8) != magic) {
    bad("magic");
    return out;
  }
  struct Rec {
    std::uint8_t op;
    std::size_t offset;
    std::string_view body;
  };
  std::vector<Rec> recs;
  Cursor c{std::string_view(f).substr(0, f.size() - 8), 8};
  while (!c.done()) {
    const std::size_t off = c.at;
    const auto op = c.get<std::uint8_t>();
    const auto len = c.get<std::uint64_t>();
    recs.push_back({op, off, c.bytes(len)});
  }
  // Whether the index entry read from `b` (offset, length) points to a whole record of `op`.
  auto points_to = [&recs](Cursor& b, std::uint8_t op) {
    const auto off = b.get<std::uint64_t>(), len = b.get<std::uint64_t>();
    bool found = false;
    for (const Rec& a : recs) found = found || (a.op == op && a.offset == off && 9 + a.body.size() == len);
    return found;
  };
  std::map<std::uint64_t, std::uint64_t> chunk_lengths;  // offset -> record length
  std::map<std::uint64_t, std::string> chunk_records;  // uncompressed
  std::map<std::uint64_t, std::pair<std::string, std::uint64_t>> chunk_stored;  // compression, stored size
  std::optional<std::uint64_t> stats_messages;
  std::map<std::uint16_t, std::uint64_t> stats_per_channel;
  std::uint64_t stats_start = 0, stats_end = 0;
  std::uint32_t stats_chunks = 0;
  struct ChunkIdx {
    std::uint64_t start, end, offset, length, size, compressed;
    std::string compression;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  std::vector<ChunkIdx> chunk_indexes;
  std::map<std::uint64_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> message_indexes;  // offset -> entries
  std::map<std::uint64_t, std::uint16_t> message_index_channel;
  bool data_end_seen = false;
  for (const Rec& r : recs) {
    Cursor b{r.body};
    switch (r.op) {
      case 0x04: {  // Channel
        const auto id = b.get<std::uint16_t>();
        (void)b.get<std::uint16_t>();
        out.topics[id] = std::string(b.str());
        break;
      }
      case 0x06: {  // Chunk
        ++out.chunks;
        const auto start = b.get<std::uint64_t>(), end = b.get<std::uint64_t>(), size = b.get<std::uint64_t>();
        const auto crc = b.get<std::uint32_t>();
        const auto compression = b.str();
        const auto stored = b.bytes(b.get<std::uint64_t>());
        std::string records(stored);
        if (compression == "zstd") {  // decompressed by libzstd itself, not by the code under test
          out.compressions.emplace_back("zstd");
          records.assign(static_cast<std::size_t>(std::min<std::uint64_t>(size, 1u << 28)), '\0');
          const std::size_t n = ZSTD_decompress(records.data(), records.size(), stored.data(), stored.size());
          if (ZSTD_isError(n) || n != size) bad("zstd chunk does not decompress to its uncompressed size");
        } else if (!compression.empty()) {
          bad("chunk compression " + std::string(compression));
        } else {
          out.compressions.emplace_back("");
        }
        if (size != records.size()) bad("chunk uncompressed size " + std::to_string(size) + " != " + std::to_string(records.size()));
        if (crc != bitwise_crc32(records)) bad("chunk CRC at offset " + std::to_string(r.offset));
        chunk_lengths[r.offset] = 9 + r.body.size();
        chunk_stored[r.offset] = {std::string(compression), stored.size()};
        chunk_records[r.offset] = records;
        Cursor m{chunk_records[r.offset]};
        std::uint64_t lo = UINT64_MAX, hi = 0;
        while (!m.done()) {
          const std::size_t rec_at = m.at;
          const auto op = m.get<std::uint8_t>();
          Cursor mb{m.bytes(m.get<std::uint64_t>())};
          if (op != 0x05) continue;
          Message msg;
          msg.channel = mb.get<std::uint16_t>();
          (void)mb.get<std::uint32_t>();
          msg.log_time = mb.get<std::uint64_t>();
          (void)mb.get<std::uint64_t>();
          msg.data = std::string(mb.s.substr(mb.at));
          msg.chunk_offset = r.offset;
          msg.in_chunk = rec_at;
          lo = std::min(lo, msg.log_time);
          hi = std::max(hi, msg.log_time);
          out.messages.push_back(std::move(msg));
        }
        if (lo != start || hi != end) bad("chunk time range [" + std::to_string(start) + ", " + std::to_string(end) + "] vs messages");
        break;
      }
      case 0x07: {  // MessageIndex
        message_index_channel[r.offset] = b.get<std::uint16_t>();
        Cursor e{b.bytes(b.get<std::uint32_t>())};
        auto& entries = message_indexes[r.offset];
        while (!e.done()) {
          const auto t = e.get<std::uint64_t>();
          entries.emplace_back(t, e.get<std::uint64_t>());
        }
        break;
      }
      case 0x08: {  // ChunkIndex
        ChunkIdx ci{};
        ci.start = b.get<std::uint64_t>();
        ci.end = b.get<std::uint64_t>();
        ci.offset = b.get<std::uint64_t>();
        ci.length = b.get<std::uint64_t>();
        Cursor m{b.bytes(b.get<std::uint32_t>())};
        while (!m.done()) {
          const auto ch = m.get<std::uint16_t>();
          ci.index_offsets[ch] = m.get<std::uint64_t>();
        }
        (void)b.get<std::uint64_t>();  // message index length
        ci.compression = std::string(b.str());
        ci.compressed = b.get<std::uint64_t>();
        ci.size = b.get<std::uint64_t>();
        chunk_indexes.push_back(ci);
        break;
      }
      case 0x0B: {  // Statistics
        stats_messages = b.get<std::uint64_t>();
        (void)b.get<std::uint16_t>();
        (void)b.get<std::uint32_t>();
        out.stats_attachments = b.get<std::uint32_t>();
        out.stats_metadata = b.get<std::uint32_t>();
        stats_chunks = b.get<std::uint32_t>();
        stats_start = b.get<std::uint64_t>();
        stats_end = b.get<std::uint64_t>();
        Cursor m{b.bytes(b.get<std::uint32_t>())};
        while (!m.done()) {
          const auto ch = m.get<std::uint16_t>();
          stats_per_channel[ch] = m.get<std::uint64_t>();
        }
        break;
      }
      case 0x09: {  // Attachment: CRC of the record's fields before it
        ++out.attachments;
        (void)b.get<std::uint64_t>();
        (void)b.get<std::uint64_t>();
        (void)b.str();
        (void)b.str();
        (void)b.bytes(b.get<std::uint64_t>());
        const std::size_t covered = b.at;
        if (b.get<std::uint32_t>() != bitwise_crc32(r.body.substr(0, covered))) bad("attachment CRC at offset " + std::to_string(r.offset));
        break;
      }
      case 0x0A: {  // AttachmentIndex: offset and length of an Attachment record
        ++out.attachment_indexes;
        if (!points_to(b, 0x09)) bad("attachment index points to no attachment");
        break;
      }
      case 0x0C: ++out.metadata; break;
      case 0x0D: {  // MetadataIndex
        ++out.metadata_indexes;
        if (!points_to(b, 0x0C)) bad("metadata index points to no metadata record");
        break;
      }
      case 0x0F: {  // DataEnd: CRC of every byte before this record
        data_end_seen = true;
        const auto crc = b.get<std::uint32_t>();
        if (crc != bitwise_crc32(std::string_view(f).substr(0, r.offset))) bad("data section CRC");
        break;
      }
      case 0x02: {  // Footer: summary CRC from summary start to the CRC field
        const auto summary_start = b.get<std::uint64_t>();
        (void)b.get<std::uint64_t>();
        const auto crc = b.get<std::uint32_t>();
        const std::size_t crc_at = r.offset + 9 + 16;
        if (summary_start == 0 || summary_start > r.offset) {
          bad("summary start");
        } else if (crc != bitwise_crc32(std::string_view(f).substr(static_cast<std::size_t>(summary_start),
                                                                  crc_at - static_cast<std::size_t>(summary_start)))) {
          bad("summary CRC");
        }
        break;
      }
      default: break;
    }
  }
  if (!data_end_seen) bad("no DataEnd");
  if (out.stats_attachments != static_cast<std::uint32_t>(out.attachments) || out.attachment_indexes != out.attachments)
    bad("statistics or indexes: attachment count");
  if (out.stats_metadata != static_cast<std::uint32_t>(out.metadata) || out.metadata_indexes != out.metadata) bad("statistics or indexes: metadata count");
  if (!stats_messages || *stats_messages != out.messages.size()) bad("statistics message count");
  if (stats_chunks != static_cast<std::uint32_t>(out.chunks)) bad("statistics chunk count");
  std::map<std::uint16_t, std::uint64_t> per_channel;
  std::uint64_t lo = UINT64_MAX, hi = 0;
  for (const auto& m : out.messages) ++per_channel[m.channel], lo = std::min(lo, m.log_time), hi = std::max(hi, m.log_time);
  if (per_channel != stats_per_channel) bad("statistics per-channel counts");
  if (!out.messages.empty() && (lo != stats_start || hi != stats_end)) bad("statistics time range");
  if (chunk_indexes.size() != chunk_lengths.size()) bad("one chunk index per chunk");
  for (const auto& ci : chunk_indexes) {
    if (!chunk_lengths.count(ci.offset) || chunk_lengths[ci.offset] != ci.length) {
      bad("chunk index offset/length " + std::to_string(ci.offset));
      continue;
    }
    if (ci.size != chunk_records[ci.offset].size()) bad("chunk index size");
    if (ci.compression != chunk_stored[ci.offset].first || ci.compressed != chunk_stored[ci.offset].second) bad("chunk index compression or compressed size");
    for (const auto& [ch, off] : ci.index_offsets) {
      if (!message_indexes.count(off) || message_index_channel[off] != ch) {
        bad("message index offset");
        continue;
      }
      for (const auto& [t, in_chunk] : message_indexes[off]) {
        bool found = false;
        for (const auto& m : out.messages)
          found = found || (m.chunk_offset == ci.offset && m.in_chunk == in_chunk && m.log_time == t && m.channel == ch);
        if (!found) bad("message index entry t=" + std::to_string(t) + " points to no such message");
      }
    }
  }
  return out;
}

TEST(McapReferenceReader, BitwiseCrcHasTheStandardCheckValue) {
  EXPECT_EQ(bitwise_crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(bitwise_crc32(""), 0u);
  // The writer's table-driven CRC agrees on every byte value and on longer data.
  std::string all;
  for (int i = 0; i < 256; ++i) all.push_back(static_cast<char>(i));
  EXPECT_EQ(crc32_update(0, all), bitwise_crc32(all));
  for (int i = 0; i < 256; ++i) EXPECT_EQ(crc32_update(0, all.substr(static_cast<std::size_t>(i), 1)), bitwise_crc32(all.substr(static_cast<std::size_t>(i), 1))) << i;
}

std::string write_crc_sample(std::size_t chunk_bytes, McapCompression compression = McapCompression::none) {
  const std::string path = test_own_path("crc_" + std::to_string(chunk_bytes) + to_string(compression) + ".mcap");
  McapWriterOptions o;
  o.chunk_bytes = chunk_bytes;
  o.compression = compression;
  McapWriter w(path, o);
  const auto s = w.add_schema("s", "jsonschema", "{\"type\":\"object\"}");
  const auto c0 = w.add_channel(s, "/a", "json", {{"k", "v"}});
  const auto c1 = w.add_channel(s, "/b", "json");
  w.add_metadata("m", {{"key", "value"}, {"seed", "1"}});
  for (std::uint32_t i = 0; i < 120; ++i) {
    w.write_message(i % 3 ? c0 : c1, i, 1000u * i + (i % 5), 1000u * i, "{\"v\":" + std::to_string(i * i) + "}");
    if (i == 60) w.add_attachment("half.txt", "text/plain", "written between two messages", 60000, 1);
  }
  w.add_attachment("end.yaml", "application/yaml", "a: 1\n");
  w.close();
  return path;
}

TEST(McapReferenceReader, WriterChecksumsAndIndexesVerify) {
  for (const auto compression : {McapCompression::none, McapCompression::zstd})
    for (std::size_t chunk_bytes : {std::size_t{150}, std::size_t{1000}, std::size_t{1} << 20}) {
      SCOPED_TRACE(std::string(to_string(compression)) + " chunk_bytes " + std::to_string(chunk_bytes));
      const std::string f = file_bytes(write_crc_sample(chunk_bytes, compression));
      const RecordScan r = scan_mcap_records(f);
      for (const auto& p : r.problems) ADD_FAILURE() << p;
      EXPECT_EQ(r.messages.size(), 120u);
      EXPECT_GE(r.chunks, chunk_bytes < 1000 ? 10 : 2);  // the attachment ends a chunk
      EXPECT_EQ(r.attachments, 2);
      EXPECT_EQ(r.metadata, 1);
      for (const auto& c : r.compressions) EXPECT_EQ(c, compression == McapCompression::zstd ? "zstd" : "");
      ASSERT_EQ(r.topics.size(), 2u);
      for (std::uint32_t i = 0; i < r.messages.size(); ++i) {
        EXPECT_EQ(r.messages[i].data, "{\"v\":" + std::to_string(i * i) + "}");
        EXPECT_EQ(r.messages[i].log_time, 1000u * i + (i % 5));
      }
    }
}

TEST(McapReferenceReader, DetectsACorruptedByte) {
  // The reader is not blind: one flipped bit inside a message, in the schema
  // in an attachment and in the summary is each caught by the CRC that covers it.
  const std::string good = file_bytes(write_crc_sample(150));
  ASSERT_TRUE(scan_mcap_records(good).problems.empty());
  const std::size_t msg = good.find("{\"v\":49}");
  ASSERT_NE(msg, std::string::npos);
  for (const std::size_t at : {msg + 5, good.find("\"object\""), good.find("written between") + 3, good.size() - 40}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x01);
    EXPECT_FALSE(scan_mcap_records(bad).problems.empty()) << "flip at " << at << " of " << good.size();
  }
}

TEST(McapReferenceReader, TelemetryExportCarriesEveryValueExactly) {
  TelemetryLog log;
  for (const auto& c : kTelemetryColumns) log.columns.emplace_back(c.name);
  const double hard[] = {0.1 + 0.2, std::nextafter(1.0, 2.0), DBL_MAX, -DBL_MIN, 5e-324, 2.0 / 3.0, -1e23, 123456789.12345679};
  for (int i = 0; i < 40; ++i) {
    TelemetryRow r;
    r.t = 0.01 * i;
    std::size_t c = 0;
    for (const auto& col : kTelemetryColumns)
      if (col.member != &TelemetryRow::t) r.*(col.member) = hard[(static_cast<std::size_t>(i) + c++) % 8];
    log.rows.push_back(r);
  }
  const std::string path = test_own_path("telemetry_crc.mcap");
  (void)write_telemetry_mcap(log, path);
  const RecordScan rd = scan_mcap_records(file_bytes(path));
  for (const auto& p : rd.problems) ADD_FAILURE() << p;
  std::uint16_t telemetry = 0xFFFF;
  for (const auto& [id, topic] : rd.topics)
    if (topic == "/telemetry") telemetry = id;
  ASSERT_NE(telemetry, 0xFFFF);
  std::size_t row = 0, checked = 0;
  for (const auto& m : rd.messages) {
    if (m.channel != telemetry) continue;
    ASSERT_LT(row, log.rows.size());
    EXPECT_EQ(m.log_time, static_cast<std::uint64_t>(std::llround(log.rows[row].t * 1e9))) << row;
    const nlohmann::json j = nlohmann::json::parse(m.data);
    for (const auto& col : kTelemetryColumns) {
      const double want = log.rows[row].*(col.member);
      if (!std::isfinite(want)) continue;
      ASSERT_TRUE(j.contains(std::string(col.name))) << col.name;
      const double got = j.at(std::string(col.name)).get<double>();
      EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want)) << "row " << row << " " << col.name;
      ++checked;
    }
    ++row;
  }
  EXPECT_EQ(row, log.rows.size());
  EXPECT_GT(checked, 40u * 10u);
}

}  // namespace
}  // namespace bb
