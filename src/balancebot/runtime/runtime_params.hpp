#pragma once
/// @file runtime_params.hpp
/// The optional `runtime` section: deadline accounting of the tick loop
/// (runtime/runtime.hpp), and the robot run's real-time priority, heartbeat
/// watchdog and PAUSE debounce (onboard/robot_run.cpp).

#include "balancebot/core/param_visitor.hpp"

namespace bb {

struct RuntimeParams {
  int max_consecutive_overruns = 5;  ///< this many ticks in a row over their period disarm (0: never)
  int rt_priority = 50;              ///< SCHED_FIFO priority of the robot's control loop (0: normal scheduling)
  int watchdog_periods = 3;          ///< the supervisor cuts the motors after this many periods without a tick (0: off)
  double pause_debounce_s = 0.03;    ///< PAUSE counts once its level has been steady this long

  template <class V>
  void visit(V& v) {
    v.integer("max_consecutive_overruns", max_consecutive_overruns, "", Range::closed(0, 1000),
              "Consecutive control ticks whose duration exceeded the control period before the safety layer disarms "
              "(reason deadline_overrun); 0 turns the check off. The simulator's ticks take no simulated time, so "
              "only the robot and `sim --realtime` can overrun.");
    v.integer("rt_priority", rt_priority, "", Range::closed(0, 98),
              "SCHED_FIFO priority of the control loop of `balancebot run` (its supervisor runs one above it); 0 keeps "
              "normal scheduling. Where the system does not permit it, run warns and carries on.");
    v.integer("watchdog_periods", watchdog_periods, "", Range::closed(0, 100),
              "Control periods without a tick after which the supervisor of `balancebot run` cuts the motors and "
              "kills the control process (hung: held by a debugger, deadlocked, in an endless loop); counted from "
              "the loop's first tick, so start-up is not watched. The cut comes this many periods after the last tick "
              "plus the supervisor's wake-up latency. 0 turns the watch off; so do --fast and --no-supervisor.");
    v.num("pause_debounce_s", pause_debounce_s, "s", Range::closed(0.0, 1.0),
          "The PAUSE button's level must be steady this long (sampled once per tick) before a press or release "
          "counts, so contact bounce does not arm and disarm at once; 0 takes every sampled change.");
  }
};

}  // namespace bb
