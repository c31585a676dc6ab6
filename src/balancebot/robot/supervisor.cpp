#include "balancebot/robot/supervisor.hpp"

#include "balancebot/robot/realtime.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/mman.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

namespace bb {

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

Heartbeat::Heartbeat() {
  void* m = ::mmap(nullptr, sizeof(Page), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw SupervisorError(std::string("heartbeat: mmap of a shared page failed: ") + std::strerror(errno));
  page_ = new (m) Page{};
  reset();
}

Heartbeat::~Heartbeat() {
  if (page_ != nullptr) ::munmap(page_, sizeof(Page));
}

void Heartbeat::beat() noexcept {
  page_->count.fetch_add(1, std::memory_order_relaxed);
  page_->last_ns.store(monotonic_ns(), std::memory_order_release);
}

void Heartbeat::rest() noexcept { page_->last_ns.store(0, std::memory_order_release); }

void Heartbeat::reset() noexcept {
  page_->count.store(0, std::memory_order_relaxed);
  page_->last_ns.store(0, std::memory_order_release);
}

std::int64_t Heartbeat::last_beat_ns() const noexcept { return page_->last_ns.load(std::memory_order_acquire); }

std::uint64_t Heartbeat::beats() const noexcept { return page_->count.load(std::memory_order_relaxed); }

MotorCutoff::~MotorCutoff() {
  for (Action& a : actions_)
    if (a.fd >= 0) ::close(a.fd);
}

void MotorCutoff::add_write(std::string path, std::string value) {
  Action a;
  a.path = std::move(path);
  a.value = std::move(value);
  actions_.push_back(std::move(a));
  prepared_ = false;
}

void MotorCutoff::add_call(std::string name, void (*fn)(void* ctx) noexcept, void* ctx) {
  if (fn == nullptr) throw SupervisorError("motor cut-off '" + name + "': no function");
  Action a;
  a.fn = fn;
  a.ctx = ctx;
  a.name = std::move(name);
  actions_.push_back(std::move(a));
  prepared_ = false;
}

void MotorCutoff::prepare() {
  for (Action& a : actions_) {
    if (a.fn != nullptr || a.fd >= 0) continue;
    a.fd = ::open(a.path.c_str(), O_WRONLY | O_CLOEXEC);
    if (a.fd < 0)
      throw SupervisorError("motor cut-off: cannot open " + a.path + " for writing: " + std::strerror(errno) +
                            (errno == EACCES ? " (run as root or give the user write access to the PWM/GPIO files)" : ""));
  }
  prepared_ = true;
}

int MotorCutoff::execute() noexcept {
  int failed = 0;
  for (Action& a : actions_) {
    if (a.fn != nullptr) {
      a.fn(a.ctx);
      continue;
    }
    const char* data = a.value.data();
    const auto len = a.value.size();
    bool ok = false;
    if (a.fd >= 0) {
      // sysfs attributes ignore the offset and size; a regular (fake) file
      // must not keep the tail of a longer old value, so truncate it first.
      (void)::ftruncate(a.fd, 0);
      ok = ::pwrite(a.fd, data, len, 0) == static_cast<ssize_t>(len);
    }
    if (!ok) {
      // Fall back to opening the file again (e.g. the pre-opened fd went stale).
      const int fd = ::open(a.path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
      if (fd >= 0) {
        ok = ::write(fd, data, len) == static_cast<ssize_t>(len);
        ::close(fd);
      }
    }
    if (!ok) ++failed;
  }
  return failed;
}

std::vector<std::string> MotorCutoff::describe() const {
  std::vector<std::string> out;
  for (const Action& a : actions_) out.push_back(a.fn ? "call " + a.name : "write " + a.value + " > " + a.path);
  return out;
}

namespace {

// ---- the stages of run_supervised.

constexpr int kSupervisedSignals[] = {SIGCHLD, SIGINT, SIGTERM, SIGHUP, SIGQUIT};

/// Blocks the signals the supervisor handles (the caller's mask in `old`) and
/// opens a signalfd for them.
int open_signal_fd(sigset_t& old) {
  sigset_t set;
  sigemptyset(&set);
  for (int s : kSupervisedSignals) sigaddset(&set, s);
  if (::pthread_sigmask(SIG_BLOCK, &set, &old) != 0) throw SupervisorError("pthread_sigmask failed");
  const int sfd = ::signalfd(-1, &set, SFD_CLOEXEC | SFD_NONBLOCK);
  if (sfd < 0) {
    const int err = errno;
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    throw SupervisorError(std::string("signalfd: ") + std::strerror(err));
  }
  return sfd;
}

/// The control process: the caller's mask with the forwarded signals
/// deliverable (it must see them to halt itself), ended with its parent, no
/// core dump unless asked for, `child_main`'s exit code.
[[noreturn]] void control_process_main(const std::function<int()>& child_main, const sigset_t& old, pid_t parent, bool core_dumps) {
  sigset_t child_mask = old;
  for (int s : kSupervisedSignals) sigdelset(&child_mask, s);
  ::pthread_sigmask(SIG_SETMASK, &child_mask, nullptr);
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (::getppid() != parent) ::_exit(1);  // the parent died before prctl
  if (!core_dumps) {
    rlimit none{0, 0};
    ::setrlimit(RLIMIT_CORE, &none);
  }
  int code = 1;
  try {
    code = child_main();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "balancebot: control process: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "balancebot: control process: unknown exception\n");
  }
  std::fflush(nullptr);
  ::_exit(code);
}

/// The motors off, timed from `reaped_ns`.
void cut_motors(MotorCutoff& cutoff, SupervisedExit& result, std::int64_t reaped_ns) noexcept {
  result.reaped_ns = reaped_ns;
  result.failed_actions = cutoff.execute();
  result.cut_ns = monotonic_ns();
}

/// The supervisor's watch over the control process `pid`.
class Watch {
 public:
  Watch(MotorCutoff& cutoff, const SupervisorOptions& options, pid_t pid, int sfd, SupervisedExit& result)
      : cutoff_(cutoff), options_(options), pid_(pid), sfd_(sfd), result_(result),
        heartbeat_(options.heartbeat_timeout_s > 0.0 ? options.heartbeat : nullptr),
        timeout_ns_(static_cast<std::int64_t>(options.heartbeat_timeout_s * 1e9)),
        backstop_ns_(std::max<std::int64_t>(1000000, static_cast<std::int64_t>(options.backstop_s * 1e9))) {}

  /// Until the control process is gone, stopped or hung: the motors are cut then.
  void run() {
    for (;;) {
      sleep_until_due();
      forward_signals();
      if (child_ended()) break;
      if (heartbeat_late()) break;
      if (result_.forwarded && !result_.killed_after_grace && monotonic_ns() >= kill_at_ns_) {
        ::kill(pid_, SIGKILL);
        result_.killed_after_grace = true;
      }
    }
    if (heartbeat_ && !result_.hung) result_.beats = heartbeat_->beats();
  }

 private:
  /// Sleep until a signal, the backstop, or the moment the heartbeat would be
  /// late: the last beat plus the timeout.
  void sleep_until_due() const {
    std::int64_t wait_ns = backstop_ns_;
    if (heartbeat_) {
      if (const std::int64_t last = heartbeat_->last_beat_ns(); last > 0)
        wait_ns = std::clamp<std::int64_t>(last + timeout_ns_ - monotonic_ns(), 0, backstop_ns_);
    }
    const timespec wait{static_cast<time_t>(wait_ns / 1000000000LL), static_cast<long>(wait_ns % 1000000000LL)};
    pollfd pfd{sfd_, POLLIN, 0};
    ::ppoll(&pfd, 1, &wait, nullptr);
  }

  /// Every signal but SIGCHLD goes on to the control process, which halts
  /// itself first; the grace for that starts with the first.
  void forward_signals() {
    signalfd_siginfo si{};
    while (::read(sfd_, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
      const int sig = static_cast<int>(si.ssi_signo);
      if (sig == SIGCHLD) continue;
      ::kill(pid_, sig);
      if (!result_.forwarded) kill_at_ns_ = monotonic_ns() + static_cast<std::int64_t>(options_.halt_grace_s * 1e9);
      result_.forwarded = true;
    }
  }

  /// Exited, killed, stopped (a stopped controller does not control: motors
  /// off, then end it) or reaped by someone else: the motors are cut.
  bool child_ended() {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG | WUNTRACED);
    if (r == pid_ && WIFSTOPPED(status)) {
      cut_motors(cutoff_, result_, monotonic_ns());
      result_.stopped = true;
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      result_.signal = SIGKILL;
      return true;
    }
    if (r == pid_) {
      cut_motors(cutoff_, result_, monotonic_ns());
      if (WIFEXITED(status)) result_.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) result_.signal = WTERMSIG(status);
      return true;
    }
    if (r < 0 && errno == ECHILD) {
      // Someone else reaped it: it is gone all the same.
      cut_motors(cutoff_, result_, monotonic_ns());
      return true;
    }
    return false;
  }

  /// Alive but not ticking (a debugger's ptrace stop, a deadlock, an endless
  /// loop): the motors hold their last duty. Cut, then end it.
  bool heartbeat_late() {
    if (!heartbeat_) return false;
    const std::int64_t last = heartbeat_->last_beat_ns();
    const std::int64_t now = monotonic_ns();
    if (!(last > 0 && now - last >= timeout_ns_)) return false;
    cut_motors(cutoff_, result_, now);
    result_.hung = true;
    result_.last_beat_ns = last;
    result_.beats = heartbeat_->beats();
    ::kill(pid_, SIGKILL);
    // A tracer reaps its tracee first; the parent is told after that.
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    result_.signal = SIGKILL;
    return true;
  }

  MotorCutoff& cutoff_;
  const SupervisorOptions& options_;
  const pid_t pid_;
  const int sfd_;
  SupervisedExit& result_;
  Heartbeat* const heartbeat_;
  const std::int64_t timeout_ns_;
  const std::int64_t backstop_ns_;
  std::int64_t kill_at_ns_ = 0;
};

}  // namespace

SupervisedExit run_supervised(MotorCutoff& cutoff, const std::function<int()>& child_main, const SupervisorOptions& options) {
  if (!cutoff.prepared()) throw SupervisorError("motor cut-off not prepared: call prepare() before run_supervised");
  if (options.heartbeat_timeout_s > 0.0 && options.heartbeat) options.heartbeat->reset();  // a previous child's beats must not count
  sigset_t old;
  const int sfd = open_signal_fd(old);
  std::fflush(nullptr);  // the child must not print the parent's buffered output again
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::close(sfd);
    ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
    throw SupervisorError(std::string("fork: ") + std::strerror(err));
  }
  if (pid == 0) {
    ::close(sfd);
    control_process_main(child_main, old, parent, options.core_dumps);
  }
  // The supervisor. Under SCHED_FIFO it reacts within microseconds however
  // loaded the machine is; under SCHED_OTHER a busy machine can delay it by
  // tens of milliseconds. The caller's scheduling is restored on return.
  SupervisedExit result;
  int old_policy = SCHED_OTHER;
  sched_param old_param{};
  const bool had_sched = ::pthread_getschedparam(::pthread_self(), &old_policy, &old_param) == 0;
  if (options.parent_rt_priority > 0) {
    result.rt_warning = set_realtime_priority(options.parent_rt_priority);
    result.parent_fifo = result.rt_warning.empty();
  }
  Watch(cutoff, options, pid, sfd, result).run();
  // Signals that arrived meanwhile were consumed through the signalfd.
  signalfd_siginfo si{};
  while (::read(sfd, &si, sizeof si) == static_cast<ssize_t>(sizeof si)) {
  }
  ::close(sfd);
  ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (result.parent_fifo && had_sched) ::pthread_setschedparam(::pthread_self(), old_policy, &old_param);
  return result;
}

}  // namespace bb
