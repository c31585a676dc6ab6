#pragma once
/// @file runtime_params.hpp
/// The optional `runtime` section: deadline accounting of the tick loop
/// (runtime/runtime.hpp).

#include "balancebot/core/param_visitor.hpp"

namespace bb {

struct RuntimeParams {
  int max_consecutive_overruns = 5;  ///< this many ticks in a row over their period disarm (0: never)
  int rt_priority = 50;              ///< SCHED_FIFO priority of the robot's control loop (0: normal scheduling)

  template <class V>
  void visit(V& v) {
    v.integer("max_consecutive_overruns", max_consecutive_overruns, "", Range::closed(0, 1000),
              "Consecutive control ticks whose duration exceeded the control period before the safety layer disarms "
              "(reason deadline_overrun); 0 turns the check off. The simulator's ticks take no simulated time, so "
              "only the robot and `sim --realtime` can overrun.");
    v.integer("rt_priority", rt_priority, "", Range::closed(0, 98),
              "SCHED_FIFO priority of the control loop of `balancebot run` (its supervisor runs one above it); 0 keeps "
              "normal scheduling. Where the system does not permit it, run warns and carries on.");
  }
};

}  // namespace bb
