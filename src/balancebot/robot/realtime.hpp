#pragma once
/// @file realtime.hpp
/// Real-time set-up of the control process: lock its memory (no page faults
/// in the loop) and run it under SCHED_FIFO. Neither is a failure when the
/// system does not permit it (an unprivileged user, a container without
/// CAP_SYS_NICE / CAP_IPC_LOCK, RLIMIT_RTPRIO 0): the result says so with a
/// warning naming the cause and the remedy, and the caller carries on.

#include <string>
#include <vector>

namespace bb {

struct RealtimeStatus {
  bool memory_locked = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  bool fifo = false;           ///< the calling thread runs SCHED_FIFO at `priority`
  int priority = 0;
  std::vector<std::string> warnings;  ///< one line per step that was not permitted
};

/// Locks current and future memory. Returns an empty string, or the warning.
std::string lock_memory();

/// Puts the calling thread under SCHED_FIFO at `priority` (1..99). Returns an
/// empty string, or the warning (EPERM: "run as root, or grant CAP_SYS_NICE /
/// raise RLIMIT_RTPRIO (ulimit -r)"). An out-of-range priority is an error.
/// @throws std::invalid_argument for a priority outside sched_get_priority_min..max.
std::string set_realtime_priority(int priority);

/// Both of the above; `priority` 0 skips SCHED_FIFO.
RealtimeStatus setup_realtime(int priority);

/// The scheduling of this process's threads (/proc/self/task, sched_getscheduler
/// per thread id), seen from the calling thread.
struct ThreadPolicies {
  int others = 0;           ///< threads other than the caller
  int others_realtime = 0;  ///< of those, under SCHED_FIFO or SCHED_RR
  bool self_realtime = false;
};
ThreadPolicies thread_policies();

}  // namespace bb
