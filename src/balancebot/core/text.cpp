#include "balancebot/core/text.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdio>

namespace bb {

std::string num_text(double v, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significant, 1, 17), v);
  return buf;
}

std::string format_number(double x) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  if (ec != std::errc{}) return "nan";
  std::string s(buf.data(), end);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string short_number(double x) {
  std::string s = format_number(x);
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

std::string fixed_text(double v, int decimals) {
  char buf[400];  // %.17f of 1e308 needs 326 characters
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 17), v);
  return buf;
}

}  // namespace bb

namespace bb {

std::string repeated_column(const std::vector<std::string>& header) {
  for (std::size_t j = 1; j < header.size(); ++j)
    for (std::size_t i = 0; i < j; ++i)
      if (header[i] == header[j])
        return "column '" + header[j] + "' appears twice in the header (columns " + std::to_string(i + 1) + " and " +
               std::to_string(j + 1) + ")";
  return "";
}

}  // namespace bb
