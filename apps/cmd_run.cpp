/// `balancebot run`: a mission on the robot through its drivers, or on the
/// simulated robot through the same drivers (--board pil); docs/robot.md.
#include "command.hpp"
#include "live_options.hpp"
#include "progress.hpp"
#include "run_outputs.hpp"

#include "balancebot/onboard/robot_run.hpp"
#include "balancebot/onboard/service.hpp"
#include "balancebot/robot/board.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <mutex>
#include <string_view>
#include <utility>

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
  std::string mcap_compression = "zstd";
  LiveCliOptions live;
  MocapSourceOptions mocap;
  std::string mocap_axes = "ned";
  std::string mocap_origin = "first";
  std::string service;      ///< --service FILE
  std::string pil_buttons;  ///< --pil-buttons FILE
};

/// The options --service takes from its file, refused on the command line.
constexpr const char* kServiceFileOptions[] = {"--config", "--set", "--mission", "--duration", "--waypoints", "--side", "--laps",
                                               "--direction", "--rc-calibration", "--fast", "--live", "--listen", "--mocap-udp",
                                               "--mocap-serial", "--json"};

/// `run --service FILE` (docs/service.md): the service loop, its runs'
/// folders completed as a run's are (report.html, telemetry.mcap with --mcap).
void run_service_command(CLI::App* sub, const RunCliOptions& o) {
  for (const char* opt : kServiceFileOptions)
    if (sub->count(opt) > 0) throw UsageError(std::string(opt) + " is not for --service (the service file and the robot configuration it names say it)");
  if (sub->count("--plant-set") > 0) throw UsageError("--plant-set is not for --service (a service's runs are the robot's, on its own configuration)");
  ServiceOptions so;
  so.service_path = o.service;
  so.base = o.run;
  so.base.board = sub->count("--board") > 0 ? o.run.board : "";
  if (sub->count("--rt-priority") > 0) so.base.rt_priority = o.rt_priority;
  so.base.supervise = !o.no_supervisor;
  if (!o.pil_buttons.empty()) {
    try {
      so.base.pil_buttons = load_button_script(o.pil_buttons);
    } catch (const ButtonScriptError& e) {
      throw UsageError(std::string("--pil-buttons ") + e.what());
    }
  }
  so.base.log = [](const std::string& text) { std::cerr << text << std::endl; };
  so.finish_run = [mcap = o.mcap, compression = o.mcap_compression](const std::string& dir, nlohmann::json& summary) {
    write_run_outputs(dir, mcap, summary, compression);
  };
  const int status = run_service(so);
  if (status != 0) throw SilentExit(status);
}

void print_run_text(std::ostream& os, const nlohmann::json& s) {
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
    os << "final pose (" << (s.value("truth_source", std::string()) == "mocap" ? "motion capture" : "simulated truth") << "): x = " << t.value("x", 0.0) << " m, y = " << t.value("y", 0.0) << " m, psi = " << t.value("psi", 0.0)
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
  add_seed_option(sub, r.seed, "pil: seed of the simulated sensors' noise");
  sub->add_option("--plant-set", r.plant_sets,
                  "pil: override a key of the simulated robot only, e.g. --plant-set robot.body_mass_kg=1.2 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_flag("--fast", r.fast, "pil: do not pace the ticks to the wall clock");
  sub->add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority of the control loop, 0 for none (default: runtime.rt_priority)");
  sub->add_option("--root", r.root, "Root directory the board's /sys and /dev paths are under (default /)")->type_name("DIR");
  sub->add_flag("--no-supervisor", o->no_supervisor, "Run without the supervisor process that cuts the motors when the control process dies");
  sub->add_flag("--mcap", o->mcap, "Also write DIR/telemetry.mcap");
  add_mcap_compression_option(sub, o->mcap_compression);
  add_live_options(sub, o->live);
  auto& m = o->mocap;
  sub->add_option("--mocap-udp", m.udp, "Truth from motion capture: relay frames as UDP datagrams on ADDR:PORT (port 0: any)")->type_name("ADDR:PORT");
  sub->add_option("--mocap-serial", m.serial, "Truth from motion capture: relay frames on a serial device (the XBee)")->type_name("DEVICE");
  sub->add_option("--mocap-baud", m.baud, "Serial speed for --mocap-serial")->capture_default_str()
      ->check(CLI::IsMember({9600, 19200, 38400, 57600, 115200, 230400}));
  sub->add_option("--mocap-axes", o->mocap_axes, "Axes of the frames: ned (the ROB 550 relay) or rep103 (x forward, y left, z up)")
      ->capture_default_str()->check(CLI::IsMember(live::kMocapAxesNames.all()));
  sub->add_option("--mocap-origin", o->mocap_origin, "first: truth relative to the first valid pose; world: the motion capture's frame")
      ->capture_default_str()->check(CLI::IsMember(kMocapOriginNames.all()));
  sub->add_option("--mocap-timeout", m.timeout_s, "Truth is absent after this long without a valid frame [s]")->capture_default_str();
  sub->add_flag("--pil-watchdog", o->run.pil_watchdog,
                "pil: the supervisor watches the loop's ticks (runtime.watchdog_periods) as on a robot; off by default on simulated devices");
  sub->add_flag("--pil-mocap", o->run.pil_mocap, "pil: send the simulated robot's pose as relay frames to the --mocap-udp port");
  sub->add_option("--service", o->service,
                  "Run as the robot's service with this service file (docs/service.md): wait disarmed, PAUSE arms and disarms, MODE selects the mission")
      ->type_name("FILE");
  sub->add_option("--pil-buttons", o->pil_buttons, "pil with --service: PAUSE and MODE over time, lines t_s,button,level (button pause or mode, level 1 or 0)")
      ->type_name("FILE");
  sub->footer(
      "\nExamples:\n"
      "  balancebot run --board pil --mission square --fast --out pil-square  # rehearse on simulated devices\n"
      "  sudo balancebot run --mission balance --out today                    # on the robot; Ctrl-C stops (not run by the tests)\n"
      "  sudo balancebot run --mission square --mocap-udp 0.0.0.0:5005        # judged by motion capture (not run by the tests)\n"
      "  sudo balancebot run --service /etc/balancebot/service.yaml           # the robot's service, as systemd starts it (not run by the tests)\n");
  sub->callback([o, sub] {
    if (!o->service.empty()) return run_service_command(sub, *o);
    if (!o->pil_buttons.empty()) throw UsageError("--pil-buttons needs --service (a run without it is armed by its start-up)");
    if (sub->count("--mcap-compression") > 0 && !o->mcap) throw UsageError("--mcap-compression needs --mcap");
    RobotRunOptions opts = o->run;
    opts.config_path = o->common.config_path;
    opts.sets = o->common.sets;
    opts.controller = parse_controller_option(o->controller);
    if (sub->count("--duration") > 0) opts.duration_s = o->duration;
    if (sub->count("--rt-priority") > 0) opts.rt_priority = o->rt_priority;
    opts.supervise = !o->no_supervisor;
    opts.live = live_station_options(sub, o->live);
    if (opts.live && opts.fast) throw UsageError("--live needs real time (the ground station drives and tunes a paced loop): drop --fast");
    if (sub->count("--mocap-udp") + sub->count("--mocap-serial") > 0) {
      MocapSourceOptions mo = o->mocap;
      mo.axes = live::kMocapAxesNames.parse(o->mocap_axes).value();  // CLI::IsMember checked the name
      mo.origin = kMocapOriginNames.parse(o->mocap_origin).value();
      opts.mocap = mo;
    } else {
      for (const char* opt : {"--mocap-baud", "--mocap-axes", "--mocap-origin", "--mocap-timeout"})
        if (sub->count(opt) > 0) throw UsageError(std::string(opt) + " needs --mocap-udp or --mocap-serial");
    }
    nlohmann::json summary;
    {
      // On a terminal: a status line (time, safety state, pitch, odometry
      // pose), rewritten from the control process's status thread; a log line
      // erases it first. The mutex orders the two threads' writes to stderr.
      ProgressLine line(ProgressLine::on_terminal(o->common.quiet));
      std::mutex stderr_mutex;
      opts.log = [&line, &stderr_mutex](const std::string& text) {
        std::lock_guard lock(stderr_mutex);
        line.finish();
        std::cerr << text << '\n';
      };
      if (line.enabled())
        opts.status = [&line, &stderr_mutex, mission = opts.mission](const TelemetryRow& row, double end_s) {
          std::string text = "run " + mission + ": " + loop_status_text(row);
          text += ", x = " + fixed_text(row.x, 2) + " m, y = " + fixed_text(row.y, 2) + " m";
          if (end_s > 0.0 && row.t >= 0.0) text += " (" + fixed_text(100.0 * std::min(row.t / end_s, 1.0), 0) + " % of " + num_text(end_s, 4) + " s)";
          std::lock_guard lock(stderr_mutex);
          line.show(text);
        };
      // The control process drew the line and has ended (however run_robot returns): erase it.
      struct ClearAtEnd {
        ProgressLine& line;
        ~ClearAtEnd() { line.clear(); }
      } clear_at_end{line};
      try {
        summary = run_robot(opts);
      } catch (const RobotRunError& e) {
        throw UsageError(e.text(cli_flag));
      } catch (const BoardError& e) {
        throw UsageError(e.what());
      }
    }
    write_run_outputs(opts.out_dir, o->mcap, summary, o->mcap_compression);
    if (o->common.json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      print_run_text(std::cout, summary);
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("run", setup_run);
}  // namespace bb::app
