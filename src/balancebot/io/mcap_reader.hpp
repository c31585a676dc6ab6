#pragma once
/// @file mcap_reader.hpp
/// Reads an MCAP file (https://mcap.dev/spec, format version 0) such as
/// McapWriter writes, and others alike: the data section record by record from
/// the Header to DataEnd, chunks uncompressed or zstd-compressed. Everything
/// the specification lets a reader check is checked: both magics, every record
/// length against the file, a chunk's uncompressed size and CRC, an
/// attachment's CRC, the data-section CRC in DataEnd, that each message names
/// a channel and each channel a schema. The summary section is not needed
/// (schemas and channels precede their messages in the data section) and is
/// skipped. A file that fails a check is refused with McapError, whose message
/// names the file, the byte offset and the reason.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// A file that is not a valid MCAP, or one this reader cannot read.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct McapSchemaRecord {
  std::uint16_t id = 0;
  std::string name, encoding, data;
};
struct McapChannelRecord {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};
struct McapMessageRecord {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  std::string data;
};
struct McapAttachmentRecord {
  std::uint64_t log_time = 0, create_time = 0;
  std::string name, media_type, data;
};
struct McapMetadataRecord {
  std::string name;
  std::map<std::string, std::string> entries;
};

/// An MCAP file read back, in the order of its data section.
struct McapContents {
  std::string profile, library;  ///< from the Header
  std::map<std::uint16_t, McapSchemaRecord> schemas;
  std::map<std::uint16_t, McapChannelRecord> channels;
  std::vector<McapMessageRecord> messages;
  std::vector<McapAttachmentRecord> attachments;
  std::vector<McapMetadataRecord> metadata;
  std::vector<std::string> chunk_compressions;  ///< one per chunk ("" = none)

  /// The channel of `topic`, or nullptr.
  [[nodiscard]] const McapChannelRecord* channel(std::string_view topic) const;
  /// The attachment named `name`, or nullptr.
  [[nodiscard]] const McapAttachmentRecord* attachment(std::string_view name) const;
  /// The metadata record named `name`, or nullptr.
  [[nodiscard]] const McapMetadataRecord* metadata_named(std::string_view name) const;
};

/// The limit on a chunk's uncompressed size (a damaged size field must not
/// make the reader allocate gigabytes).
inline constexpr std::uint64_t kMcapMaxChunkBytes = std::uint64_t{256} << 20;

/// True if `path` starts with the MCAP magic (false if it cannot be read).
bool is_mcap_file(const std::string& path);

/// Parses `bytes` (a whole file); `name` is used in error messages. With
/// `topics` not empty, only the messages of those topics are kept (the others
/// are checked all the same), so that a long file need not be held twice.
/// @throws McapError if the file is not a valid MCAP (see the file comment).
McapContents parse_mcap(std::string_view bytes, const std::string& name, const std::vector<std::string>& topics = {});

/// Reads and parses `path`. @throws McapError, also if it cannot be read.
McapContents read_mcap(const std::string& path, const std::vector<std::string>& topics = {});

}  // namespace bb
