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
