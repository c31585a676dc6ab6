// The service's run folders: their names, a unique name for two runs armed in
// the same second, and the rotation that keeps the newest N and nothing else.
#include "balancebot/onboard/service.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <utility>

namespace bb {
namespace {

namespace fs = std::filesystem;

struct RunsDir {
  RunsDir() : dir(fs::temp_directory_path() / ("bb-service-runs-" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~RunsDir() { fs::remove_all(dir); }
  void make(const std::string& name) const {
    fs::create_directories(dir / name);
    std::ofstream(dir / name / "summary.json") << "{}\n";
  }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
  }
  fs::path dir;
};

TEST(ServiceRuns, FolderNames) {
  // Each name, and whether it is a run's folder.
  const std::pair<const char*, bool> names[] = {
      {"20261225-093012", true},
      {"20261225-093012-2", true},
      {"20261225-093012-", false},
      {"20261225_093012", false},
      {"2026122-0930121", false},
      {".incoming-12", false},
      {"20261225-093012-x", false},
      {"20261225-093012-123456789", true},
      {"20261225-093012-99999999999999999999", false},  // std::stol would throw
  };
  for (const auto& [name, is_run] : names) EXPECT_EQ(is_run_folder_name(name), is_run) << name;
}

TEST(ServiceRuns, UniqueInTheSameSecond) {
  RunsDir d;
  EXPECT_EQ(unique_run_folder(d.dir.string(), "20261225-093012"), (d.dir / "20261225-093012").string());
  d.make("20261225-093012");
  EXPECT_EQ(unique_run_folder(d.dir.string(), "20261225-093012"), (d.dir / "20261225-093012-2").string());
  d.make("20261225-093012-2");
  EXPECT_EQ(unique_run_folder(d.dir.string(), "20261225-093012"), (d.dir / "20261225-093012-3").string());
}

TEST(ServiceRuns, RotationKeepsTheNewestN) {
  RunsDir d;
  for (const char* n : {"20261224-235959", "20261225-093012", "20261225-093012-2", "20261225-093012-10", "20261225-100000"}) d.make(n);
  d.make(".incoming-42");
  d.make("notes");
  d.make("20261225-093012-99999999999999999999");  // not a run's: left alone, and no std::stol overflow
  const std::vector<std::string> removed = rotate_runs(d.dir.string(), 3);
  EXPECT_EQ(removed, (std::vector<std::string>{"20261224-235959", "20261225-093012"}));
  EXPECT_EQ(d.names(), (std::vector<std::string>{".incoming-42", "20261225-093012-10", "20261225-093012-2", "20261225-093012-99999999999999999999",
                                                 "20261225-100000", "notes"}));
  EXPECT_TRUE(rotate_runs(d.dir.string(), 3).empty());
  EXPECT_EQ(rotate_runs(d.dir.string(), 1), (std::vector<std::string>{"20261225-093012-2", "20261225-093012-10"}));
}

}  // namespace
}  // namespace bb
