#include "balancebot/report/report_input.hpp"
#include "balancebot/core/test_thrown.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace bb {
namespace {

ReportRun run_of(int rows) {
  ReportRun run;
  run.log.columns = {"t", "theta"};
  for (int i = 0; i < rows; ++i) {
    TelemetryRow r;
    r.t = 0.01 * i;
    r.theta = 0.0;
    run.log.rows.push_back(r);
  }
  run.summary = {{"scenario", "step-position"}, {"event_time_s", 0.5}};
  return run;
}

/// check_report_run's message for `run`, or "" when it is accepted.
std::string refusal(const ReportRun& run, bool mcap = false) {
  return what_thrown<ReportInputError>(
      [&] { check_report_run(run, mcap ? "r.mcap" : "r/telemetry.csv", mcap, "r/summary.json"); });
}

TEST(ReportInput, AcceptsAGoodRun) { EXPECT_EQ(refusal(run_of(100)), ""); }

TEST(ReportInput, RefusesALogWithoutRowsAsOdometryDoes) {
  EXPECT_EQ(refusal(run_of(0)), "r/telemetry.csv: the log has no rows");
  ReportRun cut = run_of(0);
  cut.log.stopped_early = true;
  cut.log.problem = "r/telemetry.csv:2: column t: 'x' is not a number; read 0 rows before it";
  EXPECT_EQ(refusal(cut), "r/telemetry.csv: the log has no rows (r/telemetry.csv:2: column t: 'x' is not a number; read 0 rows before it)");
}

TEST(ReportInput, RefusesANonFiniteTimeNamingTheLineRowAndColumn) {
  ReportRun run = run_of(100);
  run.log.rows[39].t = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(refusal(run), "r/telemetry.csv:41: row 40, column t: empty (NaN) is not a time (every row needs a finite t)");
  run.log.rows[39].t = std::numeric_limits<double>::infinity();
  EXPECT_EQ(refusal(run, true), "r.mcap: /telemetry message 40, column t: inf s is not a time (every row needs a finite t)");
}

TEST(ReportInput, RefusesAnAbsurdTime) {
  ReportRun run = run_of(100);
  run.log.rows.back().t = 1e300;
  EXPECT_EQ(refusal(run), "r/telemetry.csv:101: row 100, column t: 1e+300 s is absurd (beyond 1e+06 s)");
  run.log.rows.back().t = kMaxReportTime_s;  // the limit itself is a time
  EXPECT_EQ(refusal(run), "");
}

TEST(ReportInput, RefusesTimesThatDoNotIncrease) {
  ReportRun run = run_of(100);
  run.log.rows[50].t = run.log.rows[49].t;
  EXPECT_EQ(refusal(run), "r/telemetry.csv:52: row 51, column t: 0.49 s is not after the previous row's 0.49 s (times must increase from row to row)");
}

TEST(ReportInput, RefusesAnEventTimeThatIsNotANumberOrOutsideTheLog) {
  ReportRun run = run_of(100);
  run.summary["event_time_s"] = "soon";
  EXPECT_EQ(refusal(run), "r/summary.json: event_time_s = \"soon\" is not a number of seconds");
  run.summary["event_time_s"] = -1e7;
  EXPECT_EQ(refusal(run), "r/summary.json: event_time_s = -1e+07 s is before the log's first row (t = 0 s)");
  run.summary["event_time_s"] = 1e300;
  EXPECT_EQ(refusal(run), "r/summary.json: event_time_s = 1e+300 s is absurd (beyond 1e+06 s)");
  run.summary["event_time_s"] = 5.0;  // after the log's end: a run stopped before its step, no prediction
  EXPECT_EQ(refusal(run), "");
  run.summary.erase("event_time_s");
  EXPECT_EQ(refusal(run), "");
}

}  // namespace
}  // namespace bb
