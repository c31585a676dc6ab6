#include "balancebot/io/mcap_reader.hpp"

#include "balancebot/io/mcap_writer.hpp"

#include <zstd.h>

#include <fstream>
#include <iterator>
#include <sstream>

namespace bb {

namespace {


std::string hex_op(std::uint8_t op) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[op >> 4] + digits[op & 0xF];
}

/// Little-endian fields of one record body (or of the file); every read past
/// the end is a McapError naming the file, the absolute offset and `what`.
class Fields {
 public:
  Fields(std::string_view s, std::uint64_t base, const std::string& file, std::string what)
      : s_(s), base_(base), file_(file), what_(std::move(what)) {}

  template <class T>
  T get(const char* field) {
    need(sizeof(T), field);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(s_[at_ + i])) << (8 * i);
    at_ += sizeof(T);
    return static_cast<T>(v);
  }
  std::string_view bytes(std::uint64_t n, const char* field) {
    need(n, field);
    const std::string_view v = s_.substr(at_, static_cast<std::size_t>(n));
    at_ += static_cast<std::size_t>(n);
    return v;
  }
  std::string_view str(const char* field) { return bytes(get<std::uint32_t>(field), field); }
  std::map<std::string, std::string> string_map(const char* field) {
    Fields m(bytes(get<std::uint32_t>(field), field), offset(), file_, what_);
    std::map<std::string, std::string> out;
    while (!m.done()) {
      std::string k(m.str(field));
      out[std::move(k)] = std::string(m.str(field));
    }
    return out;
  }
  std::string_view rest() {
    const std::string_view v = s_.substr(at_);
    at_ = s_.size();
    return v;
  }
  [[nodiscard]] bool done() const { return at_ >= s_.size(); }
  [[nodiscard]] std::uint64_t offset() const { return base_ + at_; }
  [[noreturn]] void fail(const std::string& reason) const { throw McapError(file_ + ": " + what_ + ": " + reason); }

 private:
  void need(std::uint64_t n, const char* field) const {
    if (n > s_.size() - at_)
      fail(std::string(field) + " at byte " + std::to_string(base_ + at_) + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(s_.size() - at_) + " left");
  }
  std::string_view s_;
  std::size_t at_ = 0;
  std::uint64_t base_;
  const std::string& file_;
  std::string what_;
};

struct Parser {
  const std::string& file;
  const std::vector<std::string>& topics;
  McapContents out;

  bool keep(std::uint16_t channel) const {
    if (topics.empty()) return true;
    const std::string& t = out.channels.at(channel).topic;
    for (const auto& k : topics)
      if (k == t) return true;
    return false;
  }

  std::string where(const char* kind, std::uint64_t offset) const {
    return std::string(kind) + " record at byte " + std::to_string(offset);
  }

  void schema(Fields b) {
    McapSchemaRecord s;
    s.id = b.get<std::uint16_t>("schema id");
    if (s.id == 0) b.fail("schema id 0 is reserved");
    s.name = b.str("schema name");
    s.encoding = b.str("schema encoding");
    s.data = b.bytes(b.get<std::uint32_t>("schema data"), "schema data");
    out.schemas[s.id] = std::move(s);
  }
  void channel(Fields b) {
    McapChannelRecord c;
    c.id = b.get<std::uint16_t>("channel id");
    c.schema_id = b.get<std::uint16_t>("channel schema id");
    c.topic = b.str("channel topic");
    c.message_encoding = b.str("channel message encoding");
    c.metadata = b.string_map("channel metadata");
    if (c.schema_id != 0 && out.schemas.count(c.schema_id) == 0)
      b.fail("channel " + std::to_string(c.id) + " (" + c.topic + ") names schema " + std::to_string(c.schema_id) + ", which no Schema record before it defines");
    out.channels[c.id] = std::move(c);
  }
  void message(Fields b) {
    McapMessageRecord m;
    m.channel_id = b.get<std::uint16_t>("message channel id");
    m.sequence = b.get<std::uint32_t>("message sequence");
    m.log_time = b.get<std::uint64_t>("message log time");
    m.publish_time = b.get<std::uint64_t>("message publish time");
    if (out.channels.count(m.channel_id) == 0)
      b.fail("message on channel " + std::to_string(m.channel_id) + ", which no Channel record before it defines");
    const std::string_view data = b.rest();
    if (!keep(m.channel_id)) return;
    m.data = data;
    out.messages.push_back(std::move(m));
  }
  void attachment(Fields b, std::string_view body) {
    McapAttachmentRecord a;
    a.log_time = b.get<std::uint64_t>("attachment log time");
    a.create_time = b.get<std::uint64_t>("attachment create time");
    a.name = b.str("attachment name");
    a.media_type = b.str("attachment media type");
    a.data = b.bytes(b.get<std::uint64_t>("attachment data"), "attachment data");
    const std::size_t covered = body.size() - b.rest().size();
    Fields crc_field(body.substr(covered), 0, file, "attachment " + a.name);
    const auto crc = crc_field.get<std::uint32_t>("attachment CRC");
    if (crc != 0 && crc != crc32_update(0, body.substr(0, covered)))
      b.fail("attachment " + a.name + ": CRC mismatch (the attachment is damaged)");
    out.attachments.push_back(std::move(a));
  }
  void metadata(Fields b) {
    McapMetadataRecord m;
    m.name = b.str("metadata name");
    m.entries = b.string_map("metadata entries");
    out.metadata.push_back(std::move(m));
  }
  void chunk(Fields b, std::uint64_t offset) {
    (void)b.get<std::uint64_t>("chunk message start time");
    (void)b.get<std::uint64_t>("chunk message end time");
    const auto size = b.get<std::uint64_t>("chunk uncompressed size");
    const auto crc = b.get<std::uint32_t>("chunk uncompressed CRC");
    const std::string compression(b.str("chunk compression"));
    const std::string_view stored = b.bytes(b.get<std::uint64_t>("chunk records"), "chunk records");
    if (size > kMcapMaxChunkBytes)
      b.fail("chunk claims " + std::to_string(size) + " bytes uncompressed, more than the reader's limit of " + std::to_string(kMcapMaxChunkBytes));
    std::string inflated;
    std::string_view records = stored;
    if (compression == "zstd") {
      const unsigned long long framed = ZSTD_getFrameContentSize(stored.data(), stored.size());
      if (framed == ZSTD_CONTENTSIZE_ERROR) b.fail("chunk records are not a zstd frame");
      if (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != size)
        b.fail("zstd frame holds " + std::to_string(framed) + " bytes, the chunk says " + std::to_string(size));
      inflated.resize(static_cast<std::size_t>(size));
      const std::size_t n = ZSTD_decompress(inflated.data(), inflated.size(), stored.data(), stored.size());
      if (ZSTD_isError(n)) b.fail(std::string("cannot decompress the chunk (zstd: ") + ZSTD_getErrorName(n) + ")");
      if (n != size) b.fail("chunk decompresses to " + std::to_string(n) + " bytes, it says " + std::to_string(size));
      records = inflated;
    } else if (!compression.empty()) {
      b.fail("chunk compression '" + compression + "' is not supported (zstd or none)");
    } else if (stored.size() != size) {
      b.fail("chunk holds " + std::to_string(stored.size()) + " bytes, it says " + std::to_string(size));
    }
    if (crc != 0 && crc != crc32_update(0, records)) b.fail("chunk CRC mismatch (the chunk is damaged)");
    out.chunk_compressions.push_back(compression);
    Fields r(records, 0, file, where("Chunk", offset));
    while (!r.done()) {
      const std::uint64_t at = r.offset();
      const auto op = r.get<std::uint8_t>("record opcode");
      const std::string_view body = r.bytes(r.get<std::uint64_t>("record length"), "record body");
      const std::string what = where("Chunk", offset) + ", record " + hex_op(op) + " at byte " + std::to_string(at) + " of its records";
      switch (op) {
        case 0x03: schema(Fields(body, 0, file, what)); break;
        case 0x04: channel(Fields(body, 0, file, what)); break;
        case 0x05: message(Fields(body, 0, file, what)); break;
        default: b.fail(what + ": a chunk holds only Schema, Channel and Message records");
      }
    }
  }
};

}  // namespace

const McapChannelRecord* McapContents::channel(std::string_view topic) const {
  for (const auto& [id, c] : channels)
    if (c.topic == topic) return &c;
  return nullptr;
}

const McapAttachmentRecord* McapContents::attachment(std::string_view name) const {
  for (const auto& a : attachments)
    if (a.name == name) return &a;
  return nullptr;
}

const McapMetadataRecord* McapContents::metadata_named(std::string_view name) const {
  for (const auto& m : metadata)
    if (m.name == name) return &m;
  return nullptr;
}

bool is_mcap_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  return in.read(head, 8) && std::string_view(head, 8) == kMcapMagic;
}

McapContents parse_mcap(std::string_view f, const std::string& name, const std::vector<std::string>& topics) {
  Parser p{name, topics, {}};
  if (f.size() < kMcapMagic.size() || f.substr(0, kMcapMagic.size()) != kMcapMagic) throw McapError(name + ": not an MCAP file (no MCAP magic at the start)");
  Fields file(f, 0, name, "file");
  (void)file.bytes(kMcapMagic.size(), "magic");
  bool header = false, data_end = false;
  while (!data_end) {
    if (file.done()) throw McapError(name + ": the file ends at byte " + std::to_string(f.size()) + " before the DataEnd record (truncated?)");
    const std::uint64_t at = file.offset();
    const auto op = file.get<std::uint8_t>("record opcode");
    const auto len = file.get<std::uint64_t>("record length");
    if (len > f.size() - file.offset())
      throw McapError(name + ": record " + hex_op(op) + " at byte " + std::to_string(at) + " is " + std::to_string(len) +
                      " bytes long, but the file ends at byte " + std::to_string(f.size()) + " (truncated?)");
    const std::string_view body = file.bytes(len, "record body");
    const auto fields = [&](const char* kind) { return Fields(body, at + 9, name, p.where(kind, at)); };
    if (!header && op != 0x01) throw McapError(name + ": the first record (at byte 8) is " + hex_op(op) + ", not a Header");
    switch (op) {
      case 0x01: {
        if (header) throw McapError(name + ": a second Header record at byte " + std::to_string(at));
        header = true;
        Fields h = fields("Header");
        p.out.profile = h.str("header profile");
        p.out.library = h.str("header library");
        break;
      }
      case 0x03: p.schema(fields("Schema")); break;
      case 0x04: p.channel(fields("Channel")); break;
      case 0x05: p.message(fields("Message")); break;
      case 0x06: p.chunk(fields("Chunk"), at); break;
      case 0x09: p.attachment(fields("Attachment"), body); break;
      case 0x0C: p.metadata(fields("Metadata")); break;
      case 0x0F: {
        const auto crc = fields("DataEnd").get<std::uint32_t>("data section CRC");
        if (crc != 0 && crc != crc32_update(0, f.substr(0, static_cast<std::size_t>(at))))
          throw McapError(name + ": data section CRC mismatch (the file is damaged before byte " + std::to_string(at) + ")");
        data_end = true;
        break;
      }
      case 0x02: throw McapError(name + ": Footer at byte " + std::to_string(at) + " before the DataEnd record");
      default: break;  // MessageIndex and records this reader does not use
    }
  }
  // The summary is not read, but the file must end as the specification says:
  // a Footer (opcode 0x02, 20 bytes) and the magic.
  constexpr std::size_t kFooter = 1 + 8 + 20;
  if (f.size() < file.offset() + kFooter + kMcapMagic.size() || f.substr(f.size() - kMcapMagic.size()) != kMcapMagic ||
      static_cast<std::uint8_t>(f[f.size() - kMcapMagic.size() - kFooter]) != 0x02)
    throw McapError(name + ": no Footer and closing magic after the DataEnd record (truncated?)");
  // The summary section, if any, starts right after DataEnd; without one the Footer does.
  const std::size_t footer_at = f.size() - kMcapMagic.size() - kFooter;
  Fields footer(f.substr(footer_at + 9, 20), footer_at + 9, name, "Footer record at byte " + std::to_string(footer_at));
  const auto summary_start = footer.get<std::uint64_t>("summary start");
  const auto summary_offset_start = footer.get<std::uint64_t>("summary offset start");
  const std::uint64_t after = file.offset();
  if (summary_start != 0 ? summary_start != after : (summary_offset_start == 0 && footer_at != after))
    throw McapError(name + ": the Footer puts the summary at byte " + std::to_string(summary_start) + ", but the data section ends at byte " +
                    std::to_string(after));
  return std::move(p.out);
}

McapContents read_mcap(const std::string& path, const std::vector<std::string>& topics) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError("cannot open " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw McapError("cannot read " + path);
  const std::string bytes = ss.str();
  return parse_mcap(bytes, path, topics);
}

}  // namespace bb
