#include "balancebot/control/dare.hpp"
#include "balancebot/control/design.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

#include <benchmark/benchmark.h>

namespace {

/// The Riccati solve and gain for the seed robot's 4-state discrete model (Q, R of the seed).
void BM_DlqrSeedRobot(benchmark::State& state) {
  const bb::ControllerConfig cfg;
  const bb::LinearModel lin = bb::linearize_upright(cfg.robot, cfg.motors);
  const bb::DiscreteSystem d = bb::c2d_zoh(lin.A, lin.B, cfg.control.dt_s);
  const Eigen::MatrixXd Q = cfg.control.lqr.q;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, cfg.control.lqr.r);
  for (auto _ : state) {
    bb::DlqrResult r = bb::dlqr(d.Ad, d.Bd, Q, R);
    benchmark::DoNotOptimize(r.K.data());
  }
}
BENCHMARK(BM_DlqrSeedRobot);

/// Everything `balancebot design` computes for the seed robot.
void BM_DesignSeedRobot(benchmark::State& state) {
  const bb::ControllerConfig cfg;
  for (auto _ : state) {
    bb::DesignResult r = bb::design(cfg);
    benchmark::DoNotOptimize(&r);
  }
}
BENCHMARK(BM_DesignSeedRobot);

}  // namespace
