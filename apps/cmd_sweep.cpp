/// `balancebot sweep`: N simulated runs of a scenario with parameters drawn
/// from distributions (docs/sweeps.md), writing DIR/runs.csv, DIR/sweep.json
/// and DIR/sweep.html; `balancebot sweep merge DIR... --out DIR` joins shards.
#include "command.hpp"
#include "run_outputs.hpp"
#include "scenario_cli.hpp"

#include "balancebot/sweep/sweep.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

namespace bb::app {
namespace {

struct SweepCliOptions {
  ScenarioCliOptions run;
  std::int64_t runs = 1;
  std::vector<std::string> vary, vary_config;
  int jobs = 1;
  std::string shard = "1/1";
  std::string out = "sweep-out";
  std::string keep_telemetry;
  // merge
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  bool merge_json = false;
};

/// `worst:K` -> K.
int parse_keep(const std::string& text) {
  const std::string prefix = "worst:";
  if (text.rfind(prefix, 0) == 0) {
    const std::string k = text.substr(prefix.size());
    if (!k.empty() && k.size() < 7 && k.find_first_not_of("0123456789") == std::string::npos) {
      const int n = std::stoi(k);
      if (n >= 1) return n;
    }
  }
  throw UsageError("--keep-telemetry " + text + ": expected worst:K with K >= 1, e.g. worst:5");
}

void print_result(const nlohmann::json& meta, const SweepTable& table, const std::string& dir, bool json) {
  const nlohmann::json s = sweep_summary(meta, table);
  namespace fs = std::filesystem;
  const std::string files = (fs::path(dir) / "runs.csv").string() + " " + (fs::path(dir) / "sweep.json").string() + " " +
                            (fs::path(dir) / "sweep.html").string();
  if (json) {
    nlohmann::json j = s;
    j["outputs"] = {{"runs_csv", (fs::path(dir) / "runs.csv").string()},
                    {"sweep_json", (fs::path(dir) / "sweep.json").string()},
                    {"sweep_html", (fs::path(dir) / "sweep.html").string()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << sweep_text(s) << "wrote " << files << "\n";
  }
}

/// Runs the sweep on its own thread while this one shows the progress on a terminal.
std::vector<SweepRun> run_with_progress(const SweepSpec& spec, const std::vector<std::int64_t>& indices, int jobs, bool show) {
  SweepProgress progress;
  std::vector<SweepRun> runs;
  std::exception_ptr error;
  std::thread worker([&] {
    try {
      runs = run_sweep(spec, indices, jobs, &progress);
    } catch (...) {
      error = std::current_exception();
    }
  });
  const auto start = std::chrono::steady_clock::now();
  const auto total = static_cast<std::int64_t>(indices.size());
  while (show) {
    const std::int64_t done = progress.done.load();
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char line[160];
    if (done > 0)
      std::snprintf(line, sizeof line, "\rsweep: %lld/%lld runs, %lld failed, %.0f s, ETA %.0f s   ", static_cast<long long>(done),
                    static_cast<long long>(total), static_cast<long long>(progress.failed.load()), elapsed,
                    elapsed / static_cast<double>(done) * static_cast<double>(total - done));
    else
      std::snprintf(line, sizeof line, "\rsweep: 0/%lld runs   ", static_cast<long long>(total));
    std::cerr << line << std::flush;
    if (done >= total) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  worker.join();
  if (show) std::cerr << "\n";
  if (error) std::rethrow_exception(error);
  return runs;
}

void setup_sweep(CLI::App& root) {
  auto o = std::make_shared<SweepCliOptions>();
  CLI::App* sub = root.add_subcommand("sweep", "Many simulated runs with parameters drawn from distributions: DIR/runs.csv and DIR/sweep.html");
  add_scenario_options(sub, o->run);
  sub->add_option("--runs", o->runs, "Runs (per grid point when a parameter is a grid)")->capture_default_str();
  sub->add_option("--vary", o->vary, "Vary a key of the simulated robot (as --plant-set) or a scenario option: KEY=uniform:LO:HI, normal:MEAN:SD or grid:LO:HI:N (repeatable)")
      ->type_name("KEY=DIST")
      ->allow_extra_args(false);
  sub->add_option("--vary-config", o->vary_config, "Vary a configuration key of the controller and the robot (as --set): KEY=DIST (repeatable)")
      ->type_name("KEY=DIST")
      ->allow_extra_args(false);
  sub->add_option("--jobs", o->jobs, "Threads running the runs")->capture_default_str();
  sub->add_option("--shard", o->shard, "Run only slice K of N (runs with index mod N = K - 1); join with 'sweep merge'")
      ->type_name("K/N")
      ->capture_default_str();
  sub->add_option("--out", o->out, "Output directory (created if missing)")->capture_default_str();
  sub->add_option("--keep-telemetry", o->keep_telemetry, "Re-run the K worst runs with their files in DIR/worst/run-INDEX/")->type_name("worst:K");
  sub->footer(
      "\nExamples:\n"
      "  balancebot sweep --scenario balance --duration 5 --runs 8 --jobs 2 --vary robot.body_mass_kg=uniform:0.8:1.3 --out mass\n"
      "  balancebot sweep --scenario tilt-recovery --vary initial-tilt=grid:0.2:0.8:4 --vary initial-rate=grid:-1:1:3 --out roa\n");

  CLI::App* merge = sub->add_subcommand("merge", "Join the results of shards (--shard K/N) into one runs.csv and sweep.html");
  merge->add_option("dirs", o->merge_dirs, "The shards' output directories")->required();
  merge->add_option("--out", o->merge_out, "Output directory of the whole sweep")->required();
  merge->add_flag("--json", o->merge_json, "Machine-readable JSON on stdout instead of text");
  merge->footer(
      "\nExamples:\n"
      "  balancebot sweep --scenario push --runs 20 --shard 1/2 --out s1   # on one machine\n"
      "  balancebot sweep --scenario push --runs 20 --shard 2/2 --out s2   # on another\n"
      "  balancebot sweep merge s1 s2 --out all\n");
  merge->callback([o] {
    std::pair<nlohmann::json, SweepTable> merged;
    try {
      merged = merge_sweep_dirs(o->merge_dirs);
    } catch (const SweepError& e) {
      throw UsageError(std::string("sweep ") + e.text(cli_flag));
    }
    write_sweep_outputs(o->merge_out, merged.first, merged.second);
    print_result(merged.first, merged.second, o->merge_out, o->merge_json);
  });

  sub->callback([o, sub, merge] {
    if (merge->parsed()) return;
    SweepSpec spec;
    Shard shard;
    int keep = 0;
    try {
      spec.base = scenario_options_from_cli(sub, o->run);
      spec.runs = o->runs;
      for (const auto& v : o->vary) spec.params.push_back(parse_sweep_param(v, false));
      for (const auto& v : o->vary_config) spec.params.push_back(parse_sweep_param(v, true));
      shard = parse_shard(o->shard);
      if (o->jobs < 1 || o->jobs > 1024) throw UsageError("--jobs must be in [1, 1024], got " + std::to_string(o->jobs));
      if (!o->keep_telemetry.empty()) keep = parse_keep(o->keep_telemetry);
      check_sweep(spec);
    } catch (const FieldError& e) {  // SweepError, ScenarioOptionError: in the command line's words
      throw UsageError(std::string("sweep: ") + e.text(cli_flag));
    } catch (const ConfigError& e) {
      throw UsageError(std::string("sweep: ") + e.what());
    }
    const std::vector<std::int64_t> indices = shard_indices(total_runs(spec), shard);
    const bool show = !o->run.common.quiet && isatty(STDERR_FILENO);
    const std::vector<SweepRun> runs = run_with_progress(spec, indices, o->jobs, show);
    const SweepTable table = sweep_table(spec, runs);
    const nlohmann::json meta = sweep_meta(spec, shard);
    write_sweep_outputs(o->out, meta, table);
    if (keep > 0) {
      // The worst runs again, this time with their files (the same runs: same index, same draw).
      const nlohmann::json s = sweep_summary(meta, table, keep);
      for (const auto& w : s["worst"]) {
        const std::int64_t index = w["index"].get<std::int64_t>();
        ScenarioOptions opts = sweep_run_options(spec, sweep_draw(spec, index));
        opts.out_dir = (std::filesystem::path(o->out) / "worst" / ("run-" + std::to_string(index))).string();
        try {
          nlohmann::json summary = run_scenario(opts);
          write_run_outputs(opts.out_dir, false, summary);
        } catch (const std::exception& e) {
          std::cerr << "balancebot: sweep: run " << index << " (kept): " << e.what() << "\n";
        }
      }
    }
    print_result(meta, table, o->out, o->run.common.json);
    if (keep > 0 && !o->run.common.json)
      std::cout << "wrote the telemetry of the " << std::min<std::size_t>(static_cast<std::size_t>(keep), table.rows.size())
                << " worst runs under " << (std::filesystem::path(o->out) / "worst").string() << "/\n";
  });
}

}  // namespace
BB_REGISTER_COMMAND("sweep", setup_sweep);
}  // namespace bb::app
