#include "balancebot/core/param_visitor.hpp"

#include "balancebot/core/text.hpp"

#include <cmath>

namespace bb {

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return "any finite value";
  if (has_lo && !has_hi) return std::string(lo_closed ? ">= " : "> ") + short_number(lo);
  if (!has_lo && has_hi) return std::string(hi_closed ? "<= " : "< ") + short_number(hi);
  return std::string("in ") + (lo_closed ? "[" : "(") + short_number(lo) + ", " + short_number(hi) + (hi_closed ? "]" : ")");
}

}  // namespace bb
