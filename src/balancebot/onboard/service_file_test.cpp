// The service file (docs/service.md): defaults, every key read, and each
// mistake named with file, line, key and reason before anything runs.
#include "balancebot/onboard/service_file.hpp"
#include "balancebot/core/test_thrown.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace bb {
namespace {

std::string service_error_of(const std::string& text) {
  return what_thrown<ServiceFileError>([&] { (void)parse_service_file(text, "service.yaml"); });
}

TEST(ServiceFile, DefaultsWithOnlyTheConfiguration) {
  const ServiceFile s = parse_service_file("config: /etc/balancebot/robot.yaml\n", "service.yaml");
  EXPECT_EQ(s.config, "/etc/balancebot/robot.yaml");
  EXPECT_EQ(s.board, "auto");
  EXPECT_EQ(s.missions, (std::vector<std::string>{"balance", "square", "rc"}));
  EXPECT_EQ(s.runs_dir, "/var/lib/balancebot/runs");
  EXPECT_EQ(s.keep_runs, 20);
  EXPECT_EQ(s.square.side_m, 1.0);
  EXPECT_EQ(s.square.laps, 1);
  EXPECT_EQ(s.square.direction, ServiceDirection::ccw);
  EXPECT_TRUE(s.rc_calibration.empty());
}

TEST(ServiceFile, EveryKeyRead) {
  const ServiceFile s = parse_service_file(
      "config: robot.yaml\nboard: bbblue-5x\nmissions: [square, balance]\nruns_dir: /tmp/runs\nkeep_runs: 3\n"
      "square: {side_m: 0.5, laps: 2, direction: cw}\nrc_calibration: rc.yaml\n",
      "service.yaml");
  EXPECT_EQ(s.board, "bbblue-5x");
  EXPECT_EQ(s.missions, (std::vector<std::string>{"square", "balance"}));
  EXPECT_EQ(s.runs_dir, "/tmp/runs");
  EXPECT_EQ(s.keep_runs, 3);
  EXPECT_EQ(s.square.side_m, 0.5);
  EXPECT_EQ(s.square.laps, 2);
  EXPECT_EQ(s.square.direction, ServiceDirection::cw);
  EXPECT_EQ(s.rc_calibration, "rc.yaml");
}

TEST(ServiceFile, MistakesNamedWithLineAndKey) {
  EXPECT_NE(service_error_of("board: auto\n").find("service.yaml:1:1: config: missing key"), std::string::npos) << service_error_of("board: auto\n");
  const std::string typo = service_error_of("config: r.yaml\nkeep_run: 3\n");
  EXPECT_NE(typo.find("service.yaml:2:1: keep_run: unknown key; did you mean 'keep_runs'?"), std::string::npos) << typo;
  const std::string range = service_error_of("config: r.yaml\nkeep_runs: 0\n");
  EXPECT_NE(range.find("service.yaml:2:12: keep_runs: must be in [1, 10000], got 0"), std::string::npos) << range;
  const std::string mission = service_error_of("config: r.yaml\nmissions: [balance, sqare]\n");
  EXPECT_NE(mission.find("service.yaml:2:21: missions: must be balance, square or rc, got 'sqare'"), std::string::npos) << mission;
  EXPECT_NE(service_error_of("config: r.yaml\nmissions: [balance, balance]\n").find("names balance twice"), std::string::npos);
  EXPECT_NE(service_error_of("config: r.yaml\nmissions: []\n").find("missions: expected a list"), std::string::npos);
  const std::string dup = service_error_of("config: a.yaml\nconfig: b.yaml\n");
  EXPECT_NE(dup.find("service.yaml:2:1: config: given twice (first at line 1)"), std::string::npos) << dup;
  EXPECT_NE(service_error_of("config: r.yaml\nsquare: {direction: up}\n").find("square.direction: must be one of ccw, cw, got 'up'"),
            std::string::npos);
  EXPECT_NE(service_error_of("config: ''\n").find("config: must not be empty"), std::string::npos) << service_error_of("config: ''\n");
  EXPECT_NE(service_error_of("").find("the file is empty"), std::string::npos);
  EXPECT_NE(service_error_of("config: [a\n").find("malformed YAML"), std::string::npos);
}

TEST(ServiceFile, RelativePathsBesideTheFile) {
  const auto dir = std::filesystem::temp_directory_path() / ("bb-service-file-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "service.yaml";
  std::ofstream(path) << "config: robot.yaml\nruns_dir: runs\nboard: boards/my.yaml\n";
  const ServiceFile s = load_service_file(path.string());
  EXPECT_EQ(s.config, (dir / "robot.yaml").string());
  EXPECT_EQ(s.runs_dir, (dir / "runs").string());
  EXPECT_EQ(s.board, (dir / "boards/my.yaml").string());
  std::filesystem::remove_all(dir);
  try {
    (void)load_service_file(path.string());
    FAIL() << "a missing file was read";
  } catch (const ServiceFileError& e) {
    EXPECT_NE(std::string(e.what()).find("the service file cannot be opened"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bb
