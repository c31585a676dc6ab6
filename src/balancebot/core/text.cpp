#include "balancebot/core/text.hpp"

#include <algorithm>
#include <cstdio>

namespace bb {

std::string num_text(double v, int significant) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significant, 1, 17), v);
  return buf;
}

std::string fixed_text(double v, int decimals) {
  char buf[400];  // %.17f of 1e308 needs 326 characters
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 17), v);
  return buf;
}

}  // namespace bb
