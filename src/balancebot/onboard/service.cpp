#include "balancebot/onboard/service.hpp"

#include "balancebot/core/atomic_file.hpp"
#include "balancebot/robot/board.hpp"
#include "balancebot/robot/detect.hpp"
#include "balancebot/robot/fake_tree.hpp"
#include "balancebot/robot/panel.hpp"
#include "balancebot/runtime/stop_signals.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

namespace bb {

namespace fs = std::filesystem;

namespace {


void say_service(const ServiceOptions& o, const std::string& line) {
  if (o.base.log) o.base.log(line);
}

bool is_pil(const std::string& board) { return board == "pil" || board.rfind("pil:", 0) == 0; }

/// What the service runs: the checked file and the options of every run but the mission's.
struct Prepared {
  ServiceFile file;
  RobotRunOptions run;
  bool pil = false;
};

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// The service file, then every mission of its list checked as run_robot()
/// will run it (configuration, board, the mission's options): nothing written before.
Prepared prepare(const ServiceOptions& o) {
  Prepared p;
  p.file = load_service_file(o.service_path);
  p.run = o.base;
  if (p.run.board.empty() && p.file.board != "auto") p.run.board = p.file.board;
  p.pil = is_pil(p.run.board);
  p.run.config_path = p.file.config;
  p.run.side_m = p.file.square.side_m;
  p.run.laps = p.file.square.laps;
  p.run.direction = to_string(p.file.square.direction);
  p.run.rc_calibration = p.file.rc_calibration;
  p.run.service = true;
  if (p.pil) p.run.pil_devices_dir = (fs::path(o.base.out_dir) / "devices").string();
  for (const std::string& m : p.file.missions) {
    RobotRunOptions r = p.run;
    r.mission = m;
    check_robot_run(r);
  }
  return p;
}

/// The runs folder, and what an earlier process left half-written in it removed.
void open_runs_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw std::runtime_error("runs_dir " + dir + " cannot be made: " + (ec ? ec.message() : "not a directory"));
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(".incoming-", 0) == 0) fs::remove_all(e.path(), ec);
}

/// The board whose red LED tells of a bad configuration: the one the service
/// would run if it loads, else the built-in board `board --detect` finds.
std::optional<Board> board_for_refusal(const ServiceOptions& o) {
  std::string name = o.base.board;
  if (is_pil(name)) name = name.size() > 4 ? name.substr(4) : "bbblue-5x";
  if (name.empty()) {
    try {
      const ServiceFile f = load_service_file(o.service_path);
      if (f.board != "auto") name = f.board;
    } catch (const std::exception&) {
    }
  }
  try {
    if (!name.empty()) return load_board(name);
  } catch (const std::exception&) {
  }
  try {
    for (const auto& c : detect_builtin_boards(o.base.root))
      if (c.matches()) return load_board(c.board);
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

/// The red LED, if any can be opened (in pil on the simulated devices, written first).
std::unique_ptr<Led> refusal_led(const ServiceOptions& o, std::string& where) {
  const std::optional<Board> b = board_for_refusal(o);
  if (!b) {
    where = "no board found to blink a LED on";
    return nullptr;
  }
  std::string root = o.base.root;
  try {
    if (is_pil(o.base.board)) {
      root = (fs::path(o.base.out_dir) / "devices").string();
      write_fake_tree(*b, root);
    }
    auto led = std::make_unique<SysfsLed>(root, b->leds.red, "red LED");
    where = (fs::path(root) / fs::path(b->leds.red).relative_path() / "brightness").lexically_normal().string();
    return led;
  } catch (const std::exception& e) {
    where = std::string("the red LED cannot be opened: ") + e.what();
    return nullptr;
  }
}

/// A bad configuration (or a failed run, `cause`): says why, blinks the red
/// LED (0.25 s on, 0.25 s off) until a signal, returns 1.
int refuse(const ServiceOptions& o, const std::string& why, const std::string& cause = "the configuration is bad") {
  say_service(o, "service: not arming: " + why);
  std::string where;
  std::unique_ptr<Led> led = refusal_led(o, where);
  say_service(o, led ? "service: blinking the red LED (" + where + ") until stopped" : "service: " + where + "; waiting until stopped");
  bool on = true;
  while (!signal_stop_flag().load()) {
    if (led) (void)led->set(on);
    on = !on;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  if (led) (void)led->set(false);
  say_service(o, "service: stopped by a signal; exit status 1 (" + cause + ")");
  return 1;
}

/// Local time: YYYYmmdd-HHMMSS (a run folder's name) or, with `clock`, HH:MM:SS.
std::string local_stamp(std::chrono::system_clock::time_point t, bool clock = false) {
  const std::time_t tt = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  ::localtime_r(&tt, &tm);
  char buf[32];
  const std::size_t n = clock ? std::strftime(buf, sizeof buf, "%H:%M:%S", &tm) : std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return n ? std::string(buf, n) : std::string("?");
}

std::string seconds_text(double s) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << s;
  return os.str();
}

/// summary.json's output paths moved from the temporary folder to the run's own.
void retarget_outputs(nlohmann::json& s, const std::string& from, const std::string& to) {
  if (!s.contains("outputs") || !s["outputs"].is_object()) return;
  for (auto& [k, v] : s["outputs"].items())
    if (v.is_string() && v.get<std::string>().rfind(from, 0) == 0) v = to + v.get<std::string>().substr(from.size());
}

/// The service's loop: one run_robot() per turn.
class Service {
 public:
  Service(const ServiceOptions& o, Prepared p) : o_(o), p_(std::move(p)) {
    incoming_ = (fs::path(p_.file.runs_dir) / (".incoming-" + std::to_string(::getpid()))).string();
  }

  int run() {
    say_service(o_, "service: ready, disarmed; missions " + joined(p_.file.missions) + " (MODE selects, PAUSE arms and disarms); " +
                selected_text() + "; config " + p_.file.config + "; runs in " + p_.file.runs_dir + ", newest " +
                std::to_string(p_.file.keep_runs) + " kept");
    while (!signal_stop_flag().load()) {
      const std::optional<nlohmann::json> s = one_run();
      if (!s) return failed_ ? refuse(o_, failure_, "a run failed") : 0;
      if (!next(*s)) break;
    }
    say_service(o_, "service: stopped" + std::string(signal_stop_flag().load() || stopped_by_signal_ ? " by a signal" : ""));
    return 0;
  }

 private:
  std::string selected_text() const {
    return "mission " + std::to_string(index_ + 1) + " of " + std::to_string(p_.file.missions.size()) + " selected: " +
           p_.file.missions[static_cast<std::size_t>(index_)];
  }

  /// One run; nullopt when the service must end (the button script is over, or the run failed).
  std::optional<nlohmann::json> one_run() {
    RobotRunOptions r = p_.run;
    r.mission = p_.file.missions[static_cast<std::size_t>(index_)];
    r.service_mission = index_;
    r.out_dir = incoming_;
    if (p_.pil && !r.pil_buttons.empty()) {
      // The script's clock is the runs' loop time, summed: the set-up between
      // runs (a few tenths of a second, more on a slow or loaded machine or
      // under the sanitizers) does not count, so a press lands at the same
      // point of a run wherever the rehearsal runs.
      const double left = button_script_end_s(r.pil_buttons) + 1.0 - loop_s_;
      if (left <= 0.0) {
        say_service(o_, "service: the button script has ended");
        return std::nullopt;
      }
      r.pil_buttons_offset_s = loop_s_;
      r.duration_s = left;
    }
    std::error_code ec;
    fs::remove_all(incoming_, ec);
    try {
      nlohmann::json s = run_robot(r);
      loop_s_ += s.value("duration_s", 0.0);
      return s;
    } catch (const std::exception& e) {
      failed_ = true;
      failure_ = std::string("the run failed: ") + e.what() + keep_failed();
      return std::nullopt;
    }
  }

  /// A failed run's files, if its telemetry was started, kept as a run folder
  /// (the summary run_robot() wrote says how it ended); else dropped.
  std::string keep_failed() {
    std::error_code ec;
    if (!fs::exists(fs::path(incoming_) / "telemetry.csv", ec)) {
      fs::remove_all(incoming_, ec);
      return "";
    }
    const std::string dir = unique_run_folder(p_.file.runs_dir, local_stamp(std::chrono::system_clock::now()));
    fs::rename(incoming_, dir, ec);
    if (ec) return "; its files are in " + incoming_;
    (void)rotate_runs(p_.file.runs_dir, p_.file.keep_runs);
    return "; its files are in " + dir;
  }

  /// After a run: its folder kept (armed) or dropped, the next mission after
  /// MODE; false when the service ends.
  bool next(nlohmann::json s) {
    const nlohmann::json sv = s.value("service", nlohmann::json::object());
    const std::string reason = sv.value("end_reason", std::string("?"));
    std::error_code ec;
    if (sv.value("armed", false)) {
      keep(s, sv.value("armed_at_s", 0.0), reason);
    } else {
      fs::remove_all(incoming_, ec);
    }
    stopped_by_signal_ = reason == "signal" || s.value("supervisor", nlohmann::json::object()).value("signal_forwarded", false);
    if (reason == "mode") {
      index_ = (index_ + 1) % static_cast<int>(p_.file.missions.size());
      say_service(o_, "service: MODE: " + selected_text());
    }
    if (stopped_by_signal_) return false;
    if (reason == "duration" && p_.pil && !p_.run.pil_buttons.empty()) {
      say_service(o_, "service: the button script has ended");
      return false;
    }
    return true;
  }

  /// The armed session's folder completed, renamed to its time, the oldest dropped.
  void keep(nlohmann::json& s, double armed_at_s, const std::string& reason) {
    const auto end = std::chrono::system_clock::now();
    const double armed_for = std::max(0.0, s.value("duration_s", 0.0) - armed_at_s);
    const auto armed = end - std::chrono::duration_cast<std::chrono::system_clock::duration>(std::chrono::duration<double>(armed_for));
    const std::string dir = unique_run_folder(p_.file.runs_dir, local_stamp(armed));
    if (o_.finish_run) o_.finish_run(incoming_, s);
    retarget_outputs(s, incoming_, dir);
    write_file_atomically((fs::path(incoming_) / "summary.json").string(), s.dump(2) + "\n");
    fs::rename(incoming_, dir);
    const std::vector<std::string> removed = rotate_runs(p_.file.runs_dir, p_.file.keep_runs);
    say_service(o_, "service: run " + fs::path(dir).filename().string() + " (" + s.value("mission", std::string("?")) + "): armed " +
                local_stamp(armed, true) + ", ended " + local_stamp(end, true) + " after " + seconds_text(armed_for) +
                " s: " + reason + "; outputs in " + dir +
                (removed.empty() ? "" : "; removed " + std::to_string(removed.size()) + " old run" + (removed.size() > 1 ? "s" : "")));
  }

  const ServiceOptions& o_;
  const Prepared p_;
  double loop_s_ = 0.0;  ///< the runs' loop time so far: the button script's clock (pil)
  std::string incoming_;
  int index_ = 0;
  bool failed_ = false;
  bool stopped_by_signal_ = false;
  std::string failure_;
};

}  // namespace

bool is_run_folder_name(const std::string& n) {
  auto digits = [&n](std::size_t from, std::size_t count) {
    return n.size() >= from + count && std::all_of(n.begin() + static_cast<long>(from), n.begin() + static_cast<long>(from + count), ::isdigit);
  };
  if (n.size() < 15 || !digits(0, 8) || n[8] != '-' || !digits(9, 6)) return false;
  if (n.size() == 15) return true;
  // The -N of runs armed in the same second: at most 9 digits, so that it
  // reads as a number (a stray folder with a longer one is not a run's).
  return n[15] == '-' && n.size() > 16 && n.size() <= 25 && digits(16, n.size() - 16);
}

std::vector<std::string> rotate_runs(const std::string& dir, int keep) {
  std::vector<std::string> runs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory() && is_run_folder_name(e.path().filename().string())) runs.push_back(e.path().filename().string());
  // By time, then by the -N of runs armed in the same second.
  auto key = [](const std::string& n) { return std::make_pair(n.substr(0, 15), n.size() > 16 ? std::stol(n.substr(16)) : 1L); };
  std::sort(runs.begin(), runs.end(), [&key](const std::string& a, const std::string& b) { return key(a) < key(b); });
  std::vector<std::string> removed;
  for (std::size_t i = 0; i + static_cast<std::size_t>(keep) < runs.size(); ++i) {
    fs::remove_all(fs::path(dir) / runs[i]);
    removed.push_back(runs[i]);
  }
  return removed;
}

std::string unique_run_folder(const std::string& dir, const std::string& stamp) {
  fs::path p = fs::path(dir) / stamp;
  for (int n = 2; fs::exists(p); ++n) p = fs::path(dir) / (stamp + "-" + std::to_string(n));
  return p.string();
}

int run_service(const ServiceOptions& o) {
  StopOnSignals signals({SIGINT, SIGTERM, SIGHUP, SIGQUIT});
  std::optional<Prepared> p;
  try {
    p = prepare(o);
    open_runs_dir(p->file.runs_dir);
  } catch (const std::exception& e) {
    return refuse(o, e.what());
  }
  return Service(o, std::move(*p)).run();
}

}  // namespace bb
