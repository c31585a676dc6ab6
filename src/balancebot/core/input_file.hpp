#pragma once
/// @file input_file.hpp
/// An input file's whole text, or why it cannot be had: every reader of a
/// configuration, board, calibration, script or waypoint file goes through it,
/// so a directory given as a file is named as one (an ifstream opens a
/// directory and reads nothing, which the parsers then called "empty").

#include <sstream>
#include <string>

namespace bb {

/// A file's text, or the reason it could not be read.
struct InputFile {
  std::string text;
  std::string error;  ///< "" when read; else e.g. "is a directory, not a file"
  [[nodiscard]] bool ok() const { return error.empty(); }
};

/// Reads the whole file at `path`. The error is a phrase that follows the
/// file's name ("the waypoint file " + error): "is a directory, not a file",
/// "cannot be opened (REASON)" or "cannot be read (REASON)". A pipe (a
/// shell's `<(...)`, /dev/stdin) is read like a file. Never throws.
InputFile read_input_file(const std::string& path);

/// Calls `each(number, line)` for every line of `text` that holds more than
/// spaces, tabs and CRs once its comment (from '#' to the end) is cut off:
/// `line` without the comment, `number` counted from 1 over every line.
template <class Each>
void for_each_data_line(const std::string& text, Each&& each) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    each(number, line);
  }
}

}  // namespace bb
