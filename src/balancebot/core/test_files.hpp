#pragma once
/// @file test_files.hpp
/// Tests only (GoogleTest): a file name of the running test's own, and a whole
/// file read back as bytes. Shared by the tests that write and read files, so
/// a unity build (many test files in one translation unit) sees each once.

#include "balancebot/core/test_temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace bb {

/// `name` in this process's temporary folder.
inline std::string test_temp_file(const std::string& name) { return test_temp_dir() + name; }

/// `name` in this process's temporary folder, prefixed by the running test's
/// suite and name: ctest runs the tests as processes in parallel, and two of
/// them writing one path raced (one read the other's half-written file).
inline std::string test_own_path(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return test_temp_dir() + info->test_suite_name() + "_" + info->name() + "_" + name;
}

/// The whole file at `path`, byte for byte ("" when it cannot be opened).
inline std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace bb
