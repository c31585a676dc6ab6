#include "balancebot/analysis/numeric_csv.hpp"
#include "balancebot/core/input_file.hpp"
#include "balancebot/core/text.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bb {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

const std::vector<double>& NumericColumns::col(const std::string& name) const {
  const auto it = data.find(name);
  if (it == data.end()) throw MeasurementError(source + ": column '" + name + "' was not read");
  return it->second;
}

NumericColumns parse_numeric_csv(const std::string& text, const std::string& source_name,
                                 const std::vector<std::string>& required) {
  NumericColumns out;
  out.source = source_name;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  int header_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    header = split(t);
    header_line = line_no;
    break;
  }
  if (header.empty()) throw MeasurementError(source_name + ": empty file (expected a header row naming the columns)");
  if (const std::string twice = repeated_column(header); !twice.empty())
    throw MeasurementError(source_name + ":" + std::to_string(header_line) + ": " + twice);

  std::vector<std::size_t> index(required.size());
  std::string missing;
  for (std::size_t k = 0; k < required.size(); ++k) {
    std::size_t found = header.size();
    for (std::size_t j = 0; j < header.size(); ++j)
      if (header[j] == required[k]) found = j;
    if (found == header.size()) missing += (missing.empty() ? "'" : ", '") + required[k] + "'";
    index[k] = found;
  }
  if (!missing.empty()) {
    std::string need;
    for (const auto& r : required) need += (need.empty() ? "" : ",") + r;
    throw MeasurementError(source_name + ":" + std::to_string(header_line) + ": missing column(s) " + missing +
                           " in the header (expected a header with " + need + ")");
  }
  for (const auto& r : required) out.data[r];

  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = split(t);
    const std::string where = source_name + ":" + std::to_string(line_no) + ": ";
    for (std::size_t k = 0; k < required.size(); ++k) {
      if (index[k] >= fields.size())
        throw MeasurementError(where + "row has " + std::to_string(fields.size()) + " fields, column '" + required[k] +
                               "' is field " + std::to_string(index[k] + 1));
      const std::string& f = fields[index[k]];
      const char* first = f.data();
      const char* last = f.data() + f.size();
      if (first != last && *first == '+') ++first;  // from_chars does not take a leading '+'
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(first, last, v);
      if (first == last || ec != std::errc() || ptr != last)
        throw MeasurementError(where + "column '" + required[k] + "': not a number ('" + f + "')");
      if (!std::isfinite(v))
        throw MeasurementError(where + "column '" + required[k] + "': not a finite number ('" + f + "')");
      out.data[required[k]].push_back(v);
    }
    out.line.push_back(line_no);
  }
  return out;
}

NumericColumns read_numeric_csv(const std::string& path, const std::vector<std::string>& required) {
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw MeasurementError(path + ": the file " + f.error);
  return parse_numeric_csv(f.text, path, required);
}

std::string measurement_number_text(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void require_positive(double v, const char* what) {
  if (!std::isfinite(v) || v <= 0.0)
    throw std::invalid_argument(std::string(what) + " must be a finite number > 0, got " + measurement_number_text(v));
}

}  // namespace bb
