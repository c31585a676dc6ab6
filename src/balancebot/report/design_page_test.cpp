#include "balancebot/report/design_page.hpp"
#include "balancebot/report/report.hpp"

#include <gtest/gtest.h>

#include <regex>

namespace bb {
namespace {

// The JSON inside <script id="bb-data" type="application/json">...</script>.
nlohmann::json embedded_data(const std::string& html) {
  const std::string open = "<script id=\"bb-data\" type=\"application/json\">";
  const auto a = html.find(open);
  if (a == std::string::npos) return nullptr;
  const auto b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(DesignPage, IsSelfContainedAndCarriesTheDesignData) {
  const ControllerConfig cfg;
  const DesignResult d = design(cfg);
  const DesignPlots p = design_plots(cfg, d);
  const std::string html = render_design_html(p, "design of </script> test");
  EXPECT_EQ(html.find("/*@BB_"), std::string::npos);
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((src|href)\s*=\s*["']?(https?:)?//)")));
  EXPECT_NE(html.find("Content-Security-Policy"), std::string::npos);
  EXPECT_NE(html.find("data-page=\"design\""), std::string::npos);
  const nlohmann::json doc = embedded_data(html);
  ASSERT_TRUE(doc.is_object());
  EXPECT_EQ(doc["title"], "design of </script> test");  // escaped as <\/ inside the element, the same text once parsed
  const nlohmann::json& j = doc["design"];
  ASSERT_EQ(j["loops"].size(), 3u);
  EXPECT_EQ(j["loops"][0]["key"], "pid_inner");
  EXPECT_EQ(j["loops"][0]["margins"]["phase_margin_deg"].get<double>(), *d.pid.inner.phase_margin_deg);
  EXPECT_EQ(j["loops"][0]["magnitude_db"].size(), p.omega_radps.size());
  EXPECT_EQ(j["locus"]["gains"][j["locus"]["design_index"].get<std::size_t>()].get<double>(), 1.0);
  EXPECT_EQ(j["pole_zero"]["lqr_closed_poles"].size(), 4u);
  EXPECT_EQ(j["step"]["t"].size(), j["step"]["pid"]["phi"].size());
}

TEST(DesignPage, LoopMarginsJsonIsNullWithoutACrossing) {
  LoopMargins m;
  m.phase_margin_deg = 40.0;
  m.gain_crossover_radps = 12.0;
  const nlohmann::json j = loop_margins_json(m);
  EXPECT_TRUE(j["gain_margin_db"].is_null());
  EXPECT_TRUE(j["phase_crossover_radps"].is_null());
  EXPECT_EQ(j["phase_margin_deg"], 40.0);
}

TEST(DesignPage, EveryRunOfTheReportCarriesItsDesign) {
  ReportRun run;
  run.label = "r1";
  run.config_source = "test";
  run.log.columns = {"t", "theta"};
  for (int i = 0; i < 10; ++i) {
    TelemetryRow r;
    r.t = 0.01 * i;
    r.theta = 0.0;
    run.log.rows.push_back(r);
  }
  ReportRun bad = run;
  bad.label = "r2";
  bad.config.control.lqr.q = Eigen::Matrix4d::Zero();  // no stabilising LQR: the report says why instead of failing
  const nlohmann::json doc = embedded_data(render_report_html({run, bad}, "t"));
  ASSERT_EQ(doc["runs"].size(), 2u);
  EXPECT_EQ(doc["runs"][0]["design"]["loops"].size(), 3u);
  EXPECT_FALSE(doc["runs"][1].contains("design"));
  EXPECT_NE(doc["runs"][1]["design_error"].get<std::string>().find("Riccati"), std::string::npos);
}

}  // namespace
}  // namespace bb
