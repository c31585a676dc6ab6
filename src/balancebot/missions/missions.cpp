#include "balancebot/missions/missions.hpp"

#include <stdexcept>
#include <string>

namespace bb {

const std::vector<MissionInfo>& shared_missions() {
  static const std::vector<MissionInfo> table = {{"balance", 62.0}, {"square", 300.0}, {"waypoints", 300.0}, {"rc", 30.0}};
  return table;
}

const MissionInfo* find_mission(std::string_view name) {
  for (const auto& m : shared_missions())
    if (m.name == name) return &m;
  return nullptr;
}

double mission_default_duration_s(std::string_view name) {
  if (const MissionInfo* m = find_mission(name)) return m->default_duration_s;
  throw std::invalid_argument("no mission named '" + std::string(name) + "'");
}

}  // namespace bb
