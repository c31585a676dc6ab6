// Fuzz target: the bifilar pendulum's gyro trace (columns t, gyro, read by
// analysis/numeric_csv) and the period and inertia analysis that
// `balancebot inertia --input` runs on it. A refused trace is a
// MeasurementError or std::invalid_argument (std::exception): clean.
#include "balancebot/analysis/bifilar.hpp"

#include "fuzz_input.hpp"

#include <exception>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const bb::NumericColumns c = bb::parse_numeric_csv(bb::fuzz::text(data, size), "fuzz.csv", {"t", "gyro"});
    const bb::BifilarTraceFit fit = bb::fit_bifilar_trace(c.col("t"), c.col("gyro"), "fuzz.csv");
    const bb::BifilarGeometry geometry{1.2, 0.8, 0.2, 9.81};
    (void)bb::bifilar_inertia(geometry, fit.period_s);
    (void)bb::bifilar_inertia_exact(geometry, fit);
  } catch (const std::exception&) {
    return 0;  // refused: clean
  }
  return 0;
}
