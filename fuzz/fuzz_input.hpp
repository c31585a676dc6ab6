#pragma once
/// @file fuzz_input.hpp
/// Helpers shared by the libFuzzer targets (fuzz/*_fuzz.cpp, docs/testing.md).
///
/// Contract of every target: an input the code under test refuses with an
/// exception derived from std::exception is a clean rejection; anything else —
/// a crash, a sanitizer report, an exception of another type, a hang (libFuzzer
/// -timeout) or a broken invariant (fuzz_check) — is a failure.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace bb::fuzz {

/// The input as text (it may hold any byte, NUL included).
inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// The directory of input_file: $TMPDIR, else /dev/shm (memory: about 3x
/// faster per input than a disk-backed /tmp), else /tmp.
inline const std::string& input_dir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    if (tmp && *tmp) return std::string(tmp);
    return std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp");
  }();
  return dir;
}

/// Writes the input to a file of this process and returns its path, for the
/// loaders that take a path. The file name ends in `suffix` (".csv", ".yaml":
/// the suffix decides the format of some loaders); one file per suffix, reused
/// by every input of the run and removed at exit.
inline std::string input_file(const std::uint8_t* data, std::size_t size, std::string_view suffix) {
  static const std::string base = input_dir() + "/bb_fuzz_" + std::to_string(::getpid());
  const std::string path = base + std::string(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::fprintf(stderr, "fuzz: cannot write the input file %s\n", path.c_str());
    std::abort();
  }
  static const bool registered = [] {
    std::atexit([] {
      for (const char* s : {".csv", ".yaml"}) std::remove((base + s).c_str());
    });
    return true;
  }();
  (void)registered;
  return path;
}

/// A broken invariant: prints it and aborts (libFuzzer saves the input as a crash).
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}
inline void fuzz_check(bool ok, const char* what) {
  if (!ok) fail(what);
}

}  // namespace bb::fuzz
