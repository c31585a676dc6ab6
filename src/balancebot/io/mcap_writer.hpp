#pragma once
/// @file mcap_writer.hpp
/// A small MCAP writer (https://mcap.dev/spec, format version 0), written by
/// hand because no Debian package ships an MCAP library for C++.
///
/// File layout produced:
///
///     Magic Header
///     Schema* Channel*                 (data section, before any message)
///     ( Chunk MessageIndex* )*         (uncompressed chunks of ~chunk_bytes)
///     DataEnd
///     Schema* Channel* Statistics ChunkIndex*        (summary section)
///     SummaryOffset*                   (one per record group of the summary)
///     Footer Magic
///
/// Integers are little-endian; strings and byte arrays carry a uint32 length
/// prefix, maps a uint32 byte length. Chunk, data-section and summary CRCs are
/// CRC-32 (IEEE 802.3) so readers can validate them. Schemas and channels must be
/// added before the first message (the writer refuses otherwise).

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of `data`, continuing `crc`
/// (start with 0).
std::uint32_t crc32_update(std::uint32_t crc, std::string_view data);

class McapWriter {
 public:
  /// Creates `path` and writes the magic and the Header record.
  /// @throws std::runtime_error if the file cannot be created.
  explicit McapWriter(const std::string& path, std::string profile = "", std::size_t chunk_bytes = 1u << 20);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// @return the schema id (1, 2, ...). @throws std::logic_error after the first message.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::string_view data);
  /// @return the channel id (0, 1, ...). @throws std::logic_error after the first message
  /// or for an unknown schema id.
  std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});
  /// Appends one message; log_time and publish_time in nanoseconds.
  /// @throws std::logic_error for an unknown channel; std::runtime_error on a write error.
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, std::string_view data);
  /// Writes the last chunk, DataEnd, the summary, the summary offsets, the footer and the magic.
  /// @throws std::runtime_error on a write error.
  void close();

 private:
  struct Schema {
    std::uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    std::uint16_t id, schema_id;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  struct ChunkIndex {
    std::uint64_t start_time, end_time, chunk_offset, chunk_length, index_length, size;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  void emit(std::string_view bytes);  // to the file, counting the offset and data CRC
  void flush_chunk();
  static std::string schema_record(const Schema& s);
  static std::string channel_record(const Channel& c);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::size_t chunk_bytes_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  bool messages_started_ = false;
  // current chunk
  std::string chunk_;
  std::uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<ChunkIndex> chunk_indexes_;
  // statistics
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
};

}  // namespace bb
