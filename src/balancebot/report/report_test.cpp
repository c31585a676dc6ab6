#include "balancebot/report/report.hpp"

#include "balancebot/analysis/run_targets.hpp"

#include <gtest/gtest.h>

#include "balancebot/report/report_input.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <utility>

namespace bb {
namespace {

std::string b64_decode(const std::string& s) {
  std::string out;
  int val = 0, bits = -8;
  for (const char c : s) {
    const char* p = std::strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/", c);
    if (c == '=' || !p) break;
    val = (val << 6) + static_cast<int>(p - "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/");
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

TEST(Report, Base64MatchesRfc4648TestVectors) {
  // RFC 4648 section 10: each input and its encoding.
  const std::pair<const char*, const char*> vectors[] = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"},
  };
  for (const auto& [in, out] : vectors) EXPECT_EQ(base64_encode(in), out) << "'" << in << "'";
}

ReportRun sample_run() {
  ReportRun run;
  run.label = "r1";
  run.summary = {{"scenario", "step"}, {"note", "</script><script>alert(1)</script>"}};
  run.config_source = "test";
  for (const auto& c : kTelemetryColumns) run.log.columns.emplace_back(c.name);
  for (int i = 0; i < 100; ++i) {
    TelemetryRow r;
    r.t = 0.01 * i;
    r.theta = std::sin(0.1 * i);
    run.log.rows.push_back(r);
  }
  return run;
}

TEST(Report, PageIsSelfContainedAndCarriesTheData) {
  const std::string html = render_report_html({sample_run()}, "title");
  // no placeholder left, no external resource
  EXPECT_EQ(html.find("/*@BB_"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((src|href)\s*=\s*["']?(https?:)?//)")));
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("uPlot"), std::string::npos);
  EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
  // the summary text cannot close the data element early
  EXPECT_EQ(html.find("</script><script>alert"), std::string::npos);
  EXPECT_NE(html.find("<\\/script>"), std::string::npos);
  // theta's column decodes back to the float32 values, t to the float64 ones
  const std::smatch m = [&] {
    std::smatch mm;
    std::regex_search(html, mm, std::regex("\"theta\":\"([A-Za-z0-9+/=]{100,})\""));
    return mm;
  }();
  ASSERT_EQ(m.size(), 2u);
  const std::string bytes = b64_decode(m[1].str());
  ASSERT_EQ(bytes.size(), 100 * sizeof(float));
  float v = 0;
  std::memcpy(&v, bytes.data() + 37 * sizeof(float), sizeof v);
  EXPECT_EQ(v, static_cast<float>(std::sin(3.7)));
  // columns without any value are left out of the page
  EXPECT_FALSE(std::regex_search(html, std::regex("\"psi\":\"[A-Za-z0-9+/=]{100,}\"")));
}

/// The data the page carries (script#bb-data).
nlohmann::json page_data(const std::string& html) {
  const std::string open = "<script id=\"bb-data\" type=\"application/json\">";
  const auto a = html.find(open);
  const auto b = html.find("</script>", a);
  if (a == std::string::npos || b == std::string::npos) return nullptr;
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// The columns' base64 is spliced into the page past the JSON dump (a marker
// in the document for each): a user's text that spells a marker must neither
// take a column's place nor lose its own text.
TEST(Report, AUsersTextThatSpellsAColumnsMarkerLeavesThePageWhole) {
  for (const std::string& fake : {std::string("\001bb-blob 0"), std::string("\001bb-blob 99"), std::string("\001bb-blob x")}) {
    ReportRun run = sample_run();
    run.label = fake;
    run.summary["note"] = fake;
    const nlohmann::json data = page_data(render_report_html({run}, "t"));
    ASSERT_TRUE(data.is_object()) << "no page data";
    EXPECT_EQ(data["runs"][0]["label"], fake);
    EXPECT_EQ(data["runs"][0]["summary"]["note"], fake);
    const std::string bytes = b64_decode(data["runs"][0]["data"]["theta"].get<std::string>());
    ASSERT_EQ(bytes.size(), 100 * sizeof(float));
    float v = 0;
    std::memcpy(&v, bytes.data() + 37 * sizeof(float), sizeof v);
    EXPECT_EQ(v, static_cast<float>(std::sin(3.7)));
  }
  // and the page of a run without one is the same whichever way it is made
  EXPECT_EQ(page_data(render_report_html({sample_run()}, "t"))["runs"][0]["data"]["theta"].get<std::string>().size(),
            base64_encode(std::string(100 * sizeof(float), '\0')).size());
}

TEST(Report, TheHeadlinesVerdictIsTheRunsVerdict) {
  // A square that completed but went 62 mm off its line: the headline's checks
  // are run_verdict's (the sweep's success), the cross-track one failed.
  ReportRun run = sample_run();
  run.summary = {{"scenario", "square"},
                 {"fell", false},
                 {"safety", {{"armed_at_end", true}}},
                 {"square", {{"completed", true}}},
                 {"path", {{"max_cross_track_m", 0.062}}},
                 {"end_error", {{"distance_m", 0.01}}}};
  ReportRun other = sample_run();
  other.label = "balance";
  other.summary = {{"fell", false}, {"max_displacement_m", 0.01}, {"max_abs_theta_rad", 0.02}};  // named by its label
  const nlohmann::json data = page_data(render_report_html({run, other}, "t"));
  ASSERT_TRUE(data.is_object());
  ASSERT_EQ(data["runs"].size(), 2u);
  EXPECT_EQ(data["runs"][0]["verdict"], run_verdict_json(run_verdict(run.summary)));
  EXPECT_EQ(data["runs"][0]["verdict"]["pass"], false);
  EXPECT_EQ(data["runs"][0]["verdict"]["failed_targets"], nlohmann::json({"path.max_cross_track_m"}));
  EXPECT_EQ(data["runs"][1]["verdict"], run_verdict_json(run_verdict(other.summary, "balance")));
  EXPECT_EQ(data["runs"][1]["verdict"]["pass"], true);
  EXPECT_EQ(data["runs"][1]["verdict"]["checks"].size(), 3u);  // fell and the balance targets
}

}  // namespace

/// A run folder holding a telemetry.csv of `rows` rows: theta 0 but for one
/// spike of 0.5 at row `spike`; t of row `bad_row` is `bad_t` when given.
struct LongRunDir {
  std::filesystem::path dir;
  LongRunDir(int rows, int spike, int bad_row = -1, const char* bad_t = "") {
    dir = std::filesystem::path(::testing::TempDir()) / ("report_thin_" + std::to_string(rows) + "_" + std::to_string(bad_row));
    std::filesystem::create_directories(dir);
    std::ofstream out(dir / "telemetry.csv");
    out << "t,theta,armed\n";
    for (int i = 0; i < rows; ++i) {
      if (i == bad_row) {
        out << bad_t;
      } else {
        out << 0.01 * i;
      }
      out << "," << (i == spike ? 0.5 : 0.0) << ",1\n";
    }
  }
  ~LongRunDir() { std::filesystem::remove_all(dir); }
  LongRunDir(const LongRunDir&) = delete;
  LongRunDir& operator=(const LongRunDir&) = delete;
};

TEST(Report, ALongLogIsThinnedToTheLimitKeepingEveryExcursion) {
  const LongRunDir d(1001, 777);
  const ReportRun run = load_report_run(d.dir.string(), Config{}, "seed", 100);
  EXPECT_EQ(run.file_rows, 1001u);
  EXPECT_EQ(run.thinned_every, 21u);  // ceil(2 * 1001 / 100)
  EXPECT_LE(run.log.rows.size(), 100u);
  EXPECT_EQ(run.log.rows.size(), 96u);  // 47 whole buckets, two rows each, and the last 14 rows as two
  double peak = 0.0;
  for (std::size_t i = 0; i < run.log.rows.size(); ++i) {
    peak = std::max(peak, run.log.rows[i].theta);
    if (i > 0) {
      EXPECT_GT(run.log.rows[i].t, run.log.rows[i - 1].t) << i;
    }
  }
  EXPECT_EQ(peak, 0.5);  // the one-row spike survives thinning 21:2
  EXPECT_DOUBLE_EQ(run.log.rows.front().t, 0.0);
  EXPECT_DOUBLE_EQ(run.log.rows.back().t, 10.0);  // the last row's time
  EXPECT_NE(render_report_html({run}, "thin").find("1001 rows of telemetry shown as 96"), std::string::npos);
}

TEST(Report, ALogWithinTheLimitIsReadWhole) {
  const LongRunDir d(100, 50);
  const ReportRun run = load_report_run(d.dir.string(), Config{}, "seed", 100);
  EXPECT_EQ(run.file_rows, 100u);
  EXPECT_EQ(run.thinned_every, 1u);
  EXPECT_EQ(run.log.rows.size(), 100u);
}

TEST(Report, AThinnedLogsBadTimeIsRefusedAtItsLineInTheFile) {
  const LongRunDir d(1001, 5, 600, "1e300");
  try {
    (void)load_report_run(d.dir.string(), Config{}, "seed", 100);
    FAIL() << "accepted";
  } catch (const ReportInputError& e) {
    EXPECT_NE(std::string(e.what()).find("telemetry.csv:602: row 601, column t: 1e+300 s is absurd"), std::string::npos) << e.what();
  }
}

}  // namespace bb
