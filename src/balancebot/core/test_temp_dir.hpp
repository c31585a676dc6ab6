#pragma once
/// @file test_temp_dir.hpp
/// Tests only: temporary files and folders that do not outlive the test.
/// Each is made under std::filesystem::temp_directory_path() ($TMPDIR, else
/// /tmp) and removed with everything in it by a destructor, so a failed test
/// (gtest's assertions end the test, not the process) cleans up too. ctest
/// checks that the unit tests leave nothing behind (tests/temp_dir_empty.cmake).

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include <unistd.h>

namespace bb {

/// A fresh, empty folder (mkdtemp: a name no other process has), removed with
/// its contents when the object goes. Only by the process that made it: a
/// forked child that exits does not remove its parent's folder.
class ScopedTempDir {
 public:
  explicit ScopedTempDir(const std::string& prefix = "bb-test-") : owner_(::getpid()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("cannot make a temporary folder " + tmpl);
    path_ = tmpl;
  }
  ~ScopedTempDir() {
    if (::getpid() != owner_) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// `name` inside the folder.
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
  pid_t owner_;
};

/// This test process's own temporary folder, with a trailing '/' (a drop-in
/// for ::testing::TempDir(), which is shared by every process and never
/// emptied): made when first asked for, removed with everything in it when the
/// process exits. ctest runs each unit test in a process of its own.
inline const std::string& test_temp_dir() {
  static const ScopedTempDir dir("bb-unit-");
  static const std::string path = dir.path().string() + "/";
  return path;
}

}  // namespace bb
