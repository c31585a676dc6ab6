// write_file_atomically: the new text whole, the old file left as it was when
// the write cannot happen, and no temporary file left behind.
#include "balancebot/core/atomic_file.hpp"
#include "balancebot/core/test_files.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bb {
namespace {

namespace fs = std::filesystem;

/// An empty folder of the test's own.
fs::path fresh_dir(const char* name) {
  const fs::path dir = fs::path(test_temp_dir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(AtomicFile, ReplacesTheFileWholeAndLeavesNoTemporary) {
  const fs::path dir = fresh_dir("atomic_file_replace");
  const fs::path p = dir / "summary.json";
  write_file_atomically(p.string(), "old\n");
  write_file_atomically(p.string(), std::string(100000, 'x'));
  EXPECT_EQ(file_bytes(p), std::string(100000, 'x'));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(AtomicFile, AFailedWriteLeavesTheOldFileAsItWas) {
  const fs::path dir = fresh_dir("atomic_file_fail");
  const fs::path p = dir / "report.html";
  write_file_atomically(p.string(), "the old report");
  // The target is a folder: the rename fails after the temporary file is written.
  const fs::path d = dir / "a_folder";
  fs::create_directories(d / "inside");
  try {
    write_file_atomically(d.string(), "new");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + d.string() + ": renaming"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(d));
  // A folder that does not exist: nothing to create in.
  EXPECT_THROW(write_file_atomically((dir / "no" / "such" / "file").string(), "x"), std::runtime_error);
  EXPECT_EQ(file_bytes(p), "the old report");
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary left
}

}  // namespace
}  // namespace bb
