#pragma once
/// @file sweep.hpp
/// Monte Carlo and grid sweeps over simulated runs (`balancebot sweep`,
/// docs/sweeps.md): N runs of one scenario, each with parameters drawn from
/// distributions, each run a `balancebot sim` run (run_scenario, no files)
/// reproducible from its index alone.
///
/// Run i of a sweep with G grid points (the Cartesian product of the grid
/// parameters, the first parameter varying fastest) and R runs per point is
/// grid point i mod G, repetition i / G; total runs G R. Its seed and its
/// random draws come from SimRandom(seed_i) where seed_i is derived from the
/// sweep's base seed and i alone (sweep_run_seed), so a run does not depend
/// on the order, the threads or the shard it runs in.

#include "balancebot/analysis/run_targets.hpp"
#include "balancebot/core/field_error.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// A bad sweep or tune specification (a usage error: exit code 2). The message names the spec's inputs by
/// their fields, {field} in its template (core/field_error.hpp: "vary",
/// "vary_config", "shard", "runs", "iterations", ...); the command line renders
/// them with its flags.
struct SweepError : FieldError {
  using FieldError::FieldError;
};

enum class DistributionKind { uniform, normal, grid };

/// `uniform:LO:HI`, `normal:MEAN:SD` or `grid:LO:HI:N` (N points from LO to
/// HI inclusive; N = 1 is LO alone).
struct Distribution {
  DistributionKind kind = DistributionKind::uniform;
  double a = 0.0;  ///< uniform, grid: LO; normal: MEAN
  double b = 0.0;  ///< uniform, grid: HI; normal: SD
  int n = 1;       ///< grid: number of points
  /// Grid point `i` in [0, n).
  [[nodiscard]] double grid_value(int i) const;
};

/// @throws SweepError naming the text and what is wrong (unknown kind, not a
///         number, LO > HI, SD < 0, N < 1 or N > 100000).
Distribution parse_distribution(std::string_view text);

/// The keys of `--vary` that are no configuration key but an option of the
/// scenario (as `balancebot sim --initial-tilt` ...).
/// fault-start, fault-duration and fault-value replace T, DURATION and VALUE
/// of every `--fault KIND@T[:DURATION[:VALUE]]` of the sweep (each must have
/// the field replaced).
inline constexpr std::array<std::string_view, 8> kSweepOptionKeys = {"initial-tilt", "initial-rate", "impulse",        "step",
                                                                     "side",         "fault-start",  "fault-duration", "fault-value"};

/// One `--vary KEY=DIST` (simulated robot only, as `sim --plant-set`; or a
/// scenario option of kSweepOptionKeys) or `--vary-config KEY=DIST` (the
/// controller's configuration as well, as `sim --set`).
struct SweepParam {
  std::string key;
  Distribution dist;
  bool config = false;  ///< --vary-config
  std::string text;     ///< as given, "KEY=DIST"
  [[nodiscard]] bool is_option() const { return key.find('.') == std::string::npos; }
};

/// Parses "KEY=DIST". Keys without a dot must be one of kSweepOptionKeys
/// (with a suggestion for a misspelt one); dotted keys are checked against
/// the configuration by check_sweep.
/// @throws SweepError
SweepParam parse_sweep_param(const std::string& text, bool config);

/// `--shard K/N`: the runs with index i, i mod N == K - 1 (1 <= K <= N).
struct Shard {
  std::int64_t k = 1, n = 1;
  [[nodiscard]] bool whole() const { return n == 1; }
};
/// @throws SweepError for anything but two integers with 1 <= K <= N.
Shard parse_shard(std::string_view text);

/// What a sweep runs.
struct SweepSpec {
  ScenarioOptions base;            ///< the options every run shares (base.seed: the sweep's base seed)
  std::int64_t runs = 1;           ///< runs per grid point (--runs)
  std::vector<SweepParam> params;  ///< --vary and --vary-config, in the order given
};

/// Product of the grid parameters' point counts (1 without grids).
std::int64_t grid_points(const SweepSpec& spec);
/// grid_points() * runs.
std::int64_t total_runs(const SweepSpec& spec);
/// The indices of `shard`, increasing.
std::vector<std::int64_t> shard_indices(std::int64_t total, const Shard& shard);

/// The seed of run `index`: a SplitMix64 hash of (base seed, index), in [1, 2^31).
std::uint64_t sweep_run_seed(std::uint64_t base_seed, std::int64_t index);

/// One run's draw: its index, its seed and the value of each parameter.
struct SweepDraw {
  std::int64_t index = 0;
  std::uint64_t seed = 1;
  std::vector<double> values;  ///< one per SweepSpec::params
};
SweepDraw sweep_draw(const SweepSpec& spec, std::int64_t index);

/// The options of one run: the base with the draw's seed and values. Config
/// keys go in as text ("%.17g", which reads back to the same double) to
/// plant_sets (--vary) or sets (--vary-config; with --plant also plant_sets).
ScenarioOptions sweep_run_options(const SweepSpec& spec, const SweepDraw& draw);

/// The `balancebot sim ...` command that runs `o` (every option that differs
/// from the default; arguments shell-quoted where needed).
std::string sim_command(const ScenarioOptions& o);

/// Checks the whole spec before anything runs: runs >= 1, the scenario,
/// every key (a run with every parameter at the middle of its range must be
/// accepted by make_context), a --vary-config key that is a scenario option.
/// @throws SweepError; ScenarioOptionError for the base run's scenario options
///         (in its own words: a field template); ConfigError for a bad
///         configuration key or value.
void check_sweep(const SweepSpec& spec);

/// A metric of a run taken from its summary.json (JSON pointer; booleans are
/// 0/1, null and absent values NaN).
struct SweepMetric {
  std::string name;     ///< CSV column
  std::string pointer;  ///< JSON pointer into summary.json
};
/// The metrics of `scenario`: fell, fall_time_s, max_abs_true_theta_rad for
/// all, then the scenario's own (recovery, displacement, path, stepinfo).
std::vector<SweepMetric> sweep_metrics(std::string_view scenario);
/// The metric by which runs are ranked (the higher, the worse) after the
/// failed ones: e.g. max_displacement_m for balance, rms_cross_track_m for square.
std::string sweep_primary_metric(std::string_view scenario);

/// One finished run.
struct SweepRun {
  SweepDraw draw;
  std::vector<double> metrics;              ///< one per sweep_metrics()
  bool success = false;                     ///< every target of the run's verdict met (sweep_success)
  std::vector<std::string> failed_targets;  ///< the summary keys of the targets it missed (RunVerdict::failed_targets)
  std::string error;                        ///< the run's exception, if it threw (then success is false)
};

/// Success of a run from its summary: the report's verdict passes
/// (run_verdict, analysis/run_targets.hpp): not fallen, armed at the end,
/// recovered / completed where the summary says, and the scenario's targets
/// (overshoot, settling, cross-track error, ...) met.
bool sweep_success(const nlohmann::json& summary);

/// Runs draw `index` (never throws: a failure of the run is in SweepRun::error).
SweepRun run_sweep_index(const SweepSpec& spec, std::int64_t index);

/// Progress of run_sweep, read by another thread.
struct SweepProgress {
  std::atomic<std::int64_t> done{0};
  std::atomic<std::int64_t> failed{0};
};

/// Runs `indices` on `jobs` threads (each run independent; results in the
/// order of `indices`).
std::vector<SweepRun> run_sweep(const SweepSpec& spec, const std::vector<std::int64_t>& indices, int jobs,
                                SweepProgress* progress = nullptr);

/// A sweep's results as text, the way DIR/runs.csv holds them: a header and
/// one row of cells per run, sorted by index. Columns: index, seed, one per
/// parameter (its key), one per metric, success (0/1), failed_targets (the
/// keys of the missed targets, space-separated), error, command.
struct SweepTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// DIR/sweep.json: what the sweep was (scenario, params, runs, seed, base
/// command, metrics, shard); merge checks that shards agree on it.
nlohmann::json sweep_meta(const SweepSpec& spec, const Shard& shard);

/// The table of `runs`. Each row's reproduction command writes to
/// `--out run-INDEX` (not under the sweep's directory, so that a shard's
/// rows are the same text as the unsharded sweep's).
SweepTable sweep_table(const SweepSpec& spec, const std::vector<SweepRun>& runs);

/// CSV text (RFC 4180 quoting where a cell needs it).
std::string format_sweep_csv(const SweepTable& table);
/// @throws std::runtime_error naming the file and line for unreadable or malformed CSV.
SweepTable read_sweep_csv(const std::string& path);

/// Joins shard directories (each DIR/runs.csv and DIR/sweep.json) into one
/// table and the meta of the whole sweep.
/// @throws SweepError when the shards are of different sweeps, overlap, or
///         miss indices (named), or a directory lacks its files.
std::pair<nlohmann::json, SweepTable> merge_sweep_dirs(const std::vector<std::string>& dirs);

/// Summary of a table: counts, success rate, per-metric statistics, the
/// worst runs, and the maps over pairs of parameters (docs/sweeps.md).
nlohmann::json sweep_summary(const nlohmann::json& meta, const SweepTable& table, int worst = 10);

/// The text report of a sweep on stdout: counts, the reproduction commands of
/// the failed runs (at most `max_failed`), the worst runs and, for grid
/// parameters, success maps as Markdown tables.
std::string sweep_text(const nlohmann::json& summary, int max_failed = 10);

/// Writes DIR/runs.csv, DIR/sweep.json and DIR/sweep.html.
/// @throws std::runtime_error if a file cannot be written.
void write_sweep_outputs(const std::string& dir, const nlohmann::json& meta, const SweepTable& table);

/// The self-contained page (the report's uPlot and style, web/report/sweep.js).
std::string render_sweep_html(const nlohmann::json& meta, const SweepTable& table);

}  // namespace bb
