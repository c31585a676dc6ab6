#include "balancebot/io/mcap_writer.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <zstd.h>

namespace bb {

namespace {

enum Op : std::uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09, kAttachmentIndex = 0x0A, kStatistics = 0x0B, kMetadata = 0x0C,
  kMetadataIndex = 0x0D, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

template <class T>
void put(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
}
void put_str(std::string& out, std::string_view s) {
  put(out, static_cast<std::uint32_t>(s.size()));
  out.append(s);
}
std::string record(Op op, const std::string& body) {
  std::string r;
  r.reserve(body.size() + 9);
  put(r, static_cast<std::uint8_t>(op));
  put(r, static_cast<std::uint64_t>(body.size()));
  r += body;
  return r;
}

const std::array<std::uint32_t, 256>& crc_table() {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, std::string_view data) {
  const auto& t = crc_table();
  crc = ~crc;
  for (const char ch : data) crc = t[(crc ^ static_cast<std::uint8_t>(ch)) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

const char* to_string(McapCompression c) noexcept { return c == McapCompression::zstd ? "zstd" : "none"; }

McapCompression parse_mcap_compression(std::string_view s) {
  if (s == "zstd") return McapCompression::zstd;
  if (s == "none") return McapCompression::none;
  throw std::invalid_argument("MCAP compression must be zstd or none, got '" + std::string(s) + "'");
}

McapWriter::McapWriter(const std::string& path, std::string profile, std::size_t chunk_bytes)
    : McapWriter(path, McapWriterOptions{std::move(profile), chunk_bytes, McapCompression::none, 3}) {}

McapWriter::McapWriter(const std::string& path, McapWriterOptions options) : path_(path), options_(std::move(options)) {
  if (options_.compression == McapCompression::zstd) {
    zstd_ = ZSTD_createCCtx();
    if (!zstd_) throw std::runtime_error("cannot create a zstd compression context for " + path);
  }
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) {
    ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
    throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  }
  emit(kMcapMagic);
  std::string h;
  put_str(h, options_.profile);
  put_str(h, std::string("balancebot ") + BB_VERSION);
  emit(record(kHeader, h));
}

McapWriter::~McapWriter() {
  if (file_) std::fclose(file_);
  ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
}

void McapWriter::emit(std::string_view bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  data_crc_ = crc32_update(data_crc_, bytes);
  offset_ += bytes.size();
}

std::string McapWriter::schema_record(const Schema& s) {
  std::string b;
  put(b, s.id);
  put_str(b, s.name);
  put_str(b, s.encoding);
  put_str(b, s.data);
  return record(kSchema, b);
}

std::string McapWriter::channel_record(const Channel& c) {
  std::string b, m;
  put(b, c.id);
  put(b, c.schema_id);
  put_str(b, c.topic);
  put_str(b, c.encoding);
  for (const auto& [k, v] : c.metadata) {
    put_str(m, k);
    put_str(m, v);
  }
  put_str(b, m);
  return record(kChannel, b);
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::string_view data) {
  if (messages_started_) throw std::logic_error("McapWriter: schemas must be added before the first message");
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), std::string(name), std::string(encoding), std::string(data)};
  emit(schema_record(s));
  schemas_.push_back(std::move(s));
  return schemas_.back().id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic, std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (messages_started_) throw std::logic_error("McapWriter: channels must be added before the first message");
  if (schema_id == 0 || schema_id > schemas_.size()) throw std::logic_error("McapWriter: unknown schema id");
  Channel c{static_cast<std::uint16_t>(channels_.size()), schema_id, std::string(topic), std::string(message_encoding), metadata};
  emit(channel_record(c));
  channels_.push_back(std::move(c));
  return channels_.back().id;
}

void McapWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                               std::uint64_t publish_time_ns, std::string_view data) {
  if (!file_) throw std::logic_error("McapWriter: write after close");
  if (channel_id >= channels_.size()) throw std::logic_error("McapWriter: unknown channel id");
  messages_started_ = true;
  if (chunk_.empty()) chunk_start_ = chunk_end_ = log_time_ns;
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  std::string b;
  b.reserve(22 + data.size());
  put(b, channel_id);
  put(b, sequence);
  put(b, log_time_ns);
  put(b, publish_time_ns);
  b.append(data);
  chunk_ += record(kMessage, b);
  chunk_start_ = std::min(chunk_start_, log_time_ns);
  chunk_end_ = std::max(chunk_end_, log_time_ns);
  if (message_count_ == 0) start_time_ = end_time_ = log_time_ns;
  start_time_ = std::min(start_time_, log_time_ns);
  end_time_ = std::max(end_time_, log_time_ns);
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= options_.chunk_bytes) flush_chunk();
}

void McapWriter::add_attachment(std::string_view name, std::string_view media_type, std::string_view data, std::uint64_t log_time_ns,
                                std::uint64_t create_time_ns) {
  if (!file_) throw std::logic_error("McapWriter: attachment after close");
  flush_chunk();
  std::string b;
  put(b, log_time_ns);
  put(b, create_time_ns);
  put_str(b, name);
  put_str(b, media_type);
  put(b, static_cast<std::uint64_t>(data.size()));
  b.append(data);
  put(b, crc32_update(0, b));  // CRC of the record's fields before it
  AttachmentIndex ai{offset_, 0, log_time_ns, create_time_ns, data.size(), std::string(name), std::string(media_type)};
  const std::string rec = record(kAttachment, b);
  emit(rec);
  ai.length = rec.size();
  attachment_indexes_.push_back(std::move(ai));
}

void McapWriter::add_metadata(std::string_view name, const std::map<std::string, std::string>& entries) {
  if (!file_) throw std::logic_error("McapWriter: metadata after close");
  flush_chunk();
  std::string b, m;
  put_str(b, name);
  for (const auto& [k, v] : entries) {
    put_str(m, k);
    put_str(m, v);
  }
  put_str(b, m);
  MetadataIndex mi{offset_, 0, std::string(name)};
  const std::string rec = record(kMetadata, b);
  emit(rec);
  mi.length = rec.size();
  metadata_indexes_.push_back(std::move(mi));
}

void McapWriter::flush_chunk() {
  if (chunk_.empty()) return;
  ChunkIndex ci{};
  ci.start_time = chunk_start_;
  ci.end_time = chunk_end_;
  ci.chunk_offset = offset_;
  ci.size = chunk_.size();
  std::string_view stored = chunk_;
  if (zstd_) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), compressed_.size(), chunk_.data(),
                                            chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n)) throw std::runtime_error("cannot compress a chunk of " + path_ + ": " + ZSTD_getErrorName(n));
    stored = std::string_view(compressed_.data(), n);
  }
  ci.compressed_size = stored.size();
  std::string b;
  b.reserve(stored.size() + 64);
  put(b, chunk_start_);
  put(b, chunk_end_);
  put(b, static_cast<std::uint64_t>(chunk_.size()));
  put(b, crc32_update(0, chunk_));
  put_str(b, zstd_ ? "zstd" : "");
  put(b, static_cast<std::uint64_t>(stored.size()));
  b += stored;
  const std::string rec = record(kChunk, b);
  emit(rec);
  ci.chunk_length = rec.size();
  const std::uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string m;
    put(m, channel);
    put(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      put(m, t);
      put(m, off);
    }
    ci.index_offsets[channel] = offset_;
    emit(record(kMessageIndex, m));
  }
  ci.index_length = offset_ - index_start;
  chunk_indexes_.push_back(std::move(ci));
  chunk_.clear();
  chunk_index_.clear();
}

void McapWriter::close() {
  if (!file_) return;
  flush_chunk();
  {
    std::string b;
    put(b, data_crc_);
    emit(record(kDataEnd, b));
  }
  // Summary section, in groups of one record type each; its CRC covers the
  // summary, the summary offsets and the footer up to the CRC field.
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  struct Group {
    std::uint8_t op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  auto emit_summary = [&](const std::string& bytes) {
    emit(bytes);
    summary_crc = crc32_update(summary_crc, bytes);
  };
  auto group = [&](std::uint8_t op, const std::vector<std::string>& recs) {
    if (recs.empty()) return;
    const std::uint64_t start = offset_;
    for (const auto& r : recs) emit_summary(r);
    groups.push_back({op, start, offset_ - start});
  };
  std::vector<std::string> recs;
  for (const auto& s : schemas_) recs.push_back(schema_record(s));
  group(kSchema, recs);
  recs.clear();
  for (const auto& c : channels_) recs.push_back(channel_record(c));
  group(kChannel, recs);
  {
    std::string b, m;
    put(b, message_count_);
    put(b, static_cast<std::uint16_t>(schemas_.size()));
    put(b, static_cast<std::uint32_t>(channels_.size()));
    put(b, static_cast<std::uint32_t>(attachment_indexes_.size()));
    put(b, static_cast<std::uint32_t>(metadata_indexes_.size()));
    put(b, static_cast<std::uint32_t>(chunk_indexes_.size()));
    put(b, start_time_);
    put(b, end_time_);
    for (const auto& [ch, n] : channel_counts_) {
      put(m, ch);
      put(m, n);
    }
    put(b, static_cast<std::uint32_t>(m.size()));
    b += m;
    group(kStatistics, {record(kStatistics, b)});
  }
  // A group of one record per index entry, its body body(entry).
  auto index_group = [&](Op op, const auto& entries, auto body) {
    std::vector<std::string> records;
    for (const auto& e : entries) records.push_back(record(op, body(e)));
    group(op, records);
  };
  index_group(kChunkIndex, chunk_indexes_, [&](const auto& ci) {
    std::string b, m;
    put(b, ci.start_time);
    put(b, ci.end_time);
    put(b, ci.chunk_offset);
    put(b, ci.chunk_length);
    for (const auto& [ch, off] : ci.index_offsets) {
      put(m, ch);
      put(m, off);
    }
    put(b, static_cast<std::uint32_t>(m.size()));
    b += m;
    put(b, ci.index_length);
    put_str(b, zstd_ ? std::string_view("zstd") : std::string_view());
    put(b, ci.compressed_size);
    put(b, ci.size);
    return b;
  });
  index_group(kAttachmentIndex, attachment_indexes_, [](const auto& ai) {
    std::string b;
    put(b, ai.offset);
    put(b, ai.length);
    put(b, ai.log_time);
    put(b, ai.create_time);
    put(b, ai.data_size);
    put_str(b, ai.name);
    put_str(b, ai.media_type);
    return b;
  });
  index_group(kMetadataIndex, metadata_indexes_, [](const auto& mi) {
    std::string b;
    put(b, mi.offset);
    put(b, mi.length);
    put_str(b, mi.name);
    return b;
  });
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    std::string b;
    put(b, g.op);
    put(b, g.start);
    put(b, g.length);
    emit_summary(record(kSummaryOffset, b));
  }
  std::string footer;
  put(footer, static_cast<std::uint8_t>(kFooter));
  put(footer, std::uint64_t{20});
  put(footer, summary_start);
  put(footer, summary_offset_start);
  summary_crc = crc32_update(summary_crc, footer);
  put(footer, summary_crc);
  emit(footer);
  emit(kMcapMagic);
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw std::runtime_error("cannot finish writing " + path_);
}

}  // namespace bb
