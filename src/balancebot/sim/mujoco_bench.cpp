// MuJoCo's bare loop: the seed robot built in MuJoCo (mujoco_model.hpp, the
// model the comparison checks the plant against) balanced for 300 simulated
// seconds, the yardstick of a simulated
// run's end-to-end cost (docs/simulator.md, "What a run costs"). Only the
// engine and a controller run: MuJoCo's RK4 at the plant's own step
// (sim.physics_rate_hz, 1 kHz for the seed robot), the motor law
// (Plant::motor_torque) at each RK4 stage through the control callback, and
// every control period (control.dt_s) the shipped LQR's duty -K x from
// MuJoCo's own state. No sensors, estimator, safety, telemetry or output:
// what a run adds to the physics is what the run's benchmarks measure.
//   Arg 0: the comparison's model: the rotors geared as the plant's (bodies of
//          their own tied to the wheels by equalities) and its solver
//          settings (tolerance 1e-12, the no-slip solver on: the wheels
//          neither slip nor sink measurably);
//   Arg 1: the lightest model the comparison holds for: the rotors as the
//          wheel hinges' armature (the large-ratio limit, within 1 % of the
//          plant at the seed's ratio) and MuJoCo's default solver settings
//          (tolerance 1e-8, no no-slip solver). The yardstick: the same
//          integrator (RK4) and step as the plant's.
//   Arg 2: that model with MuJoCo's default integrator (semi-implicit Euler)
//          in place of RK4, at the same step: a quarter of the work per step
//          and less accurate, the fastest MuJoCo runs this robot at 1 kHz.
// Fails (SkipWithError) if the robot is not upright at the end.
// BM_SimBalance300sEndToEnd (below): the program's 300 s balance run against it.
#include "balancebot/config/config.hpp"
#include "balancebot/control/lqr_gain.hpp"
#include "balancebot/sim/mujoco_model.hpp"
#include "balancebot/sim/plant.hpp"

#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace {

using namespace bb::mujoco_model;  // NOLINT: the model's names throughout

constexpr double kSimulatedS = 300.0;
constexpr double kInitialTiltRad = 0.05;
constexpr double kUprightRad = 0.05;  // |pitch| at the end below which the loop balanced

// One model compiled and held upright by the LQR for kSimulatedS from a
// kInitialTiltRad lean: run() does one 300 s loop and returns the final pitch.
class BareLoop {
 public:
  enum class Variant { comparison, lightest, lightest_euler };
  explicit BareLoop(Variant variant)
      : cfg_(bb::load_config("")), pc_(bb::plant_config(cfg_)), plant_(pc_),
        lqr_(bb::upright_lqr(cfg_.robot, cfg_.motors, cfg_.control)) {
    const double h = 1.0 / pc_.sim.physics_rate_hz;
    const bool lightest = variant != Variant::comparison;
    const Model spec = model(pc_, lightest ? Rotor::kArmature : Rotor::kGeared);
    loaded_ = load_model(pc_, spec, h, error_);
    if (!loaded_.model) return;
    if (lightest) {
      loaded_.model->opt.tolerance = 1e-8;
      loaded_.model->opt.noslip_iterations = 0;
    }
    if (variant == Variant::lightest_euler) loaded_.model->opt.integrator = mjINT_EULER;
    wheels_ = wheel_indices(loaded_.model.get());
    drive_.plant = &plant_;
    drive_.dof[0] = wheels_.dof[0];
    drive_.dof[1] = wheels_.dof[1];
    drive_.in.enabled = true;
    steps_per_tick_ = std::lround(cfg_.control.dt_s / h);
    ticks_ = std::lround(kSimulatedS / cfg_.control.dt_s);
  }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] double simulated_s() const { return static_cast<double>(ticks_) * cfg_.control.dt_s; }

  double run() {
    mjModel* const m = loaded_.model.get();
    mjData* const d = loaded_.data.get();
    const MotorCallback callback(drive_);
    mj_resetData(m, d);
    // Tilted forward about the axle: the free joint's quaternion (w, x, y, z).
    d->qpos[3] = std::cos(kInitialTiltRad / 2.0);
    d->qpos[5] = std::sin(kInitialTiltRad / 2.0);
    constexpr int kPitchDof = 4;  // the free joint's angular velocity about the body's y axis (its own frame)
    const auto& K = lqr_.K;
    for (long k = 0; k < ticks_; ++k) {
      const double theta = attitude(d).theta_rad;
      const double theta_dot = d->qvel[kPitchDof];
      const double phi = 0.5 * (d->qpos[wheels_.qpos[0]] + d->qpos[wheels_.qpos[1]]) + theta;
      const double phi_dot = 0.5 * (d->qvel[wheels_.dof[0]] + d->qvel[wheels_.dof[1]]) + theta_dot;
      const double u = std::clamp(-(K[0] * theta + K[1] * theta_dot + K[2] * phi + K[3] * phi_dot), -1.0, 1.0);
      drive_.in.duty_left = u;
      drive_.in.duty_right = u;
      for (long i = 0; i < steps_per_tick_; ++i) mj_step(m, d);
    }
    return attitude(d).theta_rad;
  }

 private:
  bb::Config cfg_;
  bb::PlantConfig pc_;
  bb::Plant plant_;  // for its motor law only
  bb::LqrDesign lqr_;
  std::string error_;
  Loaded loaded_;
  WheelIndices wheels_;
  MotorDrive drive_;
  long steps_per_tick_ = 0, ticks_ = 0;
};

void BM_MujocoBareLoop300s(benchmark::State& state) {
  BareLoop loop(static_cast<BareLoop::Variant>(state.range(0)));
  if (!loop.error().empty()) {
    state.SkipWithError(("MuJoCo: " + loop.error()).c_str());
    return;
  }
  double simulated = 0.0, last_theta = 0.0;
  for (auto _ : state) {
    last_theta = loop.run();
    simulated += loop.simulated_s();
  }
  if (!(std::abs(last_theta) < kUprightRad)) state.SkipWithError("the robot did not stay upright in MuJoCo");
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MujocoBareLoop300s)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// A variant's bare loop, timed once in this process (wall clock); NaN if it
// cannot be built or the robot falls in it.
double mujoco_bare_loop_s(BareLoop::Variant variant) {
  BareLoop loop(variant);
  if (!loop.error().empty()) return std::nan("");
  const auto t0 = std::chrono::steady_clock::now();
  const double theta = loop.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return std::abs(theta) < kUprightRad ? wall : std::nan("");
}
double mujoco_lightest_s() {
  static const double s = mujoco_bare_loop_s(BareLoop::Variant::lightest);
  return s;
}
double mujoco_lightest_euler_s() {
  static const double s = mujoco_bare_loop_s(BareLoop::Variant::lightest_euler);
  return s;
}
// Runs `balancebot ARGS...` (the built program), its output to /dev/null;
// true if it exits 0.
bool run_program(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, BB_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// A 300 s balance run end to end, as a user starts it: `balancebot sim
// --scenario balance --duration 300 --out DIR`, the process started, the
// configuration read, the run simulated and telemetry.csv, summary.json,
// config.yaml and report.html written. of_mujoco: its wall time over the
// lightest MuJoCo model's bare loop over the same 300 s, RK4 at the same step
// as the plant's (target: at most 0.2); of_mujoco_euler: over that model with
// MuJoCo's Euler integrator.
void BM_SimBalance300sEndToEnd(benchmark::State& state) {
  char dir[] = "/tmp/bb_end_to_end_XXXXXX";
  if (mkdtemp(dir) == nullptr) {
    state.SkipWithError("cannot make a temporary folder");
    return;
  }
  const std::string out = std::string(dir) + "/run";
  const double mujoco_s = mujoco_lightest_s();
  const double euler_s = mujoco_lightest_euler_s();
  if (std::isnan(mujoco_s) || std::isnan(euler_s)) {
    state.SkipWithError("MuJoCo's bare loop did not run (BM_MujocoBareLoop300s says why)");
    return;
  }
  double total = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!run_program({"balancebot", "sim", "--scenario", "balance", "--duration", "300", "--out", out})) {
      state.SkipWithError("balancebot sim failed");
      break;
    }
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  std::filesystem::remove_all(dir);
  const double mean = total / static_cast<double>(std::max<benchmark::IterationCount>(1, state.iterations()));
  state.counters["of_mujoco"] = mean / mujoco_s;
  state.counters["of_mujoco_euler"] = mean / euler_s;
  state.counters["mujoco_s"] = mujoco_s;
}
BENCHMARK(BM_SimBalance300sEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
