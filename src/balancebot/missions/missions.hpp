#pragma once
/// @file missions.hpp
/// The missions every backend runs (`sim --scenario`, `run --mission`, `run
/// --board pil`): their names and their default lengths, declared once.

#include <string_view>
#include <vector>

namespace bb {

struct MissionInfo {
  std::string_view name;
  double default_duration_s;  ///< the longest it runs without --duration (a path ends sooner, when done)
};

/// balance (62 s: the held start and 60 s of holding), square and waypoints
/// (300 s), rc (30 s), in that order.
const std::vector<MissionInfo>& shared_missions();

/// nullptr for a name that is not a shared mission.
const MissionInfo* find_mission(std::string_view name);

/// The default length of a shared mission.
/// @throws std::invalid_argument for a name that is not one.
double mission_default_duration_s(std::string_view name);

}  // namespace bb
