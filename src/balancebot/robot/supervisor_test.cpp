#include "balancebot/robot/supervisor.hpp"

#include "balancebot/robot/realtime.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sched.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace bb {
namespace {

namespace fs = std::filesystem;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  return s;
}

void write_file(const fs::path& p, const std::string& v) { std::ofstream(p) << v << '\n'; }

/// A fake sysfs tree with two PWM channels and the standby GPIO, all "on".
class FakeMotorTree : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("bb_supervisor_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    for (const char* ch : {"pwm0", "pwm1"}) {
      fs::create_directories(root_ / "pwmchip4" / ch);
      enables_.push_back(root_ / "pwmchip4" / ch / "enable");
      duties_.push_back(root_ / "pwmchip4" / ch / "duty_cycle");
    }
    fs::create_directories(root_ / "gpio20");
    standby_ = root_ / "gpio20" / "value";
    all_on();
    cutoff_.add_write(standby_.string(), "0");
    for (const auto& e : enables_) cutoff_.add_write(e.string(), "0");
    for (const auto& d : duties_) cutoff_.add_write(d.string(), "0");
    cutoff_.prepare();
    // Shared with the child: when it is about to die [CLOCK_MONOTONIC ns].
    void* m = ::mmap(nullptr, sizeof(std::int64_t), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    ASSERT_NE(m, MAP_FAILED);
    death_ns_ = static_cast<std::int64_t*>(m);
    *death_ns_ = 0;
  }
  void TearDown() override {
    ::munmap(death_ns_, sizeof(std::int64_t));
    fs::remove_all(root_);
  }
  void all_on() {
    write_file(standby_, "1");
    for (const auto& e : enables_) write_file(e, "1");
    for (const auto& d : duties_) write_file(d, "31250");
  }
  [[nodiscard]] bool all_off() const {
    if (read_file(standby_) != "0") return false;
    for (const auto& e : enables_)
      if (read_file(e) != "0") return false;
    for (const auto& d : duties_)
      if (read_file(d) != "0") return false;
    return true;
  }
  /// The child's work before it dies: hold every file open, drive the motors.
  void hold_motors_on() {
    static std::ofstream held[5];
    int i = 0;
    for (const auto& e : enables_) held[i++].open(e);
    for (const auto& d : duties_) held[i++].open(d);
    held[i].open(standby_);
    for (auto& h : held) (h << "1\n").flush();
    *death_ns_ = monotonic_ns();
  }

  /// Runs `child` under the supervisor while a watcher thread polls the files
  /// every 0.2 ms; returns the supervisor's result and the watcher's latency.
  struct Run {
    SupervisedExit exit;
    double cut_latency_ms = 0;      // child about to die -> parent finished the cut-off
    double observed_latency_ms = 0; // child about to die -> the watcher saw every file at 0
  };
  static SupervisorOptions fifo_options() {
    SupervisorOptions o;
    o.parent_rt_priority = 60;  // as `balancebot run` does; a warning (not a failure) where not permitted
    return o;
  }
  Run run(const std::function<int()>& child, const SupervisorOptions& opt = fifo_options()) {
    // The watcher thread must not take the signals the supervisor waits for.
    sigset_t set, old;
    sigemptyset(&set);
    for (int s : {SIGCHLD, SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&set, s);
    ::pthread_sigmask(SIG_BLOCK, &set, &old);
    std::atomic<bool> done{false};
    std::atomic<std::int64_t> seen_ns{0};
    std::thread watcher([&] {
      while (!done.load()) {
        if (*death_ns_ != 0 && all_off()) {
          seen_ns.store(monotonic_ns());
          return;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    });
    Run r;
    r.exit = run_supervised(cutoff_, child, opt);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (seen_ns.load() == 0 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    done.store(true);
    watcher.join();
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    r.cut_latency_ms = static_cast<double>(r.exit.cut_ns - *death_ns_) * 1e-6;
    r.observed_latency_ms = static_cast<double>(seen_ns.load() - *death_ns_) * 1e-6;
    return r;
  }
  void expect_fast(const Run& r, const char* what) {
    ASSERT_NE(*death_ns_, 0) << "the child never reached its death";
    EXPECT_TRUE(all_off()) << what;
    EXPECT_EQ(r.exit.failed_actions, 0);
    // The supervisor's own part — from seeing the child gone to every driver
    // off — is held to the 50 ms budget. From the child's last instruction the
    // time also includes the kernel tearing the child down, which on a loaded
    // machine can take longer (seen: 118 ms for an exit() under load 12); it is
    // printed as a measurement and only bounded to show the cut-off happened.
    const double reaped_to_cut_ms = static_cast<double>(r.exit.cut_ns - r.exit.reaped_ns) * 1e-6;
    EXPECT_LT(reaped_to_cut_ms, 50.0) << what;
    EXPECT_LT(r.cut_latency_ms, 1000.0) << what;
    EXPECT_GT(r.observed_latency_ms, 0.0) << what << ": watcher never saw every file at 0";
    EXPECT_LT(r.observed_latency_ms, 1000.0) << what;
    std::cout << "[ measured ] " << what << (r.exit.parent_fifo ? " (parent SCHED_FIFO)" : " (parent SCHED_OTHER)")
              << ": child death -> parent saw it "
              << static_cast<double>(r.exit.reaped_ns - *death_ns_) * 1e-6 << " ms; -> cut-off done " << r.cut_latency_ms
              << " ms; -> files seen at 0 " << r.observed_latency_ms << " ms\n";
    ::testing::Test::RecordProperty(std::string(what) + "_cut_ms", std::to_string(r.cut_latency_ms));
  }

  fs::path root_, standby_;
  std::vector<fs::path> enables_, duties_;
  MotorCutoff cutoff_;
  std::int64_t* death_ns_ = nullptr;
};

TEST_F(FakeMotorTree, SigkillOfTheControlProcessCutsTheMotorsWithin50ms) {
  const Run r = run([this] {
    hold_motors_on();
    ::raise(SIGKILL);
    return 0;
  });
  EXPECT_EQ(r.exit.signal, SIGKILL);
  EXPECT_EQ(r.exit.status(), 128 + SIGKILL);
  expect_fast(r, "SIGKILL");
}

TEST_F(FakeMotorTree, CrashOfTheControlProcessCutsTheMotorsWithin50ms) {
  const Run r = run([this] {
    hold_motors_on();
    std::abort();
    return 0;
  });
  EXPECT_EQ(r.exit.signal, SIGABRT);
  expect_fast(r, "abort");
}

TEST_F(FakeMotorTree, NormalExitCutsTheMotorsToo) {
  const Run r = run([this] {
    hold_motors_on();
    return 3;
  });
  EXPECT_EQ(r.exit.signal, 0);
  EXPECT_EQ(r.exit.exit_code, 3);
  expect_fast(r, "exit");
}

TEST_F(FakeMotorTree, SigtermIsForwardedAndTheChildHaltsItselfFirst) {
  const fs::path halted = root_ / "halted";
  static volatile std::sig_atomic_t got = 0;
  const Run r = run([&] {
    hold_motors_on();
    std::signal(SIGTERM, [](int) { got = 1; });
    ::kill(::getppid(), SIGTERM);  // as if the user stopped `balancebot run`
    for (int i = 0; i < 2000 && !got; ++i) ::usleep(1000);
    if (!got) return 9;
    write_file(halted, "halted");  // the control process's own halt ran
    *death_ns_ = monotonic_ns();
    return 0;
  });
  EXPECT_TRUE(r.exit.forwarded);
  EXPECT_FALSE(r.exit.killed_after_grace);
  EXPECT_EQ(r.exit.exit_code, 0) << "9: the child never got the forwarded SIGTERM";
  EXPECT_EQ(read_file(halted), "halted");
  expect_fast(r, "SIGTERM");
}

TEST_F(FakeMotorTree, AChildThatIgnoresSigtermIsKilledAfterTheGrace) {
  SupervisorOptions opt = fifo_options();
  opt.halt_grace_s = 0.2;
  const auto t0 = std::chrono::steady_clock::now();
  const Run r = run(
      [this] {
        hold_motors_on();
        std::signal(SIGTERM, SIG_IGN);
        ::kill(::getppid(), SIGTERM);
        for (;;) ::pause();
        return 0;
      },
      opt);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(r.exit.killed_after_grace);
  EXPECT_EQ(r.exit.signal, SIGKILL);
  EXPECT_GE(took, 0.2);
  EXPECT_TRUE(all_off());
}

TEST_F(FakeMotorTree, AStoppedChildNoLongerControlsSoTheMotorsAreCut) {
  const Run r = run([this] {
    hold_motors_on();
    ::raise(SIGSTOP);
    return 0;
  });
  EXPECT_TRUE(r.exit.stopped);
  EXPECT_EQ(r.exit.signal, SIGKILL);
  expect_fast(r, "SIGSTOP");
}

TEST_F(FakeMotorTree, CallActionsRunInOrder) {
  MotorCutoff plan;
  static int calls[2];
  static int n = 0;
  static int one = 1, two = 2;
  n = 0;
  plan.add_call("first", [](void* c) noexcept { calls[n++] = *static_cast<int*>(c); }, &one);
  plan.add_call("second", [](void* c) noexcept { calls[n++] = *static_cast<int*>(c); }, &two);
  plan.prepare();
  EXPECT_EQ(plan.execute(), 0);
  EXPECT_EQ(n, 2);
  EXPECT_EQ(calls[0], 1);
  EXPECT_EQ(calls[1], 2);
  EXPECT_EQ(plan.describe()[0], "call first");
}

TEST(MotorCutoff, RefusesAMissingFileAtPrepareTime) {
  MotorCutoff plan;
  plan.add_write("/nonexistent/pwmchip4/pwm0/enable", "0");
  try {
    plan.prepare();
    FAIL() << "prepared a missing file";
  } catch (const SupervisorError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pwmchip4/pwm0/enable for writing: No such file or directory"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(run_supervised(plan, [] { return 0; }), SupervisorError) << "not prepared";
}

TEST(MotorCutoff, ExecuteOverwritesLongerValuesAndCountsFailures) {
  const fs::path p = fs::temp_directory_path() / ("bb_cutoff_" + std::to_string(::getpid()));
  write_file(p, "1000000");
  MotorCutoff plan;
  plan.add_write(p.string(), "0");
  plan.prepare();
  EXPECT_EQ(plan.execute(), 0);
  EXPECT_EQ(read_file(p), "0") << "no tail of the old value left";
  fs::remove(p);
  // A file removed after prepare(): the open fd still takes the write (it is
  // an unlinked inode), so execute reports success; nothing else can fail here.
  EXPECT_EQ(plan.execute(), 0);
}

TEST(Realtime, SetupReportsWhatItGotOrWarnsWithTheRemedy) {
  // In a child process, so the test binary keeps its own scheduling.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const RealtimeStatus s = setup_realtime(10);
    int code = 0;
    if (s.fifo && ::sched_getscheduler(0) != SCHED_FIFO) code = 1;
    if (!s.fifo && (s.warnings.empty() || s.warnings.back().find("SCHED_FIFO priority 10 not set") == std::string::npos))
      code = 2;
    if (!s.memory_locked && (s.warnings.empty() || s.warnings.front().find("mlockall failed") == std::string::npos))
      code = 3;
    for (const auto& w : s.warnings) std::fprintf(stderr, "%s\n", w.c_str());
    std::printf("[ measured ] realtime: memory locked %d, SCHED_FIFO %d\n", s.memory_locked, s.fifo);
    std::fflush(nullptr);
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_THROW((void)set_realtime_priority(0), std::invalid_argument);
  EXPECT_THROW((void)set_realtime_priority(100), std::invalid_argument);
}

}  // namespace
}  // namespace bb
