#include "balancebot/params/issues.hpp"

#include <sstream>
#include <utility>

namespace bb {

std::string ConfigIssue::str() const {
  std::ostringstream os;
  os << source;
  if (line > 0) os << ':' << line << ':' << column;
  os << ": ";
  if (!key.empty()) os << key << ": ";
  os << reason;
  return os.str();
}

std::string issues_text(const std::string& heading, const std::vector<ConfigIssue>& issues) {
  std::string out = heading + ":";
  for (const auto& i : issues) out += "\n  " + i.str();
  return out;
}

IssuesError::IssuesError(const std::string& heading, std::vector<ConfigIssue> issues)
    : std::runtime_error(issues_text(heading, issues)), issues_(std::move(issues)) {}

}  // namespace bb
