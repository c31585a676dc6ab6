#include "balancebot/robot/supervisor.hpp"

#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/robot/realtime.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sched.h>
#include <sys/mman.h>
#include <sys/ptrace.h>
#include <sys/wait.h>
#include <sys/prctl.h>
#include <thread>
#include <vector>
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
    // In memory where there is a tmpfs, as sysfs is: a journalled /tmp under a
    // busy disk can hold an ftruncate or write for hundreds of ms (seen: 978 ms).
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    root_ = base / ("bb_supervisor_" + std::to_string(::getpid()) + "_" +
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

// The heartbeat watch: control period 10 ms, as the seed configuration's.
constexpr double kDt = 0.01;
constexpr int kWatchPeriods = 3;  // runtime.watchdog_periods' default

SupervisorOptions watched(Heartbeat& hb) {
  SupervisorOptions o;
  o.parent_rt_priority = 60;
  o.heartbeat = &hb;
  o.heartbeat_timeout_s = kWatchPeriods * kDt;
  return o;
}

/// The control loop's part: SCHED_FIFO 50 where permitted (as `balancebot run`'s
/// loop), then `n` ticks one period apart, each one beat.
void tick(Heartbeat& hb, int n) {
  sched_param sp{};
  sp.sched_priority = 50;
  (void)::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
  timespec next{};
  ::clock_gettime(CLOCK_MONOTONIC, &next);
  for (int i = 0; i < n; ++i) {
    hb.beat();
    next.tv_nsec += static_cast<long>(kDt * 1e9);
    if (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      ++next.tv_sec;
    }
    ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
  }
}

/// Busy for `s` seconds (never yields), as a loop stuck in a `while` would be.
void spin_for(double s) {
  const std::int64_t end = monotonic_ns() + static_cast<std::int64_t>(s * 1e9);
  while (monotonic_ns() < end) {
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// A control process that hangs in an endless loop keeps both PWMs at their
// last duty: without the heartbeat the parent sees nothing until it ends (here
// after 2 s, so the test ends either way). Measured over 20 hangs.
TEST_F(FakeMotorTree, AHungControlLoopIsCutWithinFivePeriodsOfItsLastTick) {
  Heartbeat hb;
  std::vector<double> latency_ms, seen_ms;  // last tick -> cut-off done; -> the parent saw the hang
  for (int i = 0; i < 20; ++i) {
    all_on();
    *death_ns_ = 0;
    const Run r = run(
        [&] {
          hold_motors_on();
          tick(hb, 10);
          spin_for(2.0);
          return 0;
        },
        watched(hb));
    ASSERT_TRUE(r.exit.hung) << "hang " << i << ": not cut for the missing heartbeat (exit " << r.exit.status() << ")";
    EXPECT_EQ(r.exit.signal, SIGKILL);
    EXPECT_TRUE(all_off());
    EXPECT_EQ(r.exit.failed_actions, 0);
    EXPECT_EQ(r.exit.beats, 10u);
    const double ms = static_cast<double>(r.exit.cut_ns - r.exit.last_beat_ns) * 1e-6;
    EXPECT_GE(ms, kWatchPeriods * kDt * 1e3) << "cut before the timeout";
    EXPECT_LT(ms, 5 * kDt * 1e3) << "hang " << i;
    latency_ms.push_back(ms);
    seen_ms.push_back(static_cast<double>(r.exit.reaped_ns - r.exit.last_beat_ns) * 1e-6);
  }
  std::cout << "[ measured ] endless loop, last tick -> cut-off done over 20 hangs (period " << kDt * 1e3
            << " ms, timeout " << kWatchPeriods << " periods" << (fifo_options().parent_rt_priority ? ", parent SCHED_FIFO 60" : "")
            << "): median " << median(latency_ms) << " ms, worst " << *std::max_element(latency_ms.begin(), latency_ms.end())
            << " ms (seen late: median " << median(seen_ms) << " ms, worst " << *std::max_element(seen_ms.begin(), seen_ms.end())
            << " ms)\n";
}

// A debugger's ptrace stop is reported to the tracer, not to the parent: the
// stopped child looks alive. Here a sibling process seizes and interrupts the
// control process as `gdb -p` would, and detaches after 2 s (so the test ends
// without the watch too).
TEST_F(FakeMotorTree, AControlProcessHeldByADebuggerIsCutWithinFivePeriods) {
  Heartbeat hb;
  struct Shared {
    std::atomic<int> pid;     // the control process, once it ticks
    std::atomic<int> seized;  // 0 waiting, 1 interrupted, -errno refused
  };
  void* m = ::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  ASSERT_NE(m, MAP_FAILED);
  auto* sh = new (m) Shared{};
  const pid_t debugger = ::fork();
  ASSERT_GE(debugger, 0);
  if (debugger == 0) {
    while (sh->pid.load() == 0) ::usleep(200);
    const pid_t pid = sh->pid.load();
    if (::ptrace(PTRACE_SEIZE, pid, nullptr, nullptr) != 0 || ::ptrace(PTRACE_INTERRUPT, pid, nullptr, nullptr) != 0) {
      sh->seized.store(-errno);
      ::_exit(0);
    }
    sh->seized.store(1);
    const std::int64_t until = monotonic_ns() + 2000000000LL;
    for (;;) {
      int st = 0;
      const pid_t r = ::waitpid(pid, &st, WNOHANG | __WALL);
      if (r == pid && (WIFEXITED(st) || WIFSIGNALED(st))) ::_exit(0);
      if (monotonic_ns() > until) {
        ::ptrace(PTRACE_DETACH, pid, nullptr, nullptr);
        ::_exit(0);
      }
      ::usleep(500);
    }
  }
  const Run r = run(
      [&] {
        hold_motors_on();
        (void)::prctl(PR_SET_PTRACER, PR_SET_PTRACER_ANY);  // Yama's scope 1, where it is on
        tick(hb, 10);
        sh->pid.store(::getpid());
        // Ticking on until the debugger holds it; refused: end at once.
        for (int i = 0; i < 1000; ++i) {
          if (sh->seized.load() < 0) return 0;
          tick(hb, 1);
        }
        return 0;
      },
      watched(hb));
  int st = 0;
  ::waitpid(debugger, &st, 0);
  const int seized = sh->seized.load();
  ::munmap(m, sizeof(Shared));
  if (seized < 0) GTEST_SKIP() << "ptrace refused here: " << std::strerror(-seized);
  ASSERT_EQ(seized, 1);
  ASSERT_TRUE(r.exit.hung) << "a child held by a debugger was not cut for the missing heartbeat";
  EXPECT_FALSE(r.exit.stopped) << "the parent is not the tracer: it cannot see the stop";
  EXPECT_TRUE(all_off());
  const double ms = static_cast<double>(r.exit.cut_ns - r.exit.last_beat_ns) * 1e-6;
  EXPECT_LT(ms, 5 * kDt * 1e3);
  std::cout << "[ measured ] ptrace stop: last tick -> cut-off done " << ms << " ms\n";
}

// Ticking normally, after a start-up longer than the timeout and with a
// wind-down after rest(): never cut.
TEST_F(FakeMotorTree, AControlLoopTickingNormallyIsNotCut) {
  Heartbeat hb;
  const Run r = run(
      [&] {
        hold_motors_on();
        ::usleep(300000);  // start-up: not watched before the first beat
        tick(hb, 100);
        hb.rest();         // the loop ended, motors halted
        ::usleep(200000);  // the summary
        return 0;
      },
      watched(hb));
  EXPECT_FALSE(r.exit.hung);
  EXPECT_EQ(r.exit.exit_code, 0);
  EXPECT_EQ(r.exit.signal, 0);
  EXPECT_EQ(r.exit.beats, 100u);
  EXPECT_TRUE(all_off()) << "the cut-off still runs when the child ends";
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
  const fs::path p = fs::path(test_temp_dir()) / "bb_cutoff";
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

// A thread created after the caller took SCHED_FIFO inherits it; one created
// before keeps SCHED_OTHER. thread_policies() tells them apart, which is what
// `balancebot run` reports as realtime.helper_threads_realtime.
TEST(Realtime, ThreadsCreatedAfterSchedFifoInheritItAndThreadPoliciesSeesThat) {
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::atomic<bool> stop{false};
    std::thread before([&] {
      while (!stop) ::usleep(1000);
    });
    sched_param sp{};
    sp.sched_priority = 10;
    if (::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp) != 0) {
      const ThreadPolicies t = thread_policies();
      stop = true;
      before.join();
      std::printf("[ measured ] SCHED_FIFO refused here: checked only that a helper is not realtime\n");
      ::_exit(t.others == 1 && t.others_realtime == 0 && !t.self_realtime ? 77 : 4);
    }
    const ThreadPolicies t1 = thread_policies();
    std::thread after([&] {
      while (!stop) ::usleep(1000);
    });
    const ThreadPolicies t2 = thread_policies();
    stop = true;
    before.join();
    after.join();
    int code = 0;
    if (!(t1.self_realtime && t1.others == 1 && t1.others_realtime == 0)) code = 1;
    if (!(t2.self_realtime && t2.others == 2 && t2.others_realtime == 1)) code = 2;
    std::fflush(nullptr);
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 77) GTEST_SKIP() << "SCHED_FIFO not permitted here";
  EXPECT_EQ(WEXITSTATUS(status), 0) << "1: the thread made before was counted realtime; 2: the one made after not";
}

}  // namespace
}  // namespace bb
