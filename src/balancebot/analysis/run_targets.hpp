#pragma once
/// @file run_targets.hpp
/// The verdict on a run: its summary (summary.json) against the targets of its
/// scenario, each check PASS or FAIL. The one place that decides whether a run
/// passed: the report's headline (report/report.hpp) shows these checks, and
/// `balancebot sweep` and `tune` count a run a success when every check passes
/// (sweep/sweep.hpp, sweep_success). docs/reports.md lists the targets.
///
/// Every run: `fell` false and, where the summary has them,
/// `safety.armed_at_end`, `recovered` and `square.completed` true. Then the
/// scenario's own targets (step settling time, overshoot and steady-state
/// error, balance displacement and pitch, push displacement, path cross-track
/// and end error), by the summary's "scenario" (or a robot run's "mission").
/// A key the summary lacks is not checked (a robot run without truth has no
/// `fell`, one without motion capture no path); a key present whose value is
/// not what the test needs (null: a step that never settled) fails.

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// One target of a scenario.
struct RunTarget {
  enum class Test {
    is_false,     ///< the value is the boolean false
    is_true,      ///< the value is the boolean true
    at_most,      ///< a finite number <= limit
    abs_at_most,  ///< a finite number with |value| <= limit
  };
  std::string_view key;     ///< the summary key, dotted (e.g. "stepinfo.overshoot_pct")
  std::string_view label;   ///< words for the headline ("overshoot")
  std::string_view unit;    ///< of the value ("%"; "" for booleans)
  Test test = Test::is_true;
  double limit = 0.0;       ///< at_most, abs_at_most
  std::string_view target;  ///< the target as text ("≤ 20 %")
};

/// The targets of every run, then those of `scenario` (without repeating a key).
std::vector<RunTarget> run_targets(std::string_view scenario);

/// One target checked against a run.
struct TargetCheck {
  RunTarget target;
  nlohmann::json value;  ///< the run's value
  bool pass = false;
};

/// The checks of a run and whether it passed.
struct RunVerdict {
  std::string scenario;             ///< the scenario whose targets were applied
  std::vector<TargetCheck> checks;  ///< the targets the summary has a value for, in run_targets() order
  bool pass = false;                ///< every check passed (and the summary is a JSON object)
  /// The keys of the failed checks, in order ("summary" for a summary that is no object).
  [[nodiscard]] std::vector<std::string> failed_targets() const;
};

/// Checks `summary` against the targets of its scenario: summary["scenario"],
/// else summary["mission"], else `fallback_scenario` (the report's run label).
RunVerdict run_verdict(const nlohmann::json& summary, std::string_view fallback_scenario = {});

/// The verdict as JSON: {"scenario", "pass", "failed_targets": [key...],
/// "checks": [{"key", "label", "unit", "target", "value", "pass"}...]}.
nlohmann::json run_verdict_json(const RunVerdict& v);

}  // namespace bb
