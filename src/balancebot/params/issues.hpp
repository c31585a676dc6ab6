#pragma once
/// @file issues.hpp
/// What a file declared with core/param_visitor.hpp (the robot configuration,
/// the board file) reports when it is wrong: one ConfigIssue per problem, with
/// where it is (file, line, column, or the --set that gave it), the key and the
/// reason, all of them thrown together as a ConfigError.

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace bb {

/// One problem found in a configuration.
struct ConfigIssue {
  std::string source;  ///< file name, "--set" or "<built-in>"
  int line = 0;        ///< 1-based; 0 when unknown
  int column = 0;      ///< 1-based; 0 when unknown
  std::string key;     ///< dotted path, e.g. "motors.left.resistance_ohm"
  std::string reason;
  [[nodiscard]] std::string str() const;  ///< "file:line:col: key: reason"
};

/// "HEADING:" and every issue on a line of its own, indented: the text of
/// ConfigError (heading "invalid configuration") and of the board file's error.
std::string issues_text(const std::string& heading, const std::vector<ConfigIssue>& issues);

/// What ConfigError, the board file's and the service file's errors have in
/// common: what() is issues_text(heading, issues), and the issues are kept.
class IssuesError : public std::runtime_error {
 public:
  IssuesError(const std::string& heading, std::vector<ConfigIssue> issues);
  [[nodiscard]] const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

/// Thrown for any bad configuration; what() lists every issue, one per line.
class ConfigError : public IssuesError {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues) : IssuesError("invalid configuration", std::move(issues)) {}
};

}  // namespace bb
