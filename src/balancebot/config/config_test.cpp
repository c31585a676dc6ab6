/// One test per kind of bad configuration (issue 2, item 2): each checks that the message
/// names the key and the reason, and the file and line where a file is involved.
#include "balancebot/config/config.hpp"
#include "balancebot/core/test_line_edit.hpp"
#include "balancebot/core/test_temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#define BB_CONFIG_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BB_CONFIG_TEST_ASAN 1
#endif
#endif
#ifdef BB_CONFIG_TEST_ASAN
#include <sanitizer/allocator_interface.h>
#else
#include <malloc.h>
#endif

namespace bb {
namespace {

/// The issues of a load that must fail.
std::vector<ConfigIssue> issues_of(const std::function<void()>& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    EXPECT_FALSE(e.issues().empty());
    return e.issues();
  }
  ADD_FAILURE() << "the configuration was accepted";
  return {};
}

std::vector<ConfigIssue> set_issues(const std::string& override_text) {
  return issues_of([&] { (void)load_config("", {override_text}); });
}

std::vector<ConfigIssue> text_issues(const std::string& yaml) {
  return issues_of([&] { (void)load_config_text(yaml, "robot.yaml"); });
}

/// The seed robot's YAML with the line holding `needle` replaced by `replacement` (or removed).
std::string seed_with(const std::string& needle, const std::string& replacement, int* line_out = nullptr) {
  const LineEdit e = replace_line(dump_config_yaml(Config{}), needle, replacement);
  EXPECT_TRUE(e.found) << needle;
  if (line_out) *line_out = e.line;
  return e.text;
}

/// Exactly one issue, on `key`, whose reason contains `reason`.
void expect_one(const std::vector<ConfigIssue>& issues, const std::string& key, const std::string& reason) {
  ASSERT_EQ(issues.size(), 1u) << (issues.empty() ? "" : issues[0].str());
  EXPECT_EQ(issues[0].key, key) << issues[0].str();
  EXPECT_NE(issues[0].reason.find(reason), std::string::npos) << issues[0].str();
  // The full message carries both as well.
  EXPECT_NE(issues[0].str().find(key), std::string::npos);
}

TEST(ConfigErrors, UnknownKeyInAFileNamesFileLineAndKey) {
  int line = 0;
  const std::string yaml = seed_with("wheel_mass_kg:", "  wheel_mass_kg: 0.022\n  wheel_colour: red", &line);
  const auto issues = text_issues(yaml);
  expect_one(issues, "robot.wheel_colour", "unknown key");
  EXPECT_EQ(issues[0].source, "robot.yaml");
  EXPECT_EQ(issues[0].line, line + 1);
  EXPECT_NE(issues[0].str().find("robot.yaml:" + std::to_string(line + 1) + ":"), std::string::npos) << issues[0].str();
}

TEST(ConfigErrors, AKeyGivenTwiceIsRefusedWithBothLines) {
  int line = 0;
  const std::string yaml = seed_with("body_mass_kg:", "  body_mass_kg: 1.062\n  body_mass_kg: 2.0", &line);
  const auto issues = text_issues(yaml);
  expect_one(issues, "robot.body_mass_kg", "given twice (first at line " + std::to_string(line) + ")");
  EXPECT_EQ(issues[0].line, line + 1);
}

TEST(ConfigErrors, ATabInTheIndentationIsNamed) {
  int line = 0;
  const std::string yaml = seed_with("body_mass_kg:", "\tbody_mass_kg: 1.062", &line);
  const auto issues = text_issues(yaml);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].line, line);
  EXPECT_EQ(issues[0].column, 1);
  EXPECT_NE(issues[0].reason.find("a tab in the indentation"), std::string::npos) << issues[0].str();
}

TEST(ConfigErrors, ADirectoryGivenAsTheFileIsNamedAsADirectory) {
  const auto issues = issues_of([] { (void)load_config(test_temp_dir(), {}); });
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_NE(issues[0].reason.find("is a directory, not a file"), std::string::npos) << issues[0].str();
}

TEST(ConfigErrors, AMisspeltKeyGetsTheClosestKnownOne) {
  const auto issues = set_issues("robot.body_mas_kg=1");
  expect_one(issues, "robot.body_mas_kg", "did you mean 'body_mass_kg'?");
}

/// Every numeric key of the configuration with its unit and range.
class RangeCollector {
 public:
  struct Key {
    std::string name, unit;
    Range range;
  };
  void num(const char* key, const double&, const char* unit, Range r, const char*) { keys.push_back({prefix_ + key, unit, r}); }
  void integer(const char* key, const int&, const char* unit, Range r, const char*) { keys.push_back({prefix_ + key, unit, r}); }
  void flag(const char*, const bool&, const char*) {}
  void text(const char*, const std::string&, const char*) {}
  template <class E>
  void choice(const char*, const E&, ChoiceList<E>, const char*) {}
  template <int N>
  void matrix(const char*, const Eigen::Matrix<double, N, N>&, const char*, const char*) {}
  template <class S>
  void section(const char* key, S& s, const char*, Presence = Presence::required) {
    const std::string saved = prefix_;
    prefix_ += std::string(key) + ".";
    s.visit(*this);
    prefix_ = saved;
  }
  std::vector<Key> keys;

 private:
  std::string prefix_;
};

TEST(ConfigRanges, EveryTimeKeyIsBoundedSoItsTickCountFitsAnInt) {
  RangeCollector c;
  Config cfg;
  cfg.visit(c);
  int times = 0;
  for (const auto& k : c.keys) {
    // A derivative gain kd is in seconds too, but it is a gain: design's verdict checks it.
    if (k.unit != "s" || k.name.ends_with(".kd")) continue;
    ++times;
    EXPECT_LE(k.range.hi, kMaxConfiguredTimeS) << k.name << " is " << k.range.describe();
  }
  EXPECT_GT(times, 20);
  // 1e9 s at 100 Hz is 1e11 ticks: an int cast made it a few, a timeout that fired at once.
  expect_one(set_issues("safety.motor_persist_s=1e9"), "safety.motor_persist_s", "must be in (0, 3600]");
  expect_one(set_issues("estimation.bias_time_s=1e300"), "estimation.bias_time_s", "must be in (0, 3600]");
}

TEST(ConfigErrors, UnknownKeyWithSet) {
  const auto issues = set_issues("robot.foo=1");
  expect_one(issues, "robot.foo", "unknown key");
  EXPECT_EQ(issues[0].source, "--set robot.foo=1");
}

TEST(ConfigErrors, MissingKey) {
  const auto issues = text_issues(seed_with("body_mass_kg:", ""));
  expect_one(issues, "robot.body_mass_kg", "missing key");
  EXPECT_GT(issues[0].line, 0);
}

TEST(ConfigErrors, WrongType) {
  int line = 0;
  const auto issues = text_issues(seed_with("body_mass_kg:", "  body_mass_kg: heavy", &line));
  expect_one(issues, "robot.body_mass_kg", "expected a number");
  EXPECT_EQ(issues[0].line, line);
  expect_one(set_issues("robot=3"), "robot", "expected a section");
  expect_one(set_issues("motors.left.motor_polarity=0.5"), "motors.left.motor_polarity", "expected an integer");
  expect_one(set_issues("control.controller=fast"), "control.controller", "must be one of pid, lqr");
  expect_one(set_issues("control.lqr.q=abc"), "control.lqr.q", "expected a list of 4 numbers");
}

TEST(ConfigErrors, NonFinite) {
  expect_one(set_issues("control.dt_s=.nan"), "control.dt_s", "finite");
  expect_one(set_issues("robot.body_mass_kg=.inf"), "robot.body_mass_kg", "finite");
  expect_one(set_issues("robot.body_mass_kg=1e400"), "robot.body_mass_kg", "finite");
  expect_one(set_issues("control.lqr.q=[1,.nan,1,1]"), "control.lqr.q", "finite");
  int line = 0;
  const auto issues = text_issues(seed_with("com_height_m:", "  com_height_m: -.inf", &line));
  expect_one(issues, "robot.com_height_m", "finite");
  EXPECT_EQ(issues[0].line, line);
}

TEST(ConfigErrors, MassOutOfRange) {
  expect_one(set_issues("robot.body_mass_kg=0"), "robot.body_mass_kg", "must be > 0, got 0");
  expect_one(set_issues("robot.wheel_mass_kg=-0.1"), "robot.wheel_mass_kg", "must be >= 0");
}

TEST(ConfigErrors, LengthOutOfRange) {
  expect_one(set_issues("robot.wheel_radius_m=0"), "robot.wheel_radius_m", "must be > 0");
  expect_one(set_issues("robot.com_height_m=-1"), "robot.com_height_m", "must be > 0, got -1");
  expect_one(set_issues("robot.baseline_m=0"), "robot.baseline_m", "must be > 0");
}

TEST(ConfigErrors, ResistanceOutOfRange) {
  expect_one(set_issues("motors.left.resistance_ohm=0"), "motors.left.resistance_ohm", "must be > 0, got 0");
  expect_one(set_issues("motors.right.resistance_ohm=-5.9"), "motors.right.resistance_ohm", "must be > 0");
}

TEST(ConfigErrors, DtOutOfRange) {
  expect_one(set_issues("control.dt_s=0"), "control.dt_s", "must be in (0, 1], got 0");
  expect_one(set_issues("control.dt_s=-0.01"), "control.dt_s", "must be in (0, 1]");
  // dt larger than twice a derivative filter constant makes that filter unstable
  // (0.2 s: above twice every seed filter constant, 0.02-0.05 s; other rules,
  // such as safety.sensor_timeout_s >= dt, may add their own issues).
  const auto issues = set_issues("control.dt_s=0.2");
  std::size_t filters = 0;
  for (const auto& i : issues) filters += i.reason.find("at least dt/2") != std::string::npos ? 1 : 0;
  EXPECT_EQ(filters, 3u);
}

TEST(ConfigErrors, QNotPositiveSemiDefinite) {
  expect_one(set_issues("control.lqr.q=[1,-1,1,1]"), "control.lqr.q", "positive semi-definite");
  // Symmetric with a negative eigenvalue although every diagonal entry is positive.
  expect_one(set_issues("control.lqr.q=[[1,2,0,0],[2,1,0,0],[0,0,1,0],[0,0,0,1]]"), "control.lqr.q", "positive semi-definite");
}

TEST(ConfigErrors, QNotSymmetric) {
  expect_one(set_issues("control.lqr.q=[[1,0.5,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"), "control.lqr.q", "symmetric");
}

TEST(ConfigErrors, RNotPositive) {
  expect_one(set_issues("control.lqr.r=0"), "control.lqr.r", "must be > 0, got 0");
  expect_one(set_issues("control.lqr.r=-500"), "control.lqr.r", "must be > 0");
}

TEST(ConfigErrors, MalformedYamlNamesFileAndLine) {
  const auto issues = text_issues("robot:\n  body_mass_kg: [1\n");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].source, "robot.yaml");
  EXPECT_GT(issues[0].line, 0);
  EXPECT_NE(issues[0].reason.find("malformed YAML"), std::string::npos) << issues[0].str();
  // A malformed --set value names the key.
  expect_one(set_issues("control.dt_s=[1"), "control.dt_s", "not valid YAML");
}

TEST(ConfigErrors, MissingFile) {
  const std::string path = "/nonexistent/dir/robot.yaml";
  const auto issues = issues_of([&] { (void)load_config(path); });
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].source, path);
  EXPECT_NE(issues[0].reason.find("cannot be opened (No such file or directory)"), std::string::npos) << issues[0].str();
  EXPECT_NE(issues[0].str().find(path), std::string::npos);
}

TEST(ConfigErrors, BadSetSyntax) {
  for (const std::string bad : {"nodot", "=3"}) {
    const auto issues = set_issues(bad);
    ASSERT_EQ(issues.size(), 1u) << bad;
    EXPECT_NE(issues[0].reason.find("expected key.path=value"), std::string::npos) << issues[0].str();
    EXPECT_EQ(issues[0].source, "--set " + bad);
  }
  expect_one(set_issues("robot.=1"), "robot.", "empty part");
  expect_one(set_issues("robot.body_mass_kg="), "robot.body_mass_kg", "no value");
}

TEST(ConfigErrors, EveryProblemIsListed) {
  const auto issues = issues_of([] { (void)load_config("", {"robot.foo=1", "control.dt_s=-1", "control.lqr.r=0"}); });
  EXPECT_EQ(issues.size(), 3u);
}

TEST(Config, SeedFileLoadsAndEqualsTheBuiltInDefault) {
  const Config c = load_config(std::string(BB_SOURCE_DIR) + "/config/seed.yaml");
  EXPECT_EQ(dump_config_yaml(c), dump_config_yaml(Config{}));
  const Config o = load_config("", {"control.lqr.q=[1,2,3,4]", "control.dt_s=0.02"});
  EXPECT_EQ(o.control.lqr.q(2, 2), 3.0);
  EXPECT_EQ(o.control.dt_s, 0.02);
}

TEST(Config, OdometrySectionLoadsAndIsChecked) {
  const Config c = load_config("", {"odometry.left_wheel_radius_m=0.0405", "odometry.baseline_m=0.21", "odometry.model=gyro"});
  EXPECT_EQ(c.odometry.left_wheel_radius_m, 0.0405);
  EXPECT_EQ(c.odometry.baseline_m, 0.21);
  EXPECT_EQ(c.odometry.model, OdometryModel::gyro);
  EXPECT_THROW(load_config("", {"odometry.baseline_m=-1"}), ConfigError);
  EXPECT_THROW(load_config("", {"odometry.model=kalman"}), ConfigError);
}

// Heap bytes in use (under ASan, the sanitizer allocator's own count).
std::size_t heap_in_use() {
#ifdef BB_CONFIG_TEST_ASAN
  return __sanitizer_get_current_allocated_bytes();
#else
  return mallinfo2().uordblks;
#endif
}

TEST(ConfigLoad, IssuesOfOverridesAloneAreTheSameLoadedAgain) {
  // The issues of --set overrides name the override, not a line: they come
  // from the cached tree without parsing the text again, and are the same
  // whether or not the text was parsed before.
  const std::string yaml = dump_config_yaml(Config{}) + "# a text not loaded before\n";
  const std::vector<std::string> sets = {"robot.foo=1", "control.dt_s=-1", "control.lqr.r=[1"};
  const auto first = issues_of([&] { (void)load_config_text(yaml, "robot.yaml", sets); });
  const auto again = issues_of([&] { (void)load_config_text(yaml, "robot.yaml", sets); });
  ASSERT_EQ(first.size(), 3u);
  ASSERT_EQ(again.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    EXPECT_EQ(again[i].str(), first[i].str());
    EXPECT_TRUE(first[i].source.starts_with("--set ")) << first[i].str();
    EXPECT_EQ(first[i].line, 0) << first[i].str();
  }
}

TEST(ConfigLoad, AFileIssueBesideAnOverrideIssueKeepsItsLine) {
  // With an override's issue, an issue of the text itself still names its line.
  int line = 0;
  const std::string yaml = seed_with("wheel_mass_kg:", "  wheel_mass_kg: 0.022\n  wheel_colour: red", &line);
  const auto issues = issues_of([&] { (void)load_config_text(yaml, "robot.yaml", {"control.dt_s=-1"}); });
  ASSERT_EQ(issues.size(), 2u);
  bool file_issue = false;
  for (const ConfigIssue& i : issues) {
    if (i.key != "robot.wheel_colour") continue;
    file_issue = true;
    EXPECT_EQ(i.source, "robot.yaml");
    EXPECT_EQ(i.line, line + 1) << i.str();
  }
  EXPECT_TRUE(file_issue);
}

TEST(ConfigLoad, CacheKeepsNoDocumentItEvicted) {
  // Loading many different configuration texts must not keep their parsed
  // documents: the parse cache holds the last four. (It once kept every one,
  // about 180 kB each: evicting by vector::erase move-assigned the YAML nodes,
  // which merges their documents' memory.)
  const std::string base = dump_config_yaml(Config{});
  auto load = [&](int i) { (void)load_config_text(base + "# " + std::to_string(i) + "\n", "<test>"); };
  for (int i = 0; i < 16; ++i) load(i);  // fill the caches
  const std::size_t before = heap_in_use();
  for (int i = 16; i < 216; ++i) load(i);
  const std::size_t after = heap_in_use();
  const double grown_mb = (static_cast<double>(after) - static_cast<double>(before)) / 1e6;
  EXPECT_LT(grown_mb, 4.0) << "200 distinct configurations kept " << grown_mb << " MB";
}

}  // namespace


namespace {

/// What loading gives: the configuration as YAML, or the error's text.
std::string outcome(const std::function<Config()>& load) {
  try {
    return "ok\n" + dump_config_yaml(load());
  } catch (const ConfigError& e) {
    return std::string("error\n") + e.what();
  }
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace

TEST(ConfigOverrides, AppliedToTheLoadedConfigurationTheyGiveWhatTheWholeLoadGives) {
  // --set overrides are applied to the text's loaded configuration (the fast
  // path: their own keys only), falling back to the whole load for anything it
  // cannot take exactly. Every case must come out as the whole load's: the same
  // configuration, or the same error, word for word. The cases: the tricky
  // ones by hand, and every input of the `set` fuzz target's corpus (one
  // override a line, as the target reads them).
  std::vector<std::vector<std::string>> cases = {
      {"control.controller=lqr"},
      {"robot.body_mass_kg=1.2", "robot.body_mass_kg=1.3"},
      {"robot={body_mass_kg: 1}"},
      {"odometry={}"},
      {"robot.body_mass_kg.x=1"},
      {"robot.body_mas_kg=1"},
      {"nosuchsection.x=1"},
      {"robot=5"},
      {"control.lqr.q=[1,2,3,4]"},
      {"control.lqr.q=[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,-1]]"},
      {"control.lqr.q=[1,2,3]"},
      {"safety.battery_min_v=20"},
      {"safety.battery_max_v=4"},
      {"control.dt_s=0.5"},
      {"control.lqr.q.x=1"},
      {"robot.nosuch.x=1", "robot.body_mass_kg=-1"},
      {"robot.body_mass_kg=-1", "nosuch=1", "control.controller=pd"},
      {"safety.battery_min_v=9", "safety.battery_low_v=9.5"},
      {"motors.left.motor_polarity=0"},
      {"control.pid.theta.kp=1e400"},
      {"robot.body_mass_kg=yes"},
      {"control.controller=[lqr]"},
      {"control.controller=lqr", "=3"},
      {"robot."},
      {"robot.body_mass_kg="},
      {"robot.body_mass_kg=[1"},
      {"robot.wheel_inertia_kgm2=1"},
      {"control.pid.theta.tf_s=0.0001"},
  };
  for (const auto& entry : std::filesystem::directory_iterator(std::string(BB_SOURCE_DIR) + "/fuzz/corpus/set")) {
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    cases.push_back(lines_of(text.str()));
  }
  ASSERT_GT(cases.size(), 25u);
  const std::string seed = dump_config_yaml(Config{});
  std::ifstream seed_file(std::string(BB_SOURCE_DIR) + "/config/seed.yaml");
  std::stringstream seed_yaml;
  seed_yaml << seed_file.rdbuf();
  int accepted = 0, refused = 0;
  for (const auto& named : {std::pair{seed, std::string("<seed>")}, std::pair{seed_yaml.str(), std::string("seed.yaml")}}) {
    const std::string& text = named.first;  // not a structured binding: clang's lambdas cannot capture one
    const std::string& source = named.second;
    for (const auto& overrides : cases) {
      std::string what;
      for (const auto& o : overrides) what += " --set " + o;
      const std::string fast = outcome([&] { return load_config_text(text, source, overrides); });
      const std::string whole = outcome([&] { return detail::load_config_text_whole(text, source, overrides); });
      EXPECT_EQ(fast, whole) << source << what;
      ++(fast.rfind("ok", 0) == 0 ? accepted : refused);
    }
  }
  EXPECT_GT(accepted, 10);
  EXPECT_GT(refused, 10);
}

}  // namespace bb
