#include "balancebot/config/plausibility.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace bb {
namespace {

TEST(Plausibility, TheSeedRobotGivesNoWarning) { EXPECT_TRUE(implausible_values(Config{}).empty()); }

TEST(Plausibility, AMassInGramsIsFlaggedWithTheUnitItProbablyWas) {
  Config c;
  c.robot.body_mass_kg = 1062.0;  // once accepted without a word
  const auto w = implausible_values(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].key, "robot.body_mass_kg");
  EXPECT_EQ(w[0].text,
            "robot.body_mass_kg = 1062 kg is far outside a balancing robot of this class (0.1 to 20 kg); in g it would be 1.062 kg");
}

TEST(Plausibility, OfTheUnitsThatFitTheOneNearestTheMiddleIsNamed) {
  Config c;
  c.robot.com_height_m = 14.0;  // both mm (0.014 m) and cm (0.14 m) fit; cm is the likelier
  const auto w = implausible_values(c);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].text.find("in cm it would be 0.14 m"), std::string::npos) << w[0].text;
}

TEST(Plausibility, ALoadedConfigurationWarnsOnceNamingTheSetThatGaveTheValue) {
  std::vector<std::pair<std::string, std::string>> got;
  set_config_warning_handler([&got](const std::string& where, const std::string& text) { got.emplace_back(where, text); });
  (void)load_config("", {"robot.body_mass_kg=1062"});
  set_config_warning_handler({});
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].first, "--set robot.body_mass_kg=1062");
  EXPECT_NE(got[0].second.find("in g it would be 1.062 kg"), std::string::npos);
}

}  // namespace
}  // namespace bb
