#include "balancebot/core/field_error.hpp"

#include <utility>

namespace bb {

namespace {

bool field_char(char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; }

}  // namespace

std::string render_field_text(std::string_view text, const FieldNamer& namer) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if ((c == '{' || c == '}') && i + 1 < text.size() && text[i + 1] == c) {  // {{ or }}: one brace
      out += c;
      ++i;
      continue;
    }
    if (c == '{') {
      std::size_t end = i + 1;
      while (end < text.size() && field_char(text[end])) ++end;
      if (end > i + 1 && end < text.size() && text[end] == '}') {
        const std::string_view field = text.substr(i + 1, end - i - 1);
        out += namer ? namer(field) : std::string(field);
        i = end;
        continue;
      }
    }
    out += c;
  }
  return out;
}

std::string field_literal(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    out += c;
    if (c == '{' || c == '}') out += c;
  }
  return out;
}

FieldError::FieldError(std::string text)
    : std::invalid_argument(render_field_text(text, nullptr)), template_(std::move(text)) {}

}  // namespace bb
