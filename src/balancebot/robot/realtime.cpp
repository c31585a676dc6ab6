#include "balancebot/robot/realtime.hpp"

#include <cerrno>
#include <cstdlib>
#include <dirent.h>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <stdexcept>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace bb {

std::string lock_memory() {
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return {};
  const int err = errno;
  std::string w = std::string("warning: mlockall failed: ") + std::strerror(err) +
                  "; memory is not locked, so page faults can delay the control loop";
  if (err == EPERM || err == ENOMEM)
    w += " (run as root, or grant CAP_IPC_LOCK / raise RLIMIT_MEMLOCK: ulimit -l unlimited)";
  return w;
}

std::string set_realtime_priority(int priority) {
  const int lo = ::sched_get_priority_min(SCHED_FIFO), hi = ::sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi)
    throw std::invalid_argument("real-time priority " + std::to_string(priority) + " outside SCHED_FIFO's " +
                                std::to_string(lo) + ".." + std::to_string(hi));
  sched_param sp{};
  sp.sched_priority = priority;
  const int err = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp);
  if (err == 0) return {};
  std::string w = "warning: SCHED_FIFO priority " + std::to_string(priority) + " not set: " + std::strerror(err) +
                  "; the control loop runs under the normal scheduler and may miss deadlines";
  if (err == EPERM) w += " (run as root, or grant CAP_SYS_NICE / raise RLIMIT_RTPRIO: ulimit -r " + std::to_string(priority) + ")";
  return w;
}

RealtimeStatus setup_realtime(int priority) {
  RealtimeStatus s;
  s.priority = priority;
  if (std::string w = lock_memory(); w.empty()) s.memory_locked = true;
  else s.warnings.push_back(std::move(w));
  if (priority > 0) {
    if (std::string w = set_realtime_priority(priority); w.empty()) s.fifo = true;
    else s.warnings.push_back(std::move(w));
  }
  return s;
}

ThreadPolicies thread_policies() {
  ThreadPolicies t;
  const auto self = static_cast<pid_t>(::syscall(SYS_gettid));
  DIR* d = ::opendir("/proc/self/task");
  if (d == nullptr) return t;
  while (const dirent* e = ::readdir(d)) {
    if (e->d_name[0] < '0' || e->d_name[0] > '9') continue;
    const auto tid = static_cast<pid_t>(std::strtol(e->d_name, nullptr, 10));
    const int policy = ::sched_getscheduler(tid) & ~SCHED_RESET_ON_FORK;
    const bool rt = policy == SCHED_FIFO || policy == SCHED_RR;
    if (tid == self) {
      t.self_realtime = rt;
    } else {
      ++t.others;
      if (rt) ++t.others_realtime;
    }
  }
  ::closedir(d);
  return t;
}

}  // namespace bb
