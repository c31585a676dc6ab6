#include "balancebot/io/embedded_files.hpp"

#include <stdexcept>

namespace bb {

namespace {

std::string_view file_or_throw(std::string_view page, std::string_view name) {
  const std::string_view f = embedded_file(name);
  if (f.empty()) throw std::logic_error(std::string(page) + ": embedded file missing from the build: " + std::string(name));
  return f;
}

void replace_once(std::string& s, std::string_view page, std::string_view placeholder, std::string_view with) {
  const auto at = s.find(placeholder);
  if (at == std::string::npos) throw std::logic_error(std::string(page) + " lacks the placeholder " + std::string(placeholder));
  s.replace(at, placeholder.size(), with);
}

}  // namespace

std::string embedded_page(std::string_view template_name, std::initializer_list<PagePart> parts, std::string json) {
  std::string html(file_or_throw(template_name, template_name));
  for (const PagePart& p : parts) replace_once(html, template_name, p.placeholder, file_or_throw(template_name, p.file));
  // Inside <script>, "</" could end the element: JSON allows "<\/" for it.
  for (std::size_t at = 0; (at = json.find("</", at)) != std::string::npos; at += 3) json.replace(at, 2, "<\\/");
  replace_once(html, template_name, "/*@BB_DATA@*/", json);
  return html;
}

}  // namespace bb
