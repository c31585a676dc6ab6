// The `fall` scenario against an independent integration of the planar model
// (scipy solve_ivp, DOP853 at rtol = atol = 1e-12): tools/fixtures/make_fall_fixture.py
// wrote tools/fixtures/fall_fixture.json from config/seed.yaml.
#include "balancebot/scenarios/scenario.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <vector>

namespace bb {
namespace {

class RowSink final : public TelemetrySink {
 public:
  void write(const TelemetryRow& row) override { rows.push_back(row); }
  void flush() override {}
  void close() override {}
  std::vector<TelemetryRow> rows;
};

TEST(FallFixture, FallMatchesAnIndependentIntegrationOfThePlanarModel) {
  std::ifstream in(std::string(BB_SOURCE_DIR) + "/tools/fixtures/fall_fixture.json");
  ASSERT_TRUE(in) << "missing tools/fixtures/fall_fixture.json";
  const nlohmann::json fx = nlohmann::json::parse(in);
  ScenarioOptions o;
  o.scenario = "fall";
  o.initial_tilt_rad = fx["initial_tilt_rad"].get<double>();
  // The fixture is the rolling model; falling fast, the body unloads the wheels
  // (N = (m_b + m_w) g - m_b L (theta_dd s + theta_d^2 c)) and from 0.4 s on the
  // tyres would slide on a mu = 0.8 floor: compare with rolling tyres.
  o.plant_sets = {"sim.ground.friction_coefficient=0"};
  RowSink sink;
  const nlohmann::json s = run_scenario(o, &sink);
  ASSERT_EQ(s["control_dt_s"].get<double>(), fx["dt_s"].get<double>());
  ASSERT_EQ(s["ground_contact_angle_rad"].get<double>(), fx["ground_contact_angle_rad"].get<double>());

  // The 3D plant's unequal left/right friction adds a yaw of ~1e-5 rad, whose
  // effect on pitch is second order (psi_dot^2 ~ 1e-9): RK4 at 1 kHz and that
  // coupling stay below these tolerances (measured: largest difference of
  // any column 1.8e-9, in the rates just before contact).
  const auto& ticks = fx["ticks"];
  ASSERT_GE(sink.rows.size(), ticks.size());
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const auto& want = ticks[k];
    const TelemetryRow& got = sink.rows[k];
    ASSERT_DOUBLE_EQ(got.t, want["t"].get<double>());
    EXPECT_NEAR(got.true_theta, want["theta"].get<double>(), 1e-9) << "t = " << got.t;
    EXPECT_NEAR(got.true_theta_dot, want["theta_dot"].get<double>(), 1e-8) << "t = " << got.t;
    EXPECT_NEAR(got.true_phi, want["phi"].get<double>(), 1e-9) << "t = " << got.t;
    EXPECT_NEAR(got.true_phi_dot, want["phi_dot"].get<double>(), 1e-8) << "t = " << got.t;
  }
  // Contact time: interpolated between 1 ms sub-steps.
  EXPECT_NEAR(s["fall_time_s"].get<double>(), fx["fall_time_s"].get<double>(), 2e-6);
  // One row after the contact, then the run stops.
  EXPECT_EQ(sink.rows.size(), ticks.size() + 1);
}

}  // namespace
}  // namespace bb
