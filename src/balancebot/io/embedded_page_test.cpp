// embedded_page: the assembly of the self-contained HTML pages (run report,
// sweep page, design page) from the embedded template and files.
#include "balancebot/io/embedded_files.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace bb {
namespace {

TEST(EmbeddedPage, FillsEachPlaceholderOnceAndTheDataLastAndSafeInsideAScript) {
  const std::string page = embedded_page("sweep_template.html",
                                         {{"/*@BB_UPLOT_CSS@*/", "node_modules/uplot/dist/uPlot.min.css"},
                                          {"/*@BB_REPORT_CSS@*/", "report.css"},
                                          {"/*@BB_UPLOT_JS@*/", "node_modules/uplot/dist/uPlot.iife.min.js"},
                                          {"/*@BB_SWEEP_JS@*/", "sweep.js"}},
                                         R"({"note":"</script><b>","p":"/*@BB_SWEEP_JS@*/"})");
  EXPECT_EQ(page.find("/*@BB_UPLOT_CSS@*/"), std::string::npos);
  EXPECT_NE(page.find(std::string(embedded_file("sweep.js")).substr(0, 120)), std::string::npos);
  // "</" in the data cannot end the script element; JSON reads "<\/" as "</".
  EXPECT_NE(page.find(R"("note":"<\/script><b>")"), std::string::npos);
  EXPECT_EQ(page.find("</script><b>"), std::string::npos);
  // The data went in last: a placeholder's text inside it stays as it is.
  EXPECT_NE(page.find(R"("p":"/*@BB_SWEEP_JS@*/")"), std::string::npos);
}

TEST(EmbeddedPage, AMissingFileOrPlaceholderIsABuildFaultNamingIt) {
  try {
    (void)embedded_page("sweep_template.html", {{"/*@BB_NOSUCH@*/", "sweep.js"}}, "{}");
    FAIL() << "expected an error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("sweep_template.html lacks the placeholder /*@BB_NOSUCH@*/"), std::string::npos) << e.what();
  }
  try {
    (void)embedded_page("sweep_template.html", {{"/*@BB_SWEEP_JS@*/", "nosuch.js"}}, "{}");
    FAIL() << "expected an error";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing from the build: nosuch.js"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bb
