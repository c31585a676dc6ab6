/// `balancebot sim`: run a scenario on the simulated robot (docs/commands.md), writing
/// DIR/telemetry.csv, DIR/summary.json, DIR/config.yaml and DIR/report.html
/// (and DIR/telemetry.mcap with --mcap).
#include "command.hpp"
#include "live_options.hpp"
#include "progress.hpp"
#include "run_outputs.hpp"
#include "scenario_cli.hpp"

#include "balancebot/control/safety.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/runtime/stop_signals.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

namespace bb::app {
namespace {

struct SimCliOptions {
  ScenarioCliOptions run;
  bool list = false;
  LiveCliOptions live;
  std::string mcap_compression = "zstd";
};

void print_sim_text(std::ostream& os, const nlohmann::json& s) {
  os << "scenario " << s["scenario"].get<std::string>() << ", controller " << s["controller"].get<std::string>() << ", seed "
     << s["seed"].get<std::uint64_t>() << "\n";
  os << "simulated " << s["duration_s"].get<double>() << " s in " << s["ticks"].get<std::int64_t>() << " ticks";
  if (s["fell"].get<bool>()) os << "; the body touched the ground at t = " << s["fall_time_s"].get<double>() << " s";
  if (s.value("stopped_by_signal", false)) os << "; stopped by a signal";
  if (s.contains("safety_log") && s["safety_log"].contains("imu_bridged_ticks")) {
    const auto n = s["safety_log"]["imu_bridged_ticks"].get<std::int64_t>();
    os << "; the model bridged " << n << (n == 1 ? " IMU reading" : " IMU readings");
  }
  os << "\n";
  const auto& t = s["final_truth"];
  os << "final pose: x = " << t["x"].get<double>() << " m, y = " << t["y"].get<double>() << " m, psi = " << t["psi"].get<double>()
     << " rad, theta = " << t["theta"].get<double>() << " rad\n";
  print_outputs(os, s);
}

/// The progress line of a run: simulated time against the planned end, the
/// speed-up and the time left; with --realtime a status line (safety state,
/// pitch, position), the loop being paced to the wall clock.
std::function<void(const TelemetryRow&, double)> progress_display(ProgressLine& line, const ScenarioOptions& o) {
  if (!line.enabled()) return {};
  return [&line, realtime = o.realtime, name = o.scenario](const TelemetryRow& row, double end_s) {
    if (!line.due()) return;
    if (realtime) {
      line.show("sim " + name + ": " + loop_status_text(row) + ", x = " + fixed_text(row.true_x, 2) + " m");
      return;
    }
    std::string text = "sim " + name + ": t = " + fixed_text(row.t, 1) + " s";
    const double wall = line.elapsed_s();
    text += " of " + num_text(end_s, 4) + " s";
    if (end_s > 0.0) text += " (" + fixed_text(100.0 * std::min(row.t / end_s, 1.0), 0) + " %)";
    if (row.t > 0.0 && wall > 0.0) {
      const double rate = row.t / wall;  // simulated seconds per wall second
      text += ", " + num_text(rate, 3) + "x real time, ETA " + duration_text((end_s - row.t) / rate);
    }
    line.show(text);
  };
}

void setup_sim(CLI::App& root) {
  auto o = std::make_shared<SimCliOptions>();
  CLI::App* sub = root.add_subcommand("sim", "Run a scenario on the simulated robot: DIR/telemetry.csv and DIR/summary.json");
  add_scenario_options(sub, o->run);
  auto& s = o->run.scenario;
  sub->add_option("--out", s.out_dir, "Output directory (created if missing)")->capture_default_str();
  sub->add_flag("--mcap", s.mcap, "Also write DIR/telemetry.mcap");
  add_mcap_compression_option(sub, o->mcap_compression);
  sub->add_flag("--realtime", s.realtime, "Pace the loop to the wall clock, one tick per control period (as on the robot)");
  add_live_options(sub, o->live);
  sub->add_flag("--list", o->list, "List the scenarios and fault kinds and exit");
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario step-position --controller lqr --out runs/lqr  # a 0.3 m step; runs/lqr/report.html\n"
      "  balancebot sim --scenario square --side 0.5 --laps 2 --out runs/square   # odometry around a square\n");
  sub->callback([o, sub] {
    if (o->list) {
      std::cout << "Scenarios:\n";
      for (const auto& sc : scenarios()) std::cout << "  " << sc.name << ": " << scenario_cli_text(sc.description) << "\n";
      std::cout << "\nFault kinds (--fault KIND@T[:DURATION[:VALUE]]):\n" << fault_table_markdown();
      return;
    }
    ScenarioOptions opts = scenario_options_from_cli(sub, o->run);
    if (sub->count("--mcap-compression") > 0 && !opts.mcap) throw UsageError("--mcap-compression needs --mcap");
    // The ground station is composed here, at the edge: the scenario library knows only RunAttachment.
    if (const std::optional<StationOptions> live = live_station_options(sub, o->live))
      opts.live = [so = *live](const Config& config, const std::string& out_dir) { return attach_station(so, config, out_dir); };
    nlohmann::json summary;
    KeptTelemetry kept;  // the rows, for the report, so it need not read telemetry.csv back
    kept.max_rows = kReportMaxRows;
    opts.stop = &signal_stop_flag();
    {
      const StopOnSignals signals{SIGINT, SIGTERM};  // Ctrl-C ends the run as `run` does
      ProgressLine line(ProgressLine::on_terminal(o->run.common.quiet));
      opts.progress = progress_display(line, opts);
      try {
        summary = run_scenario(opts, kept);
      } catch (const ScenarioOptionError& e) {
        throw UsageError(e.text(cli_flag));
      }
    }
    write_run_outputs(opts.out_dir, opts.mcap, summary, o->mcap_compression, std::move(kept.log));
    if (o->run.common.json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      print_sim_text(std::cout, summary);
    }
    if (summary.contains("physics_diverged"))
      throw std::runtime_error("the simulated physics broke down at t = " + num_text(summary["duration_s"].get<double>()) +
                               " s (a state not finite, or faster than the robot can move): the run ended there as a failure; its rows so far, summary and report are in " +
                               opts.out_dir);
  });
}

}  // namespace
BB_REGISTER_COMMAND("sim", setup_sim);
}  // namespace bb::app
