#pragma once
/// @file atomic_file.hpp
/// Output files written whole or not at all: the text goes to a temporary file
/// beside the target (PATH.tmp-PID), which is then renamed over it. A program
/// killed while writing leaves the old file (or none) and the temporary one,
/// never half of the new one; rename within one folder is atomic on POSIX.
/// (No fsync: a power cut can still lose the new file, never mix the two.)

#include <string>
#include <string_view>

namespace bb {

/// Writes `text` to `path` through a temporary file renamed into place.
/// @throws std::runtime_error "cannot create PATH: reason" / "cannot write
///         PATH: reason"; the temporary file is removed and `path` is untouched.
void write_file_atomically(const std::string& path, std::string_view text);

}  // namespace bb
