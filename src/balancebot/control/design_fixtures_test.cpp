/// Model, ZOH discretisation and dlqr against scipy (tools/fixtures/make_design_fixtures.py:
/// scipy.signal.cont2discrete(method='zoh'), scipy.linalg.solve_discrete_are).
#include "balancebot/control/dare.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

namespace bb {
namespace {

nlohmann::json load_fixtures() {
  std::ifstream in(std::string(BB_SOURCE_DIR) + "/src/balancebot/control/testdata/design_fixtures.json");
  EXPECT_TRUE(in.good()) << "missing design_fixtures.json";
  return nlohmann::json::parse(in);
}

Eigen::MatrixXd matrix(const nlohmann::json& rows) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.at(0).size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = rows.at(static_cast<std::size_t>(i)).at(static_cast<std::size_t>(j)).get<double>();
  return m;
}

/// max |x - want| / max(1e-300, max |want|): relative to the matrix's size, entry by entry.
double rel_err(const Eigen::MatrixXd& x, const Eigen::MatrixXd& want) {
  EXPECT_EQ(x.rows(), want.rows());
  EXPECT_EQ(x.cols(), want.cols());
  if (x.rows() != want.rows() || x.cols() != want.cols()) return INFINITY;
  return (x - want).cwiseAbs().maxCoeff() / std::max(1e-300, want.cwiseAbs().maxCoeff());
}

// Tolerances: model and ZOH agree to round-off (1e-12); S and K to 1e-9 (two different
// algorithms: doubling here, scipy's generalised Schur method).
constexpr double kModelTol = 1e-12, kZohTol = 1e-12, kRiccatiTol = 1e-9;

TEST(DesignFixtures, SeedRobotModelMatchesScipy) {
  const nlohmann::json doc = load_fixtures();
  const nlohmann::json& s = doc.at("systems").at(0);
  ASSERT_EQ(s.at("name"), "seed_robot");
  const ControllerConfig cfg;
  const LinearModel lin = linearize_upright(cfg.robot, cfg.motors);
  EXPECT_LT(rel_err(lin.A, matrix(s.at("A"))), kModelTol);
  EXPECT_LT(rel_err(lin.B, matrix(s.at("B"))), kModelTol);
  EXPECT_EQ(cfg.control.dt_s, s.at("dt").get<double>());
}

TEST(DesignFixtures, ZohAndDlqrMatchScipyOnEverySystem) {
  const nlohmann::json doc = load_fixtures();
  ASSERT_GE(doc.at("systems").size(), 4u);
  for (const nlohmann::json& s : doc.at("systems")) {
    SCOPED_TRACE(s.at("name").get<std::string>());
    const double dt = s.at("dt").get<double>();
    if (s.contains("A")) {
      const DiscreteSystem d = c2d_zoh(matrix(s.at("A")), matrix(s.at("B")), dt);
      EXPECT_LT(rel_err(d.Ad, matrix(s.at("Ad"))), kZohTol);
      EXPECT_LT(rel_err(d.Bd, matrix(s.at("Bd"))), kZohTol);
    }
    const DlqrResult r = dlqr(matrix(s.at("Ad")), matrix(s.at("Bd")), matrix(s.at("Q")), matrix(s.at("R")));
    EXPECT_LT(rel_err(r.S, matrix(s.at("S"))), kRiccatiTol);
    EXPECT_LT(rel_err(r.K, matrix(s.at("K"))), kRiccatiTol);
    EXPECT_NEAR(std::abs(r.closed_loop_eigenvalues[0]), s.at("closed_loop_spectral_radius").get<double>(), 1e-9);
    EXPECT_LT(r.relative_residual, 1e-10);
  }
}

}  // namespace
}  // namespace bb
