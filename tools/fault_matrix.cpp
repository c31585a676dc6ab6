// balancebot_fault_matrix: the fault matrix of docs/safety.md. Runs every
// simulator fault kind (with the values that reach each reaction) in the
// balance, square and rc scenarios with both controllers and three seeds, and
// the fault-free scenarios (every scenario with a controller, three seeds,
// with the default and a noisier plant), each as `balancebot sim` would, in
// `--jobs` threads. Prints one JSON object per run (its summary.json's
// safety_log and the run's facts), in a fixed order; scripts/fault-matrix.py
// tabulates them into docs/safety.md.
//
//   balancebot_fault_matrix [--jobs N] [--rc-script FILE] [--set faults|clean|all]
#include "balancebot/scenarios/scenario.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

struct Run {
  std::string set;        // "faults" or "clean"
  std::string case_name;  // fault case or plant variant
  bb::ScenarioOptions options;
};

struct FaultCase {
  const char* name;
  const char* spec;  // --fault, at t = 5 s
};

// Every FaultKind, with the values that reach each reaction (docs/safety.md).
constexpr FaultCase kFaultCases[] = {
    {"push", "push@5"},
    {"push 1.5 N s", "push@5::1.5"},
    {"imu-dropout", "imu-dropout@5"},
    {"imu-nan", "imu-nan@5"},
    {"imu-stuck", "imu-stuck@5"},
    {"enc-left-stuck", "enc-left-stuck@5"},
    {"enc-right-stuck", "enc-right-stuck@5"},
    {"enc-left-jump", "enc-left-jump@5"},
    {"enc-right-jump", "enc-right-jump@5"},
    {"enc-left-jump 5000", "enc-left-jump@5::5000"},
    {"motor-left-fail", "motor-left-fail@5"},
    {"motor-right-fail", "motor-right-fail@5"},
    {"motor-left-weak", "motor-left-weak@5"},
    {"motor-right-weak", "motor-right-weak@5"},
    {"battery-sag 2 V", "battery-sag@5"},
    {"battery-sag 2.6 V", "battery-sag@5::2.6"},
    {"battery-sag 8 V", "battery-sag@5::8"},
    {"rc-loss", "rc-loss@5"},
};

std::vector<Run> make_runs(const std::string& which, const std::string& rc_script) {
  std::vector<Run> runs;
  const char* controllers[] = {"pid", "lqr"};
  const std::uint64_t seeds[] = {1, 2, 3};
  auto base = [&](const std::string& scenario, const char* controller, std::uint64_t seed) {
    bb::ScenarioOptions o;
    o.scenario = scenario;
    o.controller = std::string(controller) == "lqr" ? bb::ControllerKind::lqr : bb::ControllerKind::pid;
    o.seed = seed;
    if (scenario == "rc") o.rc_script = rc_script;
    o.after_fall_s = 1.0;
    return o;
  };
  if (which == "faults" || which == "all") {
    const std::pair<const char*, double> scen[] = {{"balance", 12.0}, {"square", 15.0}, {"rc", 14.0}};
    for (const auto& fc : kFaultCases)
      for (const char* ctl : controllers)
        for (const auto& [sc, dur] : scen)
          for (std::uint64_t seed : seeds) {
            bb::ScenarioOptions o = base(sc, ctl, seed);
            o.duration_s = dur;
            o.faults = {fc.spec};
            runs.push_back({"faults", fc.name, o});
          }
  }
  if (which == "clean" || which == "all") {
    const std::vector<std::pair<std::string, std::vector<std::string>>> plants = {
        {"default", {}},
        {"noisy",
         {"sim.battery.sensor_noise_v=0.05", "sim.battery.internal_resistance_ohm=0.2", "sim.imu.gyro_bias_radps=0.01",
          "sim.imu.gyro_bias_walk_radps_rts=0.0005", "sim.imu.accel_bias_mps2=0.05"}}};
    for (const auto& [pname, sets] : plants)
      for (const auto& sc : bb::scenarios()) {
        if (!sc.uses_controller) continue;
        if (sc.name == "waypoints") continue;  // needs a path file; the square runs the same planner and mission
        for (const char* ctl : controllers)
          for (std::uint64_t seed : seeds) {
            bb::ScenarioOptions o = base(std::string(sc.name), ctl, seed);
            o.plant_sets = sets;
            runs.push_back({"clean", pname, o});
          }
      }
  }
  return runs;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned jobs = std::max(1u, std::thread::hardware_concurrency());
  std::string rc_script = "examples/rc_drive.csv";
  std::string which = "all";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "balancebot_fault_matrix: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--jobs") {
      const long n = std::strtol(next().c_str(), nullptr, 10);
      if (n < 1 || n > 64) {
        std::cerr << "balancebot_fault_matrix: --jobs must be in [1, 64]\n";
        return 2;
      }
      jobs = static_cast<unsigned>(n);
    } else if (a == "--rc-script") {
      rc_script = next();
    } else if (a == "--set") {
      which = next();
      if (which != "faults" && which != "clean" && which != "all") {
        std::cerr << "balancebot_fault_matrix: --set must be faults, clean or all\n";
        return 2;
      }
    } else {
      std::cerr << "usage: balancebot_fault_matrix [--jobs N] [--rc-script FILE] [--set faults|clean|all]\n";
      return 2;
    }
  }
  const std::vector<Run> runs = make_runs(which, rc_script);
  std::vector<std::string> lines(runs.size());
  std::atomic<std::size_t> next_run{0};
  std::atomic<bool> failed{false};
  std::mutex err_mutex;
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (std::size_t k = next_run++; k < runs.size(); k = next_run++) {
      const Run& r = runs[k];
      try {
        const nlohmann::json s = bb::run_scenario(r.options, nullptr);
        nlohmann::json j = {{"set", r.set},
                            {"case", r.case_name},
                            {"scenario", r.options.scenario},
                            {"controller", s["controller"]},
                            {"seed", r.options.seed},
                            {"faults", s["faults"]},
                            {"fell", s["fell"]},
                            {"fall_time_s", s["fall_time_s"]},
                            {"duration_s", s["duration_s"]},
                            {"safety_log", s["safety_log"]}};
        lines[k] = j.dump();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(err_mutex);
        std::cerr << "balancebot_fault_matrix: " << r.set << " " << r.case_name << " " << r.options.scenario << ": " << e.what() << "\n";
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < jobs; ++i) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  for (const auto& l : lines)
    if (!l.empty()) std::cout << l << "\n";
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cerr << "balancebot_fault_matrix: " << runs.size() << " runs in " << secs << " s with " << jobs << " threads\n";
  return failed ? 1 : 0;
}
