#pragma once
/// @file mission.hpp
/// What the robot is asked to do, tick by tick: a Mission turns the time and
/// the controller's state into this tick's ControlReference (and, for a path,
/// the reference point logged as ref_x/ref_y). The same missions run in the
/// simulator and on the robot (runtime/runtime.hpp).
///
///   HoldMission      balance where the robot is (hold position and heading)
///   StepMission      hold, then from `at_s` one reference step: body angle,
///                    position, velocity or heading
///   RcMission        hold, then from `from_s` the RC sticks drive (link loss: hold)
///   WaypointMission  rotate-translate-rotate through waypoints on odometry
///                    (planning/rtr.hpp), the square among them; done after the
///                    last waypoint and a final hold
///   OpenLoopMission  no controller: a fixed command (simulator experiments)
///
/// Arming is not a mission's business: see runtime/startup.hpp.

#include "balancebot/control/control_step.hpp"
#include "balancebot/planning/rtr.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace bb {

/// What a mission sees at the start of a tick (before the control step).
struct MissionInput {
  double t_s = 0.0;                 ///< the sample's time stamp
  std::int64_t tick = 0;            ///< tick index k
  const ControlState* state = nullptr;  ///< the controller's state after the previous tick
};

struct MissionOutput {
  ControlReference ref;
  double path_x_m = std::numeric_limits<double>::quiet_NaN();  ///< reference point on the path (NaN: none)
  double path_y_m = std::numeric_limits<double>::quiet_NaN();
};

class Mission {
 public:
  virtual ~Mission() = default;
  /// This tick's reference.
  virtual MissionOutput update(const MissionInput& in) = 0;
  /// True once the mission is finished (the run stops after this tick).
  [[nodiscard]] virtual bool done() const { return false; }
  /// A command that replaces the controller (open-loop experiments); empty: the control step runs.
  [[nodiscard]] virtual std::optional<ActuatorCommand> open_loop_command() const { return std::nullopt; }
  /// The mission's own results (merged into summary.json).
  virtual void report(nlohmann::json& /*metrics*/) const {}
};

class HoldMission final : public Mission {
 public:
  MissionOutput update(const MissionInput&) override { return {}; }
};

enum class StepKind { theta, position, velocity, heading };

class StepMission final : public Mission {
 public:
  /// @param value rad (theta, heading), m (position) or m/s (velocity)
  StepMission(StepKind kind, double value, double at_s) : kind_(kind), value_(value), at_s_(at_s) {}
  MissionOutput update(const MissionInput& in) override;

 private:
  StepKind kind_;
  double value_;
  double at_s_;
};

class RcMission final : public Mission {
 public:
  explicit RcMission(double from_s = 0.0) : from_s_(from_s) {}
  MissionOutput update(const MissionInput& in) override;

 private:
  double from_s_;
};

class WaypointMission final : public Mission {
 public:
  /// @param settle_s balancing in place after the controller is fully armed, before the path starts
  /// @param final_hold_s holding at the end before the mission is done
  WaypointMission(const PlanningParams& planning, std::vector<Waypoint> waypoints, double settle_s = 1.0,
                  double final_hold_s = 0.5);
  MissionOutput update(const MissionInput& in) override;
  [[nodiscard]] bool done() const override { return phase_ == Phase::finished; }
  void report(nlohmann::json& metrics) const override;

  [[nodiscard]] bool completed() const { return completed_; }
  /// Time from the start of the path to the last waypoint reached (NaN until then).
  [[nodiscard]] double follow_time_s() const { return follow_time_s_; }
  /// When the path started (NaN until then): the path metrics use the ticks from here on.
  [[nodiscard]] double follow_start_s() const { return follow_t0_; }

 private:
  enum class Phase { arming, settling, following, final_hold, finished };
  RtrPlanner planner_;
  double settle_s_, final_hold_s_;
  Phase phase_ = Phase::arming;
  double phase_t0_ = 0.0;
  double follow_t0_ = std::numeric_limits<double>::quiet_NaN();
  double follow_time_s_ = std::numeric_limits<double>::quiet_NaN();
  bool completed_ = false;
};

class OpenLoopMission final : public Mission {
 public:
  explicit OpenLoopMission(ActuatorCommand cmd) : cmd_(cmd) {}
  MissionOutput update(const MissionInput&) override { return {}; }
  [[nodiscard]] std::optional<ActuatorCommand> open_loop_command() const override { return cmd_; }

 private:
  ActuatorCommand cmd_;
};

}  // namespace bb
