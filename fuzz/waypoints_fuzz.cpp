// Fuzz target: the waypoint file of the waypoints mission (load_waypoints in
// missions/input_files.cpp; CSV, or YAML for names ending in .yaml: the input's first
// byte picks the format), then followed by the rotate-translate-rotate planner
// with an ideal robot that sits on the reference, for at most 2000 ticks.
// A refused file is an InputFileError (std::exception): clean.
#include "balancebot/missions/input_files.hpp"
#include "balancebot/planning/rtr.hpp"

#include "fuzz_input.hpp"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool yaml = (data[0] & 1) != 0;
  const std::string path = bb::fuzz::input_file(data + 1, size - 1, yaml ? ".yaml" : ".csv");
  std::vector<bb::Waypoint> waypoints;
  try {
    waypoints = bb::load_waypoints(path);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  bb::fuzz::fuzz_check(!waypoints.empty(), "an empty waypoint list accepted");
  bb::RtrPlanner planner(bb::PlanningParams{}, std::move(waypoints));
  bb::Pose2 pose;
  double distance = 0.0;
  planner.start(pose, distance, 0.0);
  for (int k = 1; k <= 2000 && !planner.done(); ++k) {
    const bb::MotionReference r = planner.update(pose, distance, 0.01 * k);
    pose = {r.path_x_m, r.path_y_m, r.heading_rad};
    distance = r.distance_m;
  }
  return 0;
}
