// The mission input files of missions/input_files.hpp: the waypoint list and
// the RC script, read whole, their errors naming the file and the line.
#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/missions/input_files.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

namespace bb {
namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = test_temp_dir() + name;
  std::ofstream(path) << text;
  return path;
}

TEST(Waypoints, CsvWithHeaderCommentsAndHeadings) {
  const auto w = load_waypoints(write_temp("wp.csv", "x_m,y_m,heading_rad\n# a comment\n1, 0\n\n1,1,1.5708 # turn\n"));
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].x_m, 1.0);
  EXPECT_TRUE(std::isnan(w[0].heading_rad));
  EXPECT_EQ(w[1].heading_rad, 1.5708);
}

TEST(Waypoints, CsvErrorsNameTheLine) {
  try {
    load_waypoints(write_temp("bad.csv", "1,0\n2,x\n"));
    FAIL();
  } catch (const InputFileError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:2:"), std::string::npos) << e.what();
  }
  try {
    load_waypoints(write_temp("bad2.csv", "1,0\n1,2,3,4\n"));
    FAIL();
  } catch (const InputFileError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: expected 2 or 3 values"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_waypoints(write_temp("empty.csv", "# nothing\n")), InputFileError);
  EXPECT_THROW(load_waypoints("/nonexistent/wp.csv"), InputFileError);
  EXPECT_THROW(load_waypoints(write_temp("inf.csv", "1,inf\n")), InputFileError);
}

TEST(Waypoints, Yaml) {
  const auto w = load_waypoints(write_temp("wp.yaml", "- [1, 0]\n- {x: 1, y: 1, heading: 3.14}\n- [0, 1, 0]\n"));
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[1].heading_rad, 3.14);
  EXPECT_EQ(w[2].heading_rad, 0.0);
  try {
    load_waypoints(write_temp("bad.yaml", "- [1, 0]\n- {x: 1, z: 2}\n"));
    FAIL();
  } catch (const InputFileError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:2:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown key 'z'"), std::string::npos) << e.what();
  }
}

TEST(RcScript, ShortAndFullFormsAndTheLineInForce) {
  const auto script = load_rc_script(write_temp("rc.txt", "t,throttle,turn,arm\n0 0 0\n1.5, 0.5, -0.25, 1 # drive\n3 0 0 0 0 0 0 0\n"));
  ASSERT_EQ(script.size(), 3u);
  EXPECT_EQ(script[1].channels[kRcThrottle], 0.5);
  EXPECT_EQ(script[1].channels[kRcTurn], -0.25);
  EXPECT_EQ(script[1].channels[kRcArm], 1.0);
  EXPECT_TRUE(script[1].valid);
  EXPECT_FALSE(script[2].valid);  // the full form's last column: link lost
  EXPECT_EQ(rc_script_line_at(script, -0.1), nullptr);
  EXPECT_EQ(rc_script_line_at(script, 1.4999), &script[0]);
  EXPECT_EQ(rc_script_line_at(script, 1.5), &script[1]);
  EXPECT_EQ(rc_script_line_at(script, 99.0), &script[2]);
}

TEST(RcScript, ErrorsNameTheFileAndLine) {
  const auto what = [](const std::string& text) {
    try {
      (void)load_rc_script(write_temp("bad_rc.txt", text));
    } catch (const InputFileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(what("0 0 0\n1 x 0\n"), test_temp_dir() + "bad_rc.txt:2: 'x' is not a number");
  EXPECT_EQ(what("0 0 0\n0 0 0\n"), test_temp_dir() + "bad_rc.txt:2: times must increase");
  EXPECT_EQ(what("0 1.5 0\n"), test_temp_dir() + "bad_rc.txt:1: channel value 1.5 outside [-1, 1]");
  EXPECT_THROW((void)load_rc_script("/nonexistent/rc.txt"), InputFileError);
}

}  // namespace
}  // namespace bb
