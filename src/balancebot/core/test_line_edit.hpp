#pragma once
/// @file test_line_edit.hpp
/// Tests only: a text (a YAML file's) with one line swapped, for the tests
/// that break one key of a valid file and check what is said about it.

#include <sstream>
#include <string>

namespace bb {

/// `text` with its first line holding `needle` replaced by `replacement`
/// (removed where `replacement` is empty); `found` says whether one held it.
struct LineEdit {
  std::string text;
  bool found = false;
  int line = 0;  ///< the replaced line's number, from 1 (0 where none was)
};

inline LineEdit replace_line(const std::string& text, const std::string& needle, const std::string& replacement) {
  std::istringstream in(text);
  LineEdit e;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!e.found && line.find(needle) != std::string::npos) {
      e.found = true;
      e.line = n;
      if (!replacement.empty()) e.text += replacement + "\n";
      continue;
    }
    e.text += line + "\n";
  }
  return e;
}

}  // namespace bb
