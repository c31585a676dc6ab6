#pragma once
/// @file supervisor.hpp
/// Motors stop when the controller dies, whatever kills it.
///
/// A process that enabled a sysfs PWM output leaves it running when it is
/// killed (SIGKILL, a crash): the kernel keeps the exported channel's state.
/// run_supervised() therefore forks the control process and keeps a small
/// parent that waits for it; the moment the child ends (exit, any signal), the
/// parent performs a MotorCutoff plan prepared before the fork: writes "0" to
/// every PWM `enable` and `duty_cycle` file, drives the standby GPIO low, ...
/// Nothing is allocated, parsed or looked up after the child dies: the files
/// were opened and the bytes to write prepared beforehand.
///
/// A child that is stopped (SIGSTOP, SIGTSTP) no longer controls the robot
/// either: the parent cuts the motors and kills it.
///
/// Signals: the parent blocks SIGINT, SIGTERM, SIGHUP, SIGQUIT and SIGCHLD
/// (in the calling thread, before the fork: call it before starting threads)
/// and forwards the first four to the child, which halts itself first (its
/// own handler brings the motors to a stop); if the child has not ended
/// `halt_grace_s` later it is killed with SIGKILL. Either way the cut-off runs
/// when it ends. The child also gets PR_SET_PDEATHSIG(SIGTERM), so it halts if
/// the parent itself is killed.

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
  /// Actions run in the order they were added: put the standby GPIO first.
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

struct SupervisorOptions {
  double halt_grace_s = 2.0;     ///< after forwarding SIGINT/SIGTERM, SIGKILL the child this much later [s]
  double backstop_s = 0.02;      ///< the parent also checks the child this often, should SIGCHLD be lost [s]
  bool core_dumps = false;       ///< false: child RLIMIT_CORE = 0, so a crash is not delayed by writing a core file
  /// > 0: the parent runs SCHED_FIFO at this priority while it supervises
  /// (give it one above the control loop's). Without it a heavily loaded
  /// machine can delay the cut-off by tens of milliseconds (see docs/robot-radio.md).
  int parent_rt_priority = 0;
};

/// How the control process ended and what the parent did.
struct SupervisedExit {
  int exit_code = -1;          ///< the child's exit status, or -1 when a signal ended it
  int signal = 0;              ///< the signal that ended the child, 0 for a normal exit
  bool forwarded = false;      ///< the parent forwarded SIGINT/SIGTERM/SIGHUP/SIGQUIT
  bool stopped = false;        ///< the child was stopped, so the parent cut the motors and killed it
  bool killed_after_grace = false;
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
