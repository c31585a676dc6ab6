/// `balancebot tune`: robust tuning of the balance controller over a set of
/// mismatched simulated robots (docs/sweeps.md, "Robust tuning"), writing
/// DIR/tuned.yaml, DIR/tune.csv, DIR/tune.json and the before/after sweeps.
#include "command.hpp"
#include "scenario_cli.hpp"

#include "balancebot/sweep/tune.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace bb::app {
namespace {

struct TuneCliOptions {
  ScenarioCliOptions run;
  std::vector<std::string> vary;
  std::int64_t runs = 1;
  int iterations = 20;
  int population = 4;
  std::uint64_t search_seed = 1;
  double max_overshoot = 30.0;
  double max_settling = 8.0;
  int jobs = 1;
  std::string out = "tune-out";
};

std::string num(double v) {
  if (std::isnan(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string eval_text(const TuneEval& e, const std::string& primary) {
  if (!e.error.empty()) return "rejected: " + e.error;
  return std::to_string(e.succeeded) + "/" + std::to_string(e.runs) + " succeeded, worst " + primary + " " +
         (std::isnan(e.worst_metric) ? std::string("-") : num(e.worst_metric)) + "; nominal step-position overshoot " +
         num(e.nominal_overshoot_pct) + " %, settling " +
         (std::isnan(e.nominal_settling_s) ? std::string("none") : num(e.nominal_settling_s) + " s") +
         (e.feasible ? "" : " (outside the bounds)");
}

nlohmann::json eval_json(const TuneResult& r, const TuneEval& e) {
  nlohmann::json v = nlohmann::json::object();
  for (std::size_t i = 0; i < r.space.size(); ++i) v[r.space[i].key] = e.values[i];
  nlohmann::json j = {{"values", v},
                      {"runs", e.runs},
                      {"succeeded", e.succeeded},
                      {"feasible", e.feasible},
                      {"nominal_overshoot_pct", std::isnan(e.nominal_overshoot_pct) ? nlohmann::json(nullptr) : nlohmann::json(e.nominal_overshoot_pct)},
                      {"nominal_settling_s", std::isnan(e.nominal_settling_s) ? nlohmann::json(nullptr) : nlohmann::json(e.nominal_settling_s)},
                      {"worst_metric", std::isnan(e.worst_metric) ? nlohmann::json(nullptr) : nlohmann::json(e.worst_metric)}};
  if (!e.error.empty()) j["error"] = e.error;
  return j;
}

void write_text(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

void setup_tune(CLI::App& root) {
  auto o = std::make_shared<TuneCliOptions>();
  CLI::App* sub = root.add_subcommand(
      "tune", "Robust tuning: search the balance controller's parameters for the best worst case over mismatched simulated robots");
  add_scenario_options(sub, o->run);
  sub->add_option("--vary", o->vary,
                  "A mismatch of the simulated robot (as sweep --vary): KEY=grid:LO:HI:N, uniform:LO:HI or normal:MEAN:SD (repeatable; "
                  "default: body mass and centre-of-mass height at -30 %, 0, +30 %)")
      ->type_name("KEY=DIST")
      ->allow_extra_args(false);
  sub->add_option("--runs", o->runs, "Runs per grid point of the mismatch set")->capture_default_str();
  sub->add_option("--iterations", o->iterations, "Iterations of the search")->capture_default_str();
  sub->add_option("--population", o->population, "Candidates per iteration")->capture_default_str();
  sub->add_option("--search-seed", o->search_seed, "Seed of the search's draws (the runs' noise seed is --seed)")->capture_default_str();
  sub->add_option("--max-overshoot", o->max_overshoot, "Bound on the nominal step-position overshoot [%]")->capture_default_str();
  sub->add_option("--max-settling", o->max_settling, "Bound on the nominal step-position settling time [s]")->capture_default_str();
  sub->add_option("--jobs", o->jobs, "Threads running the runs")->capture_default_str();
  sub->add_option("--out", o->out, "Output directory (created if missing)")->capture_default_str();
  sub->footer(
      "\nExamples:\n"
      "  balancebot tune --controller lqr --iterations 2 --jobs 2 --out tune-lqr   # the square, mass x COM height +-30 %\n"
      "  balancebot tune --controller pid --scenario balance --duration 3 --vary robot.com_height_m=grid:0.1:0.2:3 --iterations 1 --out tune-pid\n");
  sub->callback([o, sub] {
    TuneSpec spec;
    try {
      spec.base = scenario_options_from_cli(sub, o->run);
      if (sub->count("--scenario") == 0) spec.base.scenario = "square";
      if (!spec.base.controller) throw UsageError("tune: --controller lqr|pid is required (the controller to tune)");
      spec.controller = *spec.base.controller;
      for (const auto& v : o->vary) {
        SweepParam p = parse_sweep_param(v, false);
        if (p.is_option()) throw UsageError("tune: --vary " + v + ": a mismatch varies a key of the simulated robot");
        spec.mismatch.push_back(std::move(p));
      }
      if (spec.mismatch.empty()) spec.mismatch = default_mismatch(spec.base);
      spec.runs = o->runs;
      spec.iterations = o->iterations;
      spec.population = o->population;
      spec.seed = o->search_seed;
      spec.max_overshoot_pct = o->max_overshoot;
      spec.max_settling_s = o->max_settling;
      if (o->jobs < 1 || o->jobs > 1024) throw UsageError("tune: --jobs must be in [1, 1024], got " + std::to_string(o->jobs));
      spec.jobs = o->jobs;
    } catch (const FieldError& e) {  // SweepError, ScenarioOptionError: in the command line's words
      throw UsageError(std::string("tune: ") + e.text(cli_flag));
    } catch (const ConfigError& e) {
      throw UsageError(std::string("tune: ") + e.what());
    }
    const bool show = !o->run.common.quiet && isatty(STDERR_FILENO);
    const std::string primary = sweep_primary_metric(spec.base.scenario);
    TuneResult res;
    try {
      res = run_tune(spec, [&](int it, const TuneResult& r) {
        if (!show) return;
        std::cerr << "\rtune: iteration " << it << "/" << spec.iterations << ", best " << r.best.succeeded << "/" << r.best.runs
                  << " succeeded, worst " << primary << " " << num(r.best.worst_metric) << "   " << std::flush;
      });
    } catch (const FieldError& e) {  // SweepError, ScenarioOptionError: in the command line's words
      throw UsageError(std::string("tune: ") + e.text(cli_flag));
    }
    if (show) std::cerr << "\n";

    namespace fs = std::filesystem;
    const fs::path dir(o->out);
    fs::create_directories(dir);
    const std::string yaml = tuned_yaml(res.space, res.best.values);
    write_text(dir / "tuned.yaml", yaml);
    // Every candidate, in order (the first is the configuration as given).
    std::string csv = "candidate";
    for (const auto& p : res.space) csv += "," + p.key;
    csv += ",runs,succeeded,worst_" + primary + ",nominal_overshoot_pct,nominal_settling_s,feasible,error\n";
    for (std::size_t i = 0; i < res.history.size(); ++i) {
      const TuneEval& e = res.history[i];
      csv += std::to_string(i);
      for (double v : e.values) csv += "," + num(v);
      std::string err = e.error;
      for (char& ch : err)
        if (ch == '"' || ch == '\n' || ch == ',') ch = ' ';
      csv += "," + std::to_string(e.runs) + "," + std::to_string(e.succeeded) + "," + num(e.worst_metric) + "," +
             num(e.nominal_overshoot_pct) + "," + num(e.nominal_settling_s) + "," + (e.feasible ? "1" : "0") + "," + err + "\n";
    }
    write_text(dir / "tune.csv", csv);
    // The before/after maps: the mismatch set as sweeps of their own.
    nlohmann::json maps = nlohmann::json::object();
    for (const auto& [name, eval] : {std::pair<std::string, const TuneEval*>{"before", &res.before}, {"after", &res.best}}) {
      const SweepSpec s = tune_sweep_spec(spec, res.space, eval->values);
      std::vector<std::int64_t> idx;
      for (std::int64_t i = 0; i < total_runs(s); ++i) idx.push_back(i);
      const SweepTable table = sweep_table(s, run_sweep(s, idx, spec.jobs));
      const nlohmann::json meta = sweep_meta(s, Shard{});
      write_sweep_outputs((dir / name).string(), meta, table);
      maps[name] = sweep_summary(meta, table);
    }
    nlohmann::json j = {{"controller", to_string(spec.controller)},
                        {"scenario", spec.base.scenario},
                        {"primary_metric", primary},
                        {"iterations", spec.iterations},
                        {"population", spec.population},
                        {"search_seed", spec.seed},
                        {"bounds", {{"max_overshoot_pct", spec.max_overshoot_pct}, {"max_settling_s", spec.max_settling_s}}},
                        {"candidates", res.history.size()},
                        {"before", eval_json(res, res.before)},
                        {"after", eval_json(res, res.best)},
                        {"improved", tune_better(res.best, res.before)},
                        {"outputs",
                         {{"tuned_yaml", (dir / "tuned.yaml").string()},
                          {"tune_csv", (dir / "tune.csv").string()},
                          {"before", (dir / "before").string()},
                          {"after", (dir / "after").string()}}}};
    write_text(dir / "tune.json", j.dump(2) + "\n");
    if (o->run.common.json) {
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::cout << "tune " << j["controller"].get<std::string>() << " on " << spec.base.scenario << ": " << res.history.size()
              << " candidates\n";
    std::cout << "before: " << eval_text(res.before, primary) << "\n";
    std::cout << "after:  " << eval_text(res.best, primary) << "\n\n";
    std::cout << "before:\n" << sweep_text(maps["before"], 3) << "\nafter:\n" << sweep_text(maps["after"], 3) << "\n";
    std::cout << yaml << "wrote " << (dir / "tuned.yaml").string() << " " << (dir / "tune.csv").string() << " "
              << (dir / "tune.json").string() << " " << (dir / "before").string() << "/ " << (dir / "after").string() << "/\n";
  });
}

}  // namespace
BB_REGISTER_COMMAND("tune", setup_tune);
}  // namespace bb::app
