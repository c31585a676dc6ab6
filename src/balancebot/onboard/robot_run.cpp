#include "balancebot/onboard/robot_run.hpp"
#include "balancebot/onboard/panel_mission.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/analysis/run_metrics.hpp"
#include "balancebot/core/suggest.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/io/telemetry_tap.hpp"
#include "balancebot/io/telemetry_writer.hpp"
#include "balancebot/missions/input_files.hpp"
#include "balancebot/missions/missions.hpp"
#include "balancebot/missions/startup.hpp"
#include "balancebot/missions/summaries.hpp"
#include "balancebot/pil/pil_world.hpp"
#include "balancebot/planning/rtr.hpp"
#include "balancebot/robot/board.hpp"
#include "balancebot/robot/detect.hpp"
#include "balancebot/robot/dsm_calibration_file.hpp"
#include "balancebot/robot/dsm_receiver.hpp"
#include "balancebot/robot/fake_kernel.hpp"
#include "balancebot/robot/fake_tree.hpp"
#include "balancebot/robot/motor.hpp"
#include "balancebot/robot/panel.hpp"
#include "balancebot/robot/realtime.hpp"
#include "balancebot/robot/robot_backend.hpp"
#include "balancebot/robot/supervisor.hpp"
#include "balancebot/runtime/runtime.hpp"
#include "balancebot/runtime/stop_signals.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <optional>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

namespace bb {

namespace fs = std::filesystem;

namespace {

/// A long run without --duration: stopped by a signal (or PAUSE and a signal).
constexpr double kUntilStopped_s = 1e9;

const std::string kPilPrefix = "pil";
const std::string kPilDefaultBoard = "bbblue-5x";

struct Plan {
  Board board;
  bool pil = false;
  std::string root;        ///< devices root
  Config config;
  Config plant;            ///< pil: the simulated robot (config with --plant-set)
  double duration_s = kUntilStopped_s;
  std::vector<RcScriptLine> rc_script;
  DsmCalibration rc_calibration;
  std::vector<Waypoint> waypoints;
};

void say_run(const RobotRunOptions& o, const std::string& line) {
  if (o.log) o.log(line);
}

/// RobotRunOptions::status: a thread that hands the newest row of a
/// LatestRowTap to the display every 0.2 s, until destroyed. Started before the
/// loop takes SCHED_FIFO, so it keeps the normal policy.
class StatusThread {
 public:
  StatusThread(std::function<void(const TelemetryRow&, double)> show, double end_s) : show_(std::move(show)), end_s_(end_s) {
    thread_ = std::thread([this] { loop(); });
  }
  StatusThread(const StatusThread&) = delete;
  StatusThread& operator=(const StatusThread&) = delete;
  ~StatusThread() { stop(); }

  LatestRowTap& tap() { return tap_; }

  void stop() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    TelemetryRow row;
    while (!wake_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stop_; }))
      if (tap_.take_newest(row)) show_(row, end_s_);
  }

  std::function<void(const TelemetryRow&, double)> show_;
  double end_s_;
  LatestRowTap tap_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

/// The loop's beats go to the supervisor's shared page (robot/supervisor.hpp).
class SupervisorHeartbeat final : public LoopHeartbeat {
 public:
  explicit SupervisorHeartbeat(Heartbeat& hb) : hb_(hb) {}
  void beat() noexcept override { hb_.beat(); }
  void rest() noexcept override { hb_.rest(); }

 private:
  Heartbeat& hb_;
};

/// The supervisor's watch of the loop: runtime.watchdog_periods control
/// periods without a tick. Off with --fast (the loop is not paced by the wall
/// clock there), without the supervisor, and on simulated devices unless
/// --pil-watchdog asks for it.
double watchdog_timeout_s(const RobotRunOptions& o, const Plan& p) {
  if (!o.supervise || o.fast || (p.pil && !o.pil_watchdog)) return 0.0;
  return p.config.runtime.watchdog_periods * p.config.control.dt_s;
}

/// The loop's SCHED_FIFO priority (0: the normal scheduler). --fast is not
/// paced by the wall clock: at SCHED_FIFO a loop that never sleeps would take
/// a core from everything else on the machine, other runs' real-time loops
/// included, so it keeps the normal policy.
int loop_rt_priority(const RobotRunOptions& o, const Config& cfg) { return o.fast ? 0 : o.rt_priority.value_or(cfg.runtime.rt_priority); }

Board pick_board(const RobotRunOptions& o, bool& pil) {
  pil = o.board == kPilPrefix || o.board.rfind(kPilPrefix + ":", 0) == 0;
  if (pil) return load_board(o.board.size() > kPilPrefix.size() ? o.board.substr(kPilPrefix.size() + 1) : kPilDefaultBoard);
  if (!o.board.empty()) return load_board(o.board);
  for (const auto& c : detect_builtin_boards(o.root))
    if (c.matches()) return load_board(c.board);
  throw RobotRunError("run: no built-in board matches this machine (balancebot board --detect says why): give {board} FILE|NAME, or {board} pil to rehearse on simulated devices");
}

Plan make_plan(const RobotRunOptions& o) {
  Plan p;
  const auto& missions = robot_missions();
  if (std::find(missions.begin(), missions.end(), o.mission) == missions.end())
    throw RobotRunError("{mission} must be one of balance, square, waypoints, rc; got '" + field_literal(o.mission) + "'" + field_literal(did_you_mean(o.mission, missions)));
  p.board = pick_board(o, p.pil);
  p.config = load_config(o.config_path, o.sets);
  if (o.controller) p.config.control.controller = *o.controller;
  if (!p.pil && !o.plant_sets.empty()) throw RobotRunError("{plant_sets} needs {board} pil (it sets the simulated robot's keys)");
  if (p.pil) p.plant = load_plant_config(o.config_path, o.sets, "", o.plant_sets);
  if (o.duration_s && !(*o.duration_s > 0.0 && std::isfinite(*o.duration_s))) throw RobotRunError("{duration_s} must be > 0 (s)");
  if (o.rt_priority && (*o.rt_priority < 0 || *o.rt_priority > 98)) throw RobotRunError("{rt_priority} must be in 0..98");
  if (!p.pil && o.fast) throw RobotRunError("{fast} needs {board} pil (a real robot runs at its own pace)");
  if (!p.pil && !o.rc_script.empty()) throw RobotRunError("{rc_script} needs {board} pil (on the robot the radio drives)");
  if (p.pil && o.root != "/") throw RobotRunError("{root} is for a real board; {board} pil puts its devices under DIR/devices/");
  if (o.mission == "rc" && p.pil && o.rc_script.empty()) throw RobotRunError("mission rc with {board} pil needs {rc_script} FILE (the radio's sticks)");
  if (o.mission == "rc" && o.fast) throw RobotRunError("mission rc needs real time (the DSM frames are timed on the wall clock): drop {fast}");
  if (o.mission == "waypoints" && o.waypoints_path.empty()) throw RobotRunError("mission waypoints needs {waypoints_path} FILE");
  if (o.mission != "waypoints" && !o.waypoints_path.empty()) throw RobotRunError("{waypoints_path} is for mission waypoints");
  if (o.mission == "square") {
    if (!(o.side_m > 0.0) || !std::isfinite(o.side_m)) throw RobotRunError("{side_m} must be > 0 (m)");
    if (o.laps < 1) throw RobotRunError("{laps} must be >= 1");
    if (o.direction != "ccw" && o.direction != "cw") throw RobotRunError("{direction} must be ccw or cw, got '" + field_literal(o.direction) + "'");
    p.waypoints = square_waypoints(o.side_m, o.laps, o.direction == "ccw");
  }
  if (o.mission == "waypoints") {
    try {
      p.waypoints = load_waypoints(o.waypoints_path);  // the same loader and messages as sim --waypoints
    } catch (const InputFileError& e) {
      throw RobotRunError("{waypoints_path} " + field_literal(e.what()));
    }
  }
  if (!o.rc_script.empty()) {
    try {
      p.rc_script = load_rc_script(o.rc_script);
    } catch (const InputFileError& e) {
      throw RobotRunError("{rc_script} " + field_literal(e.what()));
    }
  }
  if (o.mocap) {
    if (o.mocap->udp.empty() == o.mocap->serial.empty()) throw RobotRunError("give one of {mocap_udp} and {mocap_serial}, not both");
    if (!o.mocap->udp.empty()) {
      try {
        (void)parse_udp_endpoint(o.mocap->udp, "");
      } catch (const std::invalid_argument& e) {
        throw RobotRunError("{mocap_udp}" + field_literal(e.what()));
      }
    }
    if (!(o.mocap->timeout_s > 0.0) || !std::isfinite(o.mocap->timeout_s)) throw RobotRunError("{mocap_timeout_s} must be > 0 (s)");
  }
  if (o.pil_watchdog && !p.pil) throw RobotRunError("{pil_watchdog} needs {board} pil (on a robot the watchdog is on: runtime.watchdog_periods)");
  if (o.pil_watchdog && o.fast) throw RobotRunError("{pil_watchdog} needs real time (the watchdog watches the wall clock): drop {fast}");
  if (o.pil_mocap && !p.pil) throw RobotRunError("{pil_mocap} needs {board} pil (on the robot the motion-capture relay sends the poses)");
  if (o.pil_mocap && (!o.mocap || o.mocap->udp.empty())) throw RobotRunError("{pil_mocap} needs {mocap_udp} ADDR:PORT (the relay sends there)");
  if (o.pil_mocap && o.fast) throw RobotRunError("{pil_mocap} needs real time (pose time stamps are on the wall clock): drop {fast}");
  if (!o.rc_calibration.empty()) p.rc_calibration = load_dsm_calibration(o.rc_calibration);
  if (!o.pil_buttons.empty() && !p.pil) throw RobotRunError("{pil_buttons} needs {board} pil (on the robot the buttons are pressed by hand)");
  if (o.service && o.fast) throw RobotRunError("{service} needs real time (the buttons are pressed on the wall clock): drop {fast}");
  // With the data-ready edges gone the loop still ticks, once a data-ready
  // timeout, and sees a stale IMU (its safety reaction): the watchdog must
  // not take that for a hung loop.
  if (const double w = watchdog_timeout_s(o, p);
      w > 0.0 && p.board.imu.data_ready.mode == DataReadyMode::gpio && w < p.board.imu.data_ready.timeout_s + 0.5 * p.config.control.dt_s) {
    std::ostringstream os;
    os << "runtime.watchdog_periods " << p.config.runtime.watchdog_periods << " (" << w * 1e3 << " ms) is too short for the board's "
       << "imu.data_ready.timeout_s (" << p.board.imu.data_ready.timeout_s * 1e3 << " ms): it must exceed it by half a control period, "
       << "or a missing data-ready edge is taken for a hung loop; raise runtime.watchdog_periods or lower imu.data_ready.timeout_s";
    throw RobotRunError(os.str());
  }
  p.root = p.pil ? (o.pil_devices_dir.empty() ? (fs::path(o.out_dir) / "devices").string() : o.pil_devices_dir) : o.root;
  if (o.duration_s) {
    p.duration_s = *o.duration_s;
  } else if (p.pil && !o.service) {
    // In the loop, the simulator scenario's length (a path ends sooner, when done);
    // on the robot, until done or stopped.
    p.duration_s = mission_default_duration_s(o.mission);
  }
  return p;
}

/// The radio's sticks from an RC script, for the simulated DSM receiver.
PilRcFn script_rc(const std::vector<RcScriptLine>& script) {
  if (script.empty()) return {};
  return [script](double t, std::array<double, kRcChannels>& ch) {
    const RcScriptLine* line = rc_script_line_at(script, t);
    if (!line) return false;
    ch = line->channels;
    return line->valid;
  };
}

template <class T>
T try_open(const RobotRunOptions& o, const std::string& what, const std::function<T()>& open) {
  try {
    return open();
  } catch (const std::exception& e) {
    say_run(o, std::string("warning: ") + what + " not available, running without it: " + e.what());
    return T{};
  }
}

nlohmann::json stats_json(const RobotBackendStats& s) {
  return {{"imu_errors", s.imu_errors},           {"imu_stale", s.imu_stale},           {"imu_unpaced", s.imu_unpaced},
          {"ready_timeouts", s.ready_timeouts},   {"ready_errors", s.ready_errors},
          {"encoder_errors", s.encoder_errors},   {"battery_errors", s.battery_errors},
          {"imu_temp_c", s.temp_c}};
}

void write_json(const std::string& path, const nlohmann::json& j) { write_file_atomically(path, j.dump(2) + "\n"); }

/// The control process: everything from the drivers to summary.json.
/// The control process of `balancebot run`: its stages in the order it runs
/// them. The members are declared in the order the stages make them, so they
/// go in the reverse order (the loop's consumers before what they read from).
class ControlProcess {
 public:
  ControlProcess(const RobotRunOptions& o, const Plan& p, Heartbeat* heartbeat)
      : o_(o), p_(p), cfg_(p.config), dt_(p.config.control.dt_s), dir_(o.out_dir), pid_path_((dir_ / "run.pid").string()),
        tl_(balance_timeline(p.config)), heartbeat_(heartbeat) {}

  int run() {
    write_pid_and_handle_signals();
    start_station_and_status();
    open_devices();
    open_radio_and_panel();
    make_backends();
    make_mission();
    open_telemetry();
    loop();
    write_json((dir_ / "summary.json").string(), summary());
    std::error_code ec;
    fs::remove(pid_path_, ec);
    if (!failure_.empty()) {
      std::fprintf(stderr, "balancebot: run: %s\n", failure_.c_str());
      return 1;
    }
    return 0;
  }

 private:
  void write_pid_and_handle_signals() {
    {
      std::ofstream pid(pid_path_);
      pid << ::getpid() << "\n";
    }
    signals_.emplace(std::initializer_list<int>{SIGINT, SIGTERM, SIGHUP, SIGQUIT});
  }

  /// The ground station (--live) starts before the loop thread takes SCHED_FIFO,
  /// so its threads keep the normal policy and never compete with the loop.
  void start_station_and_status() {
    if (o_.live) {
      StationOptions so = *o_.live;
      so.gate_mission = false;  // the mission inside PAUSE and the LEDs waits for Start (LiveGatedMission)
      station_ = attach_station(so, cfg_, dir_.string());
    }
    if (o_.status) status_ = std::make_unique<StatusThread>(o_.status, p_.duration_s >= kUntilStopped_s ? 0.0 : p_.duration_s);
  }

  /// Devices: the real ones, or the simulated robot behind the same interfaces.
  void open_devices() {
    std::unique_ptr<RegisterBus> bus;
    if (p_.pil) {
      auto fake = make_fake_gpio(p_.board);
      auto mpu = make_fake_mpu(p_.board);
      SimOptions so;
      so.seed = o_.seed;
      so.control_dt_s = dt_;
      sim_ = std::make_unique<Simulator>(plant_config(p_.plant), so);
      sim_->reset(PlantState{});
      PilWorldOptions wo;
      wo.dt_s = dt_;
      wo.realtime = !o_.fast;
      wo.rc = script_rc(p_.rc_script);
      wo.rc_calibration = p_.rc_calibration;
      const bool hold = o_.mission == "balance" || o_.mission == "rc";
      if (o_.service)
        wo.hook = [this](Simulator& s, double t) { service_hook(s, t); };
      else if (hold || o_.pil_mocap)
        wo.hook = [tl = tl_, hold, &relay = relay_](Simulator& s, double t) {
          if (hold) hold_before_release(s, t, tl.release_s);
          if (relay) relay->send(s.truth(), t);
        };
      fake_gpio_ = fake.get();
      world_ = std::make_unique<PilWorld>(p_.board, p_.root, *sim_, *fake, *mpu, std::move(wo));
      gpio_ = std::move(fake);
      bus = std::move(mpu);
    } else {
      gpio_ = make_libgpiod_provider(p_.root);
    }
    devices_ = open_robot_devices(p_.board, p_.root, *gpio_, std::move(bus), 1.0 / dt_);
    if (world_) {
      auto r = std::make_unique<PilDataReady>(*world_, std::move(devices_.data_ready));
      pil_ready_ = r.get();
      devices_.data_ready = std::move(r);
    }
  }

  /// The service in the loop: the hand holds the robot upright until just
  /// after PAUSE armed it (as long after the arming as the scenario's release
  /// follows its arm command), and the button script drives PAUSE and MODE.
  void service_hook(Simulator& s, double t) {
    const double armed_at = panel_ ? panel_->armed_at_s() : -1.0;
    if (armed_at < 0.0 || t < armed_at + (tl_.release_s - tl_.arm_s)) s.hold(PlantState{}, 0.0);
    if (relay_) relay_->send(s.truth(), t);
    const double ts = t + o_.pil_buttons_offset_s;
    drive_button(p_.board.buttons.pause, button_pressed_at(o_.pil_buttons, PanelButton::pause, ts), pause_level_);
    drive_button(p_.board.buttons.mode, button_pressed_at(o_.pil_buttons, PanelButton::mode, ts), mode_level_);
  }

  /// A simulated button's line held at its pressed or released level (changed only when it changes).
  void drive_button(const GpioRef& ref, bool pressed, int& last) {
    if (last == static_cast<int>(pressed)) return;
    last = static_cast<int>(pressed);
    fake_gpio_->drive(ref.chip, ref.line, pressed != ref.active_low);
  }

  /// The radio (required for mission rc, optional otherwise), PAUSE, MODE
  /// in the service, and the LEDs (useful, not required).
  void open_radio_and_panel() {
    const std::string uart = world_ ? world_->dsm_device() : rooted(p_.root, p_.board.dsm.uart);
    auto open_radio = [&] {
      DsmReceiverConfig rc;
      rc.device = uart;
      rc.calibration = p_.rc_calibration;
      return std::make_unique<DsmReceiver>(rc);
    };
    if (o_.mission == "rc") {
      radio_ = open_radio();
    } else if (!world_) {
      radio_ = try_open<std::unique_ptr<DsmReceiver>>(o_, "DSM radio on " + uart, open_radio);
    }
    pause_ = try_open<std::unique_ptr<Button>>(
        o_, "PAUSE button", [&] { return std::make_unique<Button>(*gpio_, p_.board.buttons.pause, "PAUSE", cfg_.runtime.pause_debounce_s); });
    if (o_.service)
      mode_ = try_open<std::unique_ptr<Button>>(
          o_, "MODE button", [&] { return std::make_unique<Button>(*gpio_, p_.board.buttons.mode, "MODE", cfg_.runtime.pause_debounce_s); });
    red_ = try_open<std::unique_ptr<Led>>(o_, "red LED",
                                          [&] { return std::unique_ptr<Led>(std::make_unique<SysfsLed>(p_.root, p_.board.leds.red, "red LED")); });
    green_ = try_open<std::unique_ptr<Led>>(
        o_, "green LED", [&] { return std::unique_ptr<Led>(std::make_unique<SysfsLed>(p_.root, p_.board.leds.green, "green LED")); });
  }

  /// The robot's backend, in the loop the simulated world's, with motion capture's truth on top.
  void make_backends() {
    robot_ = std::make_unique<RobotBackend>(std::move(devices_), radio_.get(), dt_);
    if (world_) pil_backend_ = std::make_unique<PilBackend>(*robot_, *world_, pil_ready_, !o_.fast);
    Backend& device_backend = pil_backend_ ? static_cast<Backend&>(*pil_backend_) : *robot_;
    if (o_.mocap) {
      mocap_ = std::make_unique<MocapTruthBackend>(device_backend, *o_.mocap);
      say_run(o_, o_.mocap->udp.empty() ? "mocap: serial " + o_.mocap->serial : "mocap: udp port " + std::to_string(mocap_->udp_port()));
      if (o_.pil_mocap) relay_ = std::make_unique<PilMocapRelay>(mocap_->udp_port());
    }
    backend_ = mocap_ ? static_cast<Backend*>(mocap_.get()) : &device_backend;
  }

  /// The mission and its start-up, inside the ground station's gate and PAUSE.
  void make_mission() {
    ro_.dt_s = dt_;
    ro_.duration_s = p_.duration_s;
    ro_.stop_on_fall = p_.pil;  // in the loop, as in sim; a real robot's truth never says fallen
    ro_.params = cfg_.runtime;
    ro_.stop = &signal_stop_flag();
    const bool startup_arms = p_.pil && !o_.service;  // the service waits for PAUSE, in the loop too
    if (o_.mission == "balance") {
      mission_ = std::make_unique<HoldMission>();
      if (startup_arms) ro_.startup.arm_at_s = tl_.arm_s;
    } else if (o_.mission == "rc") {
      mission_ = std::make_unique<RcMission>(startup_arms ? tl_.release_s : 0.0);
      if (startup_arms) ro_.startup.arm_at_s = tl_.arm_s;
    } else {
      auto w = std::make_unique<WaypointMission>(cfg_.planning, p_.waypoints);
      path_ = w.get();
      mission_ = std::move(w);
      if (startup_arms) ro_.startup.pulse_until_armed = true;
    }
    if (station_) gated_ = std::make_unique<LiveGatedMission>(*mission_, station_->control());
    const PanelService service{o_.service, mode_.get(), o_.service_mission + 1};
    panel_ = std::make_unique<PanelMission>(gated_ ? static_cast<Mission&>(*gated_) : *mission_, pause_.get(), red_.get(), green_.get(), dt_,
                                            service);
  }

  /// The telemetry file, teed to the station and the status line. The
  /// mission's metrics take each row as it goes by (none is kept), so a run
  /// of any length has them.
  void open_telemetry() {
    csv_path_ = (dir_ / "telemetry.csv").string();
    if (path_)
      path_metrics_ = std::make_unique<PathTracker>(o_.mission == "waypoints" ? PathTracker::waypoints(*path_, p_.waypoints)
                                                                            : PathTracker::square(*path_, o_.side_m, o_.direction));
    // Only the mission's own metric is fed, on the robot's tick.
    if (path_metrics_) {
      ro_.observe = [this](const TelemetryRow& r) { path_metrics_->add(r); };
    } else if (o_.mission == "rc") {
      ro_.observe = [this](const TelemetryRow& r) { distance_.add(r); };
    } else {
      ro_.observe = [this](const TelemetryRow& r) { hold_.add(r); };
    }
    AsyncTelemetryOptions wopt;
    wopt.overflow = o_.fast ? AsyncTelemetryOptions::Overflow::wait : AsyncTelemetryOptions::Overflow::drop;
    writer_ = std::make_unique<AsyncTelemetryWriter>(csv_path_, wopt);
    ro_.sink = writer_.get();
    if (station_) {
      ro_.sink = station_->tee(writer_.get());
      ro_.requests = &station_->arm_requests();
      ro_.live = &station_->control();
    }
    if (status_) {
      status_->tap().set_inner(ro_.sink);
      ro_.sink = &status_->tap();
    }
  }

  /// Real time last, on this thread only: every helper thread (status line,
  /// DSM reader, telemetry writer, ground station) exists by now and keeps the
  /// normal policy it was created with; a thread created after this would
  /// inherit SCHED_FIFO. Then the loop, and everything stopped after it.
  void loop() {
    const ControlConstants constants = make_control_constants(cfg_);
    if (!o_.service)
      say_run(o_, "run: " + o_.mission + " on " + p_.board.name + (p_.pil ? " (processor in the loop, devices under " + p_.root + ")" : "") +
                ", controller " + std::string(to_string(cfg_.control.controller)) + "; pid " + std::to_string(::getpid()) + " in " + pid_path_);
    std::unique_ptr<SupervisorHeartbeat> beats;
    if (heartbeat_) beats = std::make_unique<SupervisorHeartbeat>(*heartbeat_);
    ro_.heartbeat = beats.get();
    rt_ = setup_realtime(loop_rt_priority(o_, cfg_));
    for (const auto& w : rt_.warnings) say_run(o_, "warning: " + w);
    threads_ = thread_policies();
    try {
      r_ = run_mission(*backend_, *panel_, constants, ro_);
    } catch (const std::exception& e) {
      failure_ = e.what();
    }
    if (status_) status_->stop();
    panel_->lights_off();
    if (station_) station_->stop();
    writer_->close();
  }

  nlohmann::json mocap_json() const {
    const auto& c = mocap_->counters();
    const MocapTruthStats& ms = mocap_->stats();
    nlohmann::json j = {{"source", o_.mocap->udp.empty() ? "serial " + o_.mocap->serial : "udp " + o_.mocap->udp},
                        {"frames", c.frames},
                        {"checksum_errors", c.checksum_errors},
                        {"skipped_bytes", c.skipped_bytes},
                        {"truncated", c.truncated},
                        {"read_errors", ms.read_errors},
                        {"ticks_with_truth", ms.ticks_with_truth},
                        {"ticks_without_truth", ms.ticks_without_truth},
                        {"origin", kMocapOriginNames.name(o_.mocap->origin)}};
    if (!ms.first_error.empty()) j["first_error"] = ms.first_error;
    if (ms.origin) j["origin_pose"] = {{"x", ms.origin->x_m}, {"y", ms.origin->y_m}, {"psi", ms.origin->psi_rad}};
    if (relay_) j["relay_frames_sent"] = relay_->sent();
    return j;
  }

  /// The mission's own keys: the hold's displacement, the rc drive's distance, the path's metrics.
  void mission_metrics(nlohmann::json& s) const {
    if (o_.mission == "balance" && r_.final_truth) {
      const HoldMetrics m = hold_.result();
      s["release_time_s"] = tl_.release_s;
      s["max_displacement_m"] = m.max_displacement_m;
      s["rms_displacement_m"] = m.rms_displacement_m;
      if (!r_.final_truth->pose_only) s["max_abs_theta_rad"] = m.max_abs_theta_rad;
    }
    if (o_.mission == "rc") s["distance_m"] = distance_.result();
    if (path_metrics_) {
      const nlohmann::json m = o_.mission == "waypoints"
                                   ? waypoints_metrics(*path_metrics_, *path_, p_.waypoints, o_.waypoints_path, cfg_, r_)
                                   : square_metrics(*path_metrics_, *path_, o_.side_m, o_.laps, o_.direction, cfg_, r_);
      for (const auto& [k, v] : m.items()) s[k] = v;
    }
  }

  /// Why a service run ended: the panel's reason, else a signal, the loop's failure, a fall or the duration.
  std::string service_end_reason() const {
    if (!panel_->end_reason().empty()) return panel_->end_reason();
    if (r_.stopped) return "signal";
    if (!failure_.empty()) return "failure";
    if (r_.fell) return "fell";
    return "duration";
  }

  /// summary.json.
  nlohmann::json summary() const {
    nlohmann::json s;
    s["command"] = "run";
    s["scenario"] = o_.mission;
    s["mission"] = o_.mission;
    s["board"] = p_.board.name;
    s["backend"] = p_.pil ? "pil" : "robot";
    s["controller"] = to_string(cfg_.control.controller);
    if (p_.pil) s["seed"] = o_.seed;
    s["duration_s"] = r_.end_time_s;
    s["ticks"] = r_.ticks;
    s["control_dt_s"] = dt_;
    s["stopped_by_signal"] = r_.stopped;
    if (!failure_.empty()) s["failure"] = failure_;
    if (mocap_ || p_.pil) s["truth_source"] = mocap_ ? "mocap" : "simulator";
    if (r_.final_truth) {
      const GroundTruth& g = *r_.final_truth;
      if (g.pose_only) {
        s["final_truth"] = {{"x", g.x_m}, {"y", g.y_m}, {"psi", g.psi_rad}, {"t", g.t_s}};
      } else {
        s["fell"] = r_.fell;
        s["final_truth"] = {{"x", g.x_m}, {"y", g.y_m}, {"psi", g.psi_rad}, {"theta", g.theta_rad}, {"phi", g.phi_rad}};
      }
    }
    if (mocap_) s["mocap"] = mocap_json();
    s["deadline"] = {{"overruns", r_.overruns}, {"max_tick_duration_s", r_.max_tick_duration_s}};
    s["realtime"] = {{"memory_locked", rt_.memory_locked}, {"fifo", rt_.fifo}, {"priority", rt_.priority}, {"warnings", rt_.warnings},
                     {"helper_threads", threads_.others}, {"helper_threads_realtime", threads_.others_realtime}};
    s["devices"] = stats_json(robot_->stats());
    if (world_) s["devices"]["dsm_frames_sent"] = world_->dsm_frames_sent();
    s["pause_presses"] = panel_->presses();
    if (o_.service) {
      const double armed_at = panel_->armed_at_s();
      s["service"] = {{"mission_index", o_.service_mission},
                      {"armed", armed_at >= 0.0},
                      {"armed_at_s", armed_at >= 0.0 ? nlohmann::json(armed_at) : nlohmann::json()},
                      {"end_reason", service_end_reason()}};
    }
    s["safety"] = safety_summary(r_);
    mission_metrics(s);
    s["telemetry_dropped_rows"] = writer_->dropped_rows();
    if (station_) s["live"] = station_->summary();
    s["outputs"] = {{"telemetry_csv", csv_path_},
                    {"config_yaml", (dir_ / "config.yaml").string()},
                    {"summary_json", (dir_ / "summary.json").string()}};
    return s;
  }

  const RobotRunOptions& o_;
  const Plan& p_;
  const Config& cfg_;
  const double dt_;
  const fs::path dir_;
  const std::string pid_path_;
  const BalanceTimeline tl_;
  Heartbeat* const heartbeat_;
  std::optional<StopOnSignals> signals_;  ///< the first stage's: a signal ends the loop at its next tick
  // In the order the stages make them (destroyed in reverse).
  std::unique_ptr<RunAttachment> station_;
  std::unique_ptr<StatusThread> status_;
  std::unique_ptr<GpioProvider> gpio_;
  std::unique_ptr<Simulator> sim_;
  std::unique_ptr<PilWorld> world_;
  std::unique_ptr<PilMocapRelay> relay_;  ///< made once the mocap port is bound; the world's hook sends through it
  RobotDevices devices_;
  PilDataReady* pil_ready_ = nullptr;
  std::unique_ptr<DsmReceiver> radio_;
  std::unique_ptr<Button> pause_;
  std::unique_ptr<Button> mode_;  ///< the service's
  FakeGpio* fake_gpio_ = nullptr;  ///< pil: gpio_'s simulated lines (the button script drives PAUSE and MODE)
  int pause_level_ = -1, mode_level_ = -1;  ///< pil: the levels the script drives now (-1: not yet driven)
  std::unique_ptr<Led> red_, green_;
  std::unique_ptr<RobotBackend> robot_;
  std::unique_ptr<PilBackend> pil_backend_;
  std::unique_ptr<MocapTruthBackend> mocap_;
  Backend* backend_ = nullptr;
  std::unique_ptr<Mission> mission_;
  WaypointMission* path_ = nullptr;
  RuntimeOptions ro_;
  std::unique_ptr<LiveGatedMission> gated_;
  std::unique_ptr<PanelMission> panel_;
  std::string csv_path_;
  HoldTracker hold_{tl_.release_s};
  DistanceTracker distance_;
  std::unique_ptr<PathTracker> path_metrics_;
  std::unique_ptr<AsyncTelemetryWriter> writer_;
  RealtimeStatus rt_;
  ThreadPolicies threads_;
  RunResult r_;
  std::string failure_;
};

int control_process(const RobotRunOptions& o, const Plan& p, Heartbeat* heartbeat) { return ControlProcess(o, p, heartbeat).run(); }

}  // namespace

const std::vector<std::string>& robot_missions() {
  static const std::vector<std::string> m = [] {
    std::vector<std::string> names;
    for (const auto& mission : shared_missions()) names.emplace_back(mission.name);
    return names;
  }();
  return m;
}

void check_robot_run(const RobotRunOptions& o) { (void)make_plan(o); }

nlohmann::json run_robot(const RobotRunOptions& o) {
  const Plan p = make_plan(o);
  const fs::path dir(o.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the output directory " + o.out_dir + ": " + ec.message());
  fs::remove(dir / "summary.json", ec);
  write_file_atomically((dir / "config.yaml").string(), dump_config_yaml(p.config));
  // The simulated robot's devices, with the kernel's rules for their files
  // (inherited by the control process).
  std::unique_ptr<FakeKernel> kernel;
  if (p.pil) {
    write_fake_tree(p.board, p.root);
    kernel = std::make_unique<FakeKernel>(p.root);
  }

  // The cut-off the supervisor performs when the control process ends.
  MotorCutoff cutoff;
  add_motor_cutoff(cutoff, p.root, p.board.motors);
  cutoff.prepare();

  SupervisedExit ex;
  const double watchdog_s = watchdog_timeout_s(o, p);
  std::unique_ptr<Heartbeat> heartbeat;
  if (watchdog_s > 0.0) heartbeat = std::make_unique<Heartbeat>();  // shared with the child: made before the fork
  if (o.supervise) {
    SupervisorOptions so;
    const int priority = loop_rt_priority(o, p.config);
    so.parent_rt_priority = priority > 0 ? priority + 1 : 0;
    so.heartbeat = heartbeat.get();
    so.heartbeat_timeout_s = watchdog_s;
    ex = run_supervised(cutoff, [&] { return control_process(o, p, heartbeat.get()); }, so);
  } else {
    ex.exit_code = control_process(o, p, nullptr);
    ex.failed_actions = cutoff.execute();
  }

  nlohmann::json s;
  const fs::path summary = dir / "summary.json";
  if (fs::exists(summary)) {
    std::ifstream in(summary);
    s = nlohmann::json::parse(in, nullptr, false);
    if (s.is_discarded()) s = nlohmann::json::object();
  }
  fs::remove(dir / "run.pid", ec);
  nlohmann::json sup = {{"supervised", o.supervise},
                        {"exit_status", ex.status()},
                        {"signal", ex.signal},
                        {"signal_forwarded", ex.forwarded},
                        {"cutoff_failed_actions", ex.failed_actions}};
  if (o.supervise) {
    sup["cutoff_ms"] = static_cast<double>(ex.cut_ns - ex.reaped_ns) * 1e-6;
    sup["parent_fifo"] = ex.parent_fifo;
    if (!ex.rt_warning.empty()) sup["rt_warning"] = ex.rt_warning;
    sup["watchdog_s"] = watchdog_s;
    sup["hung"] = ex.hung;
    if (ex.hung) sup["last_tick_to_cutoff_ms"] = static_cast<double>(ex.cut_ns - ex.last_beat_ns) * 1e-6;
  }
  if (!s.is_object() || s.empty()) {
    // The control process died before it could write its summary.
    s = nlohmann::json::object();
    s["command"] = "run";
    s["mission"] = o.mission;
    s["board"] = p.board.name;
    s["outputs"] = {{"telemetry_csv", (dir / "telemetry.csv").string()}, {"config_yaml", (dir / "config.yaml").string()}};
  }
  s["supervisor"] = sup;
  s["outputs"]["summary_json"] = summary.string();
  write_json(summary.string(), s);
  if (ex.status() != 0) {
    std::ostringstream os;
    os << "run: the control process ";
    if (ex.hung) {
      os << "stopped ticking (no tick for " << watchdog_s * 1e3 << " ms, runtime.watchdog_periods "
         << p.config.runtime.watchdog_periods << "; held by a debugger, deadlocked or looping) and was killed";
    } else if (ex.signal) {
      os << "was ended by signal " << ex.signal << " (" << strsignal(ex.signal) << ")";
    } else {
      os << "exited with status " << ex.exit_code;
    }
    os << "; motors cut off" << (ex.failed_actions ? " with " + std::to_string(ex.failed_actions) + " failed writes" : "");
    throw std::runtime_error(os.str());
  }
  return s;
}

}  // namespace bb
