/// `balancebot run`: a mission on the robot through its drivers, or on the
/// simulated robot through the same drivers (--board pil); docs/robot.md.
#include "command.hpp"
#include "live_options.hpp"
#include "run_outputs.hpp"

#include "balancebot/onboard/robot_run.hpp"
#include "balancebot/robot/board.hpp"

#include <iostream>
#include <memory>

namespace bb::app {
namespace {

struct RunCliOptions {
  CommonOptions common;
  RobotRunOptions run;
  std::string controller;
  double duration = 0.0;
  int rt_priority = 0;
  bool no_supervisor = false;
  bool mcap = false;
  LiveCliOptions live;
};

void print_text(std::ostream& os, const nlohmann::json& s) {
  os << "run " << s.value("mission", std::string("?")) << " on " << s.value("board", std::string("?")) << " ("
     << s.value("backend", std::string("?")) << "), controller " << s.value("controller", std::string("?")) << "\n";
  os << "ran " << s.value("duration_s", 0.0) << " s in " << s.value("ticks", 0) << " ticks";
  if (s.value("stopped_by_signal", false)) os << ", stopped by a signal";
  if (s.contains("deadline")) os << "; " << s["deadline"].value("overruns", 0) << " overruns, longest tick "
                                 << s["deadline"].value("max_tick_duration_s", 0.0) * 1e3 << " ms";
  os << "\n";
  if (s.contains("safety")) os << "safety: " << s["safety"].value("final_mode", std::string()) << " ("
                               << s["safety"].value("final_reason", std::string()) << ")\n";
  if (s.contains("square")) os << "square completed: " << (s["square"].value("completed", false) ? "yes" : "no") << "\n";
  if (s.contains("path")) os << "path RMS cross-track error: " << s["path"].value("rms_cross_track_m", 0.0) * 1e3 << " mm\n";
  if (s.contains("final_truth")) {
    const auto& t = s["final_truth"];
    os << "final pose (simulated truth): x = " << t.value("x", 0.0) << " m, y = " << t.value("y", 0.0) << " m, psi = " << t.value("psi", 0.0)
       << " rad\n";
  }
  print_outputs(os, s);
}

void setup_run(CLI::App& root) {
  auto o = std::make_shared<RunCliOptions>();
  CLI::App* sub = root.add_subcommand("run", "Run a mission on the robot through its drivers (--board pil: on simulated devices)");
  add_common_options(sub, o->common);
  auto& r = o->run;
  sub->add_option("--board", r.board,
                  "Board file, built-in name, or pil[:NAME] for processor in the loop (default: the built-in board --detect finds)")
      ->type_name("FILE|NAME|pil");
  sub->add_option("--mission", r.mission, "balance, square, waypoints or rc")->capture_default_str();
  sub->add_option("--controller", o->controller, "Balance controller: pid or lqr (default: control.controller)");
  sub->add_option("--duration", o->duration, "Seconds to run (default: until done or stopped; with pil the sim scenario's length)");
  sub->add_option("--out", r.out_dir, "Output directory (created if missing)")->capture_default_str();
  sub->add_option("--waypoints", r.waypoints_path, "waypoints: the path, CSV lines x_m,y_m[,heading_rad] or a YAML list (as sim --waypoints)");
  sub->add_option("--side", r.side_m, "square: side length [m]")->capture_default_str();
  sub->add_option("--laps", r.laps, "square: number of laps")->capture_default_str();
  sub->add_option("--direction", r.direction, "square: ccw or cw")->capture_default_str();
  sub->add_option("--rc-calibration", r.rc_calibration, "DSM calibration file written by rc-calibrate (default: nominal stick travel)");
  sub->add_option("--rc-script", r.rc_script, "pil: the radio's sticks (RC script lines t,throttle,turn[,arm]), sent as DSM frames");
  sub->add_option("--seed", r.seed, "pil: seed of the simulated sensors' noise")->capture_default_str();
  sub->add_flag("--fast", r.fast, "pil: do not pace the ticks to the wall clock");
  sub->add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority of the control loop, 0 for none (default: runtime.rt_priority)");
  sub->add_option("--root", r.root, "Root directory the board's /sys and /dev paths are under (default /)")->type_name("DIR");
  sub->add_flag("--no-supervisor", o->no_supervisor, "Run without the supervisor process that cuts the motors when the control process dies");
  sub->add_flag("--mcap", o->mcap, "Also write DIR/telemetry.mcap");
  add_live_options(sub, o->live);
  sub->footer(
      "\nExamples:\n"
      "  balancebot run --board pil --mission square --fast --out pil-square  # rehearse on simulated devices\n"
      "  sudo balancebot run --mission balance --out today                    # on the robot; Ctrl-C stops (not run by the tests)\n");
  sub->callback([o, sub] {
    RobotRunOptions opts = o->run;
    opts.config_path = o->common.config_path;
    opts.sets = o->common.sets;
    opts.controller = parse_controller_option(o->controller);
    if (sub->count("--duration") > 0) opts.duration_s = o->duration;
    if (sub->count("--rt-priority") > 0) opts.rt_priority = o->rt_priority;
    opts.supervise = !o->no_supervisor;
    opts.live = live_station_options(sub, o->live);
    if (opts.live && opts.fast) throw UsageError("--live needs real time (the ground station drives and tunes a paced loop): drop --fast");
    opts.log = [](const std::string& line) { std::cerr << line << '\n'; };
    nlohmann::json summary;
    try {
      summary = run_robot(opts);
    } catch (const RobotRunError& e) {
      throw UsageError(e.what());
    } catch (const BoardError& e) {
      throw UsageError(e.what());
    }
    write_run_outputs(opts.out_dir, o->mcap, summary);
    if (o->common.json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      print_text(std::cout, summary);
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("run", setup_run);
}  // namespace bb::app
