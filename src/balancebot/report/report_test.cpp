#include "balancebot/report/report.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <regex>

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
  // RFC 4648 section 10
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foob"), "Zm9vYg==");
  EXPECT_EQ(base64_encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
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

}  // namespace
}  // namespace bb
