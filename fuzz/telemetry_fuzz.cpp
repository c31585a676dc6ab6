// Fuzz target: a telemetry.csv read back (io/telemetry_csv) and replayed
// through the three odometry models (analysis/odometry_replay), as
// `balancebot odometry` and `report` do. A refused file is std::runtime_error
// or std::invalid_argument (std::exception): clean. A damaged file is read up
// to the damage (stopped_early), which is not a rejection.
#include "balancebot/analysis/odometry_replay.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include "fuzz_input.hpp"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bb::Config config = bb::load_config("");
  const std::string path = bb::fuzz::input_file(data, size, ".csv");
  try {
    const bb::TelemetryLog log = bb::read_telemetry_csv(path);
    bb::fuzz::fuzz_check(!log.stopped_early || !log.problem.empty(), "stopped early without saying why");
    (void)bb::replay_odometry(log, bb::odometry_geometry(config.odometry, config.robot), config.odometry, config.motors.left.encoder_polarity,
                              config.motors.right.encoder_polarity);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  return 0;
}
