/// `balancebot report DIR` rebuilds a run's report.html (and with --mcap its
/// telemetry.mcap) from the run's files, `balancebot report FILE.mcap` from an
/// MCAP file alone; `balancebot compare DIR... --out DIR` overlays several runs
/// in one report.
#include "command.hpp"
#include "run_outputs.hpp"

#include "balancebot/analysis/run_targets.hpp"
#include "balancebot/io/mcap_reader.hpp"

#include <filesystem>
#include <iostream>
#include <memory>

namespace bb::app {
namespace {

struct ReportCliOptions {
  CommonOptions common;
  std::string dir;
  std::string out;
  std::string title;
  bool mcap = false;
  std::string mcap_compression = "zstd";
};

// A path that is not a run is bad input (exit 2), not a failure: a run
// directory (telemetry.csv or telemetry.mcap in it) or an MCAP file.
void require_run(const char* cmd, const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::exists(path)) throw UsageError(std::string(cmd) + ": " + path + " is not a directory (no such file or directory)");
  if (!fs::is_directory(path)) {
    if (!is_mcap_file(path))
      throw UsageError(std::string(cmd) + ": " + path + " is neither a run directory nor an MCAP file (no MCAP magic at its start)");
    return;
  }
  if (!fs::exists(fs::path(path) / "telemetry.csv") && !fs::exists(fs::path(path) / "telemetry.mcap"))
    throw UsageError(std::string(cmd) + ": " + path + " has no telemetry.csv (is it a run directory written by balancebot sim?)");
}

// Where the report goes by default: DIR/report.html, or beside an MCAP file.
std::string default_report_path(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::is_directory(path) ? fs::path(path) : fs::path(path).parent_path();
  return (dir / "report.html").string();
}

std::string fallback_source(const CommonOptions& c) {
  return c.config_path.empty() ? std::string("built-in seed robot") : "--config " + c.config_path;
}

nlohmann::json run_json(const ReportRun& r) {
  // The verdict the headline shows (and a sweep counts a success by): PASS when every target is met.
  const RunVerdict v = run_verdict(r.summary, r.label);
  return {{"label", r.label},
          {"rows", r.file_rows},
          {"rows_shown", r.log.rows.size()},
          {"stopped_early", r.log.stopped_early},
          {"problem", r.log.problem},
          {"config_source", r.config_source},
          {"verdict", {{"pass", v.pass}, {"failed_targets", v.failed_targets()}}}};
}

void setup_report(CLI::App& root) {
  auto o = std::make_shared<ReportCliOptions>();
  CLI::App* sub = root.add_subcommand("report", "Rebuild a run's report.html from DIR/telemetry.csv, summary.json and config.yaml");
  add_common_options(sub, o->common);
  sub->add_option("DIR", o->dir,
                  "Run directory (as written by balancebot sim: telemetry.csv, or telemetry.mcap without it) or an MCAP file")
      ->required();
  sub->add_option("--out", o->out, "Report file (default: DIR/report.html; beside an MCAP file given as DIR)");
  sub->add_option("--title", o->title, "Page title (default: from summary.json)");
  sub->add_flag("--mcap", o->mcap, "Also write DIR/telemetry.mcap from DIR/telemetry.csv");
  add_mcap_compression_option(sub, o->mcap_compression);
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario balance --duration 2 --out runs/b > /dev/null  # a run\n"
      "  balancebot report runs/b --title 'Two seconds of balancing' --mcap       # its report again, and telemetry.mcap\n"
      "  balancebot report runs/b/telemetry.mcap --out b.html                     # the report from the MCAP file alone\n");
  sub->callback([o, sub] {
    require_run("report", o->dir);
    const std::string source = run_source(o->dir);
    const bool from_mcap = is_mcap_file(source);
    if (o->mcap && from_mcap)
      throw UsageError("report: --mcap writes telemetry.mcap from telemetry.csv, but the run is read from " + source);
    if (sub->count("--mcap-compression") > 0 && !o->mcap) throw UsageError("report: --mcap-compression needs --mcap");
    const Config fallback = o->common.load();
    ReportRun run = load_checked_run_for_report(o->dir, fallback, fallback_source(o->common));
    const std::string out = o->out.empty() ? default_report_path(o->dir) : o->out;
    write_report_html(out, std::span(&run, 1), o->title.empty() ? report_title(run) : o->title);
    nlohmann::json j = {{"report_html", out}, {"source", source}, {"run", run_json(run)}};
    if (o->mcap) j["telemetry_mcap"] = write_run_mcap(o->dir, run, o->mcap_compression);
    if (run.log.stopped_early) std::cerr << "balancebot: warning: " << run.log.problem << "\n";
    if (o->common.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "wrote " << out << " (" << run.file_rows << " rows";
      if (run.thinned_every > 1) std::cout << ", shown as " << run.log.rows.size();
      std::cout << ")\n";
      if (o->mcap) std::cout << "wrote " << j["telemetry_mcap"]["path"].get<std::string>() << "\n";
    }
  });
}

struct CompareCliOptions {
  CommonOptions common;
  std::vector<std::string> dirs;
  std::vector<std::string> labels;
  std::string out;
  std::string title = "balancebot: comparison";
};

void setup_compare(CLI::App& root) {
  auto o = std::make_shared<CompareCliOptions>();
  CLI::App* sub = root.add_subcommand("compare", "Overlay several runs in one report: OUT/report.html");
  add_common_options(sub, o->common);
  sub->add_option("DIRS", o->dirs, "Run directories or MCAP files (at least two)")->required()->expected(2, 1 << 20);
  sub->add_option("--out", o->out, "Output directory (created if missing)")->required();
  sub->add_option("--label", o->labels, "Legend label of each run, in order (repeatable; default: the directory names)")
      ->allow_extra_args(false);
  sub->add_option("--title", o->title, "Page title")->capture_default_str();
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario push --controller pid --duration 5 --out pid > /dev/null && balancebot sim --scenario push --controller lqr --duration 5 --out lqr > /dev/null  # two runs\n"
      "  balancebot compare pid lqr --label PID --label LQR --out push  # overlaid in push/report.html\n");
  sub->callback([o] {
    if (!o->labels.empty() && o->labels.size() != o->dirs.size())
      throw UsageError("compare: " + std::to_string(o->labels.size()) + " --label given for " + std::to_string(o->dirs.size()) +
                       " directories");
    const Config fallback = o->common.load();
    std::vector<ReportRun> runs;
    for (std::size_t i = 0; i < o->dirs.size(); ++i) {
      require_run("compare", o->dirs[i]);
      runs.push_back(load_checked_run_for_report(o->dirs[i], fallback, fallback_source(o->common)));
      if (!o->labels.empty()) runs.back().label = o->labels[i];
      if (runs.back().log.stopped_early) std::cerr << "balancebot: warning: " << runs.back().log.problem << "\n";
    }
    // Same directory names (a/run, b/run): tell them apart by their parents.
    for (std::size_t i = 0; i < runs.size() && o->labels.empty(); ++i)
      for (std::size_t j = 0; j < runs.size(); ++j)
        if (i != j && runs[i].label == runs[j].label) {
          for (std::size_t k = 0; k < runs.size(); ++k) runs[k].label = std::filesystem::path(o->dirs[k]).lexically_normal().string();
          break;
        }
    std::error_code ec;
    std::filesystem::create_directories(o->out, ec);
    if (ec) throw std::runtime_error("cannot create " + o->out + ": " + ec.message());
    const std::string out = (std::filesystem::path(o->out) / "report.html").string();
    write_report_html(out, runs, o->title);
    nlohmann::json j = {{"report_html", out}, {"runs", nlohmann::json::array()}};
    for (const auto& r : runs) j["runs"].push_back(run_json(r));
    if (o->common.json) {
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << "wrote " << out << " (" << runs.size() << " runs)\n";
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("report", setup_report);
BB_REGISTER_COMMAND("compare", setup_compare);
}  // namespace bb::app
