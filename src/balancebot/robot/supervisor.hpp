#pragma once
/// @file supervisor.hpp
/// Motors stop when the controller dies, whatever kills it.
///
/// A process that enabled a sysfs PWM output leaves it running when it is
/// killed (SIGKILL, a crash): the kernel keeps the exported channel's state.
/// run_supervised() therefore forks the control process and keeps a small
/// parent that waits for it; the moment the child ends (exit, any signal), the
/// parent performs a MotorCutoff plan prepared before the fork: `balancebot
/// run` writes "0" to each PWM channel's `duty_cycle` and `enable`. The parent
/// does not drive the motor standby GPIO: the control process holds that line
/// (and the direction lines), and when it dies the kernel releases them; the
/// AM335x GPIO driver then makes the line an input (gpio-omap's free sets the
/// direction to input), so STBY is left to the TB6612FNG's internal pull-downs
/// (as BeagleBoard's device tree describes them; not measured on a board).
/// Nothing is allocated, parsed or looked up after the child dies: the files
/// were opened and the bytes to write prepared beforehand.
///
/// A child that is stopped (SIGSTOP, SIGTSTP) no longer controls the robot
/// either: the parent cuts the motors and kills it.
///
/// A child that hangs without ending or stopping (held by a debugger, whose
/// ptrace stop the parent never sees; a deadlock; an endless loop) is caught by
/// its Heartbeat: the control loop beats once per tick, and when no beat came
/// for `heartbeat_timeout_s` the parent cuts the motors and kills it. The
/// watch starts with the first beat, so a start-up of any length is not cut.
///
/// Signals: the parent blocks SIGINT, SIGTERM, SIGHUP, SIGQUIT and SIGCHLD
/// (in the calling thread, before the fork: call it before starting threads)
/// and forwards the first four to the child, which halts itself first (its
/// own handler brings the motors to a stop); if the child has not ended
/// `halt_grace_s` later it is killed with SIGKILL. Either way the cut-off runs
/// when it ends. The child also gets PR_SET_PDEATHSIG(SIGTERM), so it halts if
/// the parent itself is killed.

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace bb {

struct SupervisorError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// What the parent does when the child ends; built and prepare()d before the fork.
class MotorCutoff {
 public:
  MotorCutoff() = default;
  MotorCutoff(const MotorCutoff&) = delete;
  MotorCutoff& operator=(const MotorCutoff&) = delete;
  ~MotorCutoff();  ///< closes the files

  /// Writes `value` to `path` (e.g. "/sys/class/pwm/pwmchip4/pwm0/enable", "0").
  /// Actions run in the order they were added.
  void add_write(std::string path, std::string value);
  /// Calls fn(ctx) (e.g. a libgpiod line request set low). fn must not
  /// allocate or block; it runs in the parent after the child died.
  void add_call(std::string name, void (*fn)(void* ctx) noexcept, void* ctx);

  /// Opens every file for writing (O_CLOEXEC).
  /// @throws SupervisorError naming the path and errno text: start-up stops
  ///         before any motor is enabled.
  void prepare();

  /// Performs every action (each one even if another fails); returns the
  /// number that failed. No allocation; async-signal-safe system calls only.
  int execute() noexcept;

  [[nodiscard]] std::size_t size() const { return actions_.size(); }
  [[nodiscard]] bool prepared() const { return prepared_; }
  /// Description of the actions, for logs ("write 0 > /sys/.../enable").
  [[nodiscard]] std::vector<std::string> describe() const;

 private:
  struct Action {
    std::string path;   // kWrite
    std::string value;  // kWrite
    int fd = -1;
    void (*fn)(void*) noexcept = nullptr;  // kCall
    void* ctx = nullptr;
    std::string name;
  };
  std::vector<Action> actions_;
  bool prepared_ = false;
};

/// The control loop's heartbeat: one page shared by the supervisor and the
/// control process (mmap MAP_SHARED | MAP_ANONYMOUS, made before the fork).
/// The loop calls beat() after each tick's command went to the motors; the
/// parent reads the time of the last beat (lock-free atomics: async-signal-safe,
/// and nothing the hung child holds can block the parent).
class Heartbeat {
 public:
  /// @throws SupervisorError when the page cannot be mapped.
  Heartbeat();
  Heartbeat(const Heartbeat&) = delete;
  Heartbeat& operator=(const Heartbeat&) = delete;
  ~Heartbeat();

  /// The loop is alive now (CLOCK_MONOTONIC); the first beat starts the watch.
  void beat() noexcept;
  /// The loop has ended with the motors halted: no watch until the next beat.
  void rest() noexcept;
  /// Back to the state before the first beat, beats counted from 0.
  void reset() noexcept;
  /// CLOCK_MONOTONIC of the last beat [ns]; 0 before the first and after rest().
  [[nodiscard]] std::int64_t last_beat_ns() const noexcept;
  [[nodiscard]] std::uint64_t beats() const noexcept;

 private:
  struct Page {
    std::atomic<std::int64_t> last_ns;
    std::atomic<std::uint64_t> count;
  };
  static_assert(std::atomic<std::int64_t>::is_always_lock_free && std::atomic<std::uint64_t>::is_always_lock_free,
                "the heartbeat is shared between processes: its atomics must be lock-free");
  Page* page_ = nullptr;
};

struct SupervisorOptions {
  double halt_grace_s = 2.0;     ///< after forwarding SIGINT/SIGTERM, SIGKILL the child this much later [s]
  double backstop_s = 0.02;      ///< the parent also checks the child this often, should SIGCHLD be lost [s]
  bool core_dumps = false;       ///< false: child RLIMIT_CORE = 0, so a crash is not delayed by writing a core file
  /// > 0: the parent runs SCHED_FIFO at this priority while it supervises
  /// (give it one above the control loop's). Without it a heavily loaded
  /// machine can delay the cut-off by tens of milliseconds (see docs/robot-radio.md).
  int parent_rt_priority = 0;
  /// The control loop's heartbeat (may be null: no watch). With
  /// heartbeat_timeout_s > 0, no beat for that long after the first one cuts
  /// the motors and kills the child. The parent sleeps until the last beat
  /// plus the timeout (at most backstop_s), so it sees a hang at the timeout
  /// plus its own wake-up latency.
  Heartbeat* heartbeat = nullptr;
  double heartbeat_timeout_s = 0.0;  ///< [s]; `balancebot run`: runtime.watchdog_periods x control.dt_s
};

/// How the control process ended and what the parent did.
struct SupervisedExit {
  int exit_code = -1;          ///< the child's exit status, or -1 when a signal ended it
  int signal = 0;              ///< the signal that ended the child, 0 for a normal exit
  bool forwarded = false;      ///< the parent forwarded SIGINT/SIGTERM/SIGHUP/SIGQUIT
  bool stopped = false;        ///< the child was stopped, so the parent cut the motors and killed it
  bool killed_after_grace = false;
  bool hung = false;           ///< no heartbeat for heartbeat_timeout_s, so the parent cut the motors and killed it
  std::int64_t last_beat_ns = 0;  ///< with a heartbeat: CLOCK_MONOTONIC of the last beat the parent saw [ns]
  std::uint64_t beats = 0;     ///< with a heartbeat: beats counted
  int failed_actions = 0;      ///< cut-off actions that failed
  bool parent_fifo = false;    ///< the parent got SCHED_FIFO at parent_rt_priority
  std::string rt_warning;      ///< why not, when it was asked for
  std::int64_t reaped_ns = 0;  ///< CLOCK_MONOTONIC when the parent saw the child end [ns]
  std::int64_t cut_ns = 0;     ///< CLOCK_MONOTONIC when every cut-off action was done [ns]
  /// Shell-style status: exit_code, or 128 + signal.
  [[nodiscard]] int status() const { return signal ? 128 + signal : exit_code; }
};

/// Forks; the child runs `child_main` and exits with its return value (an
/// escaping exception prints to stderr and exits 1); the parent supervises as
/// described above and returns when the child has ended and the cut-off ran.
/// `cutoff` must be prepare()d.
/// @throws SupervisorError if the cut-off is not prepared or fork fails.
SupervisedExit run_supervised(MotorCutoff& cutoff, const std::function<int()>& child_main,
                              const SupervisorOptions& options = {});

/// CLOCK_MONOTONIC now [ns].
std::int64_t monotonic_ns();

}  // namespace bb
