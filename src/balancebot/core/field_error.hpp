#pragma once
/// @file field_error.hpp
/// Messages that name a user's inputs in the library's own words, for every
/// front end to speak in its own.
///
/// A library error about an input names it by its field, written in the
/// message's template as {field}: "{side_m} 20: must be at most 10 m".
/// what() shows the fields themselves ("side_m 20: must be at most 10 m");
/// a front end renders the same template with its own name for each field
/// (the command line its flags, "--side 20: ..."; Python its keywords,
/// "side 20: ..."). A user's own text put into a template goes through
/// field_literal(), so that a brace in it is never read as a field.

#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace bb {

/// A front end's name for a field (the field itself when it has none).
using FieldNamer = std::function<std::string(std::string_view field)>;

/// `text` with each {field} replaced by namer(field) and each {{ and }} by
/// one brace; a brace that starts no field name ([a-z0-9_]+) stays as it is.
std::string render_field_text(std::string_view text, const FieldNamer& namer);

/// `text` as literal template text: its braces doubled.
std::string field_literal(std::string_view text);

/// A std::invalid_argument whose message is a field template (above).
class FieldError : public std::invalid_argument {
 public:
  explicit FieldError(std::string text);
  /// The message with the front end's names.
  [[nodiscard]] std::string text(const FieldNamer& namer) const { return render_field_text(template_, namer); }
  [[nodiscard]] const std::string& template_text() const { return template_; }

 private:
  std::string template_;
};

}  // namespace bb
