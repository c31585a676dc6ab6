// Fuzz target: the motor bench log (read_motor_log over analysis/numeric_csv)
// and the identification that `balancebot motor-id` runs on it. A refused log
// is a MeasurementError or std::invalid_argument (std::exception): clean.
#include "balancebot/analysis/motor_id.hpp"

#include "fuzz_input.hpp"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bb::fuzz::input_file(data, size, ".csv");
  try {
    const bb::MotorLog log = bb::read_motor_log(path);
    bb::MotorIdOptions opt;
    opt.resistance_ohm = 6.1;  // the seed robot's left motor (Table III)
    opt.coulomb = size % 2 == 1;
    (void)bb::identify_motor(log, opt);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  return 0;
}
