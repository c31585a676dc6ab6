#pragma once
/// @file mcap_writer.hpp
/// A small MCAP writer (https://mcap.dev/spec, format version 0), written by
/// hand because no Debian package ships an MCAP library for C++.
///
/// File layout produced:
///
///     Magic Header
///     Schema* Channel*                 (data section, before any message)
///     ( Chunk MessageIndex* | Attachment | Metadata )*
///                                      (chunks of ~chunk_bytes of records, zstd-compressed
///                                       by default; attachments and metadata between them)
///     DataEnd
///     Schema* Channel* Statistics ChunkIndex* AttachmentIndex* MetadataIndex*   (summary section)
///     SummaryOffset*                   (one per record group of the summary)
///     Footer Magic
///
/// Integers are little-endian; strings and byte arrays carry a uint32 length
/// prefix, maps a uint32 byte length. Chunk, data-section and summary CRCs are
/// CRC-32 (IEEE 802.3) so readers can validate them; a chunk's CRC is that of its
/// uncompressed records, an attachment's that of its record up to the CRC field. Schemas and channels must be
/// added before the first message (the writer refuses otherwise).

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// The magic at both ends of an MCAP file.
inline constexpr std::string_view kMcapMagic{"\x89MCAP0\r\n", 8};

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320) of `data`, continuing `crc`
/// (start with 0).
std::uint32_t crc32_update(std::uint32_t crc, std::string_view data);

/// How chunk records are stored: zstd (libzstd, level McapWriterOptions::zstd_level) or as they are.
enum class McapCompression { zstd, none };

/// "zstd" or "none" (the command-line spelling).
const char* to_string(McapCompression c) noexcept;
/// Parses "zstd" or "none". @throws std::invalid_argument otherwise.
McapCompression parse_mcap_compression(std::string_view s);

struct McapWriterOptions {
  std::string profile;                 ///< Header profile ("" = none)
  std::size_t chunk_bytes = 1u << 20;  ///< uncompressed records per chunk, about
  McapCompression compression = McapCompression::zstd;
  int zstd_level = 3;                  ///< libzstd's default level
};

class McapWriter {
 public:
  /// Creates `path` and writes the magic and the Header record.
  /// @throws std::runtime_error if the file cannot be created.
  explicit McapWriter(const std::string& path, McapWriterOptions options = {});
  /// Uncompressed chunks of `chunk_bytes` (as the first version of the writer).
  McapWriter(const std::string& path, std::string profile, std::size_t chunk_bytes);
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
  /// Writes an Attachment record (a file carried in the MCAP: e.g. the run's
  /// configuration); the open chunk, if any, is written first. Times in ns.
  /// @throws std::logic_error after close; std::runtime_error on a write error.
  void add_attachment(std::string_view name, std::string_view media_type, std::string_view data, std::uint64_t log_time_ns = 0,
                      std::uint64_t create_time_ns = 0);
  /// Writes a Metadata record `name` with its key/value pairs; the open chunk, if any, is written first.
  void add_metadata(std::string_view name, const std::map<std::string, std::string>& entries);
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
    std::uint64_t start_time, end_time, chunk_offset, chunk_length, index_length, size, compressed_size;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
  };
  struct AttachmentIndex {
    std::uint64_t offset, length, log_time, create_time, data_size;
    std::string name, media_type;
  };
  struct MetadataIndex {
    std::uint64_t offset, length;
    std::string name;
  };
  void emit(std::string_view bytes);  // to the file, counting the offset and data CRC
  void flush_chunk();
  static std::string schema_record(const Schema& s);
  static std::string channel_record(const Channel& c);

  std::string path_;
  std::FILE* file_ = nullptr;
  McapWriterOptions options_;
  void* zstd_ = nullptr;  // ZSTD_CCtx*, reused for every chunk
  std::string compressed_;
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
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  // statistics
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
};

}  // namespace bb
