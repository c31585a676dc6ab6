#include "balancebot/io/telemetry_csv.hpp"
#include "balancebot/core/text.hpp"

#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace bb {

std::string telemetry_csv_header() {
  std::string h;
  for (const auto& c : kTelemetryColumns) {
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

void format_telemetry_csv_row(const TelemetryRow& row, std::string& out) {
  out.clear();
  std::array<char, 32> buf{};
  bool first = true;
  for (const auto& c : kTelemetryColumns) {
    if (!first) out += ',';
    first = false;
    const double v = row.*(c.member);
    if (std::isnan(v)) continue;
    auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    if (ec == std::errc{}) out.append(buf.data(), end);
  }
}

void TelemetryCsvFormatter::append(const TelemetryRow& row, std::string& out) {
  for (std::size_t i = 0; i < kTelemetryColumnCount; ++i) {
    if (i > 0) out += ',';
    const double v = row.*(kTelemetryColumns[i].member);
    if (std::isnan(v)) continue;
    Cell& c = cells_[i];
    const auto bits = std::bit_cast<std::uint64_t>(v);
    if (!c.valid || c.bits != bits) {
      const auto [end, ec] = std::to_chars(c.text.data(), c.text.data() + c.text.size(), v);
      c.length = ec == std::errc{} ? static_cast<std::uint8_t>(end - c.text.data()) : 0;
      c.bits = bits;
      c.valid = true;
    }
    out.append(c.text.data(), c.length);
  }
}

CsvTelemetryWriter::CsvTelemetryWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error("cannot create " + path + ": " + std::strerror(errno));
  const std::string h = telemetry_csv_header() + "\n";
  if (std::fwrite(h.data(), 1, h.size(), file_) != h.size()) throw std::runtime_error("cannot write " + path);
  line_.reserve(1024);
}

CsvTelemetryWriter::~CsvTelemetryWriter() {
  if (file_) std::fclose(file_);
}

void CsvTelemetryWriter::write(const TelemetryRow& row) {
  line_.clear();
  format_.append(row, line_);
  line_ += '\n';
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size())
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

void CsvTelemetryWriter::flush() {
  if (file_) std::fflush(file_);
}

void CsvTelemetryWriter::close() {
  if (file_) {
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok) throw std::runtime_error("cannot finish writing " + path_);
  }
}

bool TelemetryLog::has_column(const std::string& name) const {
  for (const auto& c : columns)
    if (c == name) return true;
  return false;
}

TelemetryLog read_telemetry_csv(const std::string& path, const std::function<void(const TelemetryRow&)>& each, std::size_t* rows_read) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  TelemetryLog log;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw std::runtime_error(path + ": no header row");
  std::unordered_map<std::string_view, double TelemetryRow::*> known;
  for (const auto& c : kTelemetryColumns) known.emplace(c.name, c.member);
  std::vector<double TelemetryRow::*> members;
  {
    std::size_t start = 0;
    while (true) {
      const auto comma = line.find(',', start);
      log.columns.push_back(line.substr(start, comma - start));
      auto it = known.find(log.columns.back());
      members.push_back(it == known.end() ? nullptr : it->second);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (const std::string twice = repeated_column(log.columns); !twice.empty()) throw std::runtime_error(path + ":1: " + twice);
  if (!log.has_column("t")) throw std::runtime_error(path + ": header has no 't' column");
  std::size_t line_no = 1, n = 0;
  while (true) {
    const bool got = static_cast<bool>(std::getline(in, line));
    if (!got) break;
    ++line_no;
    if (in.eof()) {  // last line without a newline: cut off mid-write
      log.stopped_early = true;
      log.problem = path + ":" + std::to_string(line_no) + ": last row is incomplete (no end of line); read " +
                    std::to_string(n) + " rows before it";
      break;
    }
    TelemetryRow row;
    std::size_t field = 0, start = 0;
    std::string bad;
    while (bad.empty()) {
      const auto comma = line.find(',', start);
      const std::size_t end = comma == std::string::npos ? line.size() : comma;
      if (field >= members.size()) {
        bad = "more fields than the header";
        break;
      }
      if (end > start && members[field]) {
        double v = 0.0;
        auto [p, ec] = std::from_chars(line.data() + start, line.data() + end, v);
        if (ec != std::errc{} || p != line.data() + end) {
          bad = "column " + log.columns[field] + ": '" + line.substr(start, end - start) + "' is not a number";
          break;
        }
        row.*(members[field]) = v;
      }
      ++field;
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    if (bad.empty() && field != members.size()) bad = "has " + std::to_string(field) + " fields, the header " + std::to_string(members.size());
    if (!bad.empty()) {
      log.stopped_early = true;
      log.problem = path + ":" + std::to_string(line_no) + ": " + bad + "; read " + std::to_string(n) + " rows before it";
      break;
    }
    each(row);
    ++n;
  }
  if (rows_read) *rows_read = n;
  return log;
}

TelemetryLog read_telemetry_csv(const std::string& path) {
  std::vector<TelemetryRow> rows;
  TelemetryLog log = read_telemetry_csv(path, [&rows](const TelemetryRow& r) { rows.push_back(r); }, nullptr);
  log.rows = std::move(rows);
  return log;
}

std::size_t count_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::array<char, 1 << 16> buf{};
  std::size_t n = 0;
  while (in) {
    in.read(buf.data(), buf.size());
    const auto got = static_cast<std::size_t>(in.gcount());
    for (std::size_t i = 0; i < got; ++i) n += buf[i] == '\n';
  }
  return n;
}

}  // namespace bb
