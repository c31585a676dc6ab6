#include "balancebot/control/lqr_gain.hpp"

#include "balancebot/io/config.hpp"
#include "balancebot/model/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>

namespace bb {

LqrGain lqr_gain(const Config& cfg) {
  const LinearModel lin = linearize_upright(cfg);
  const DiscreteSystem d = c2d_zoh(lin.A, lin.B, cfg.control.dt_s);
  const Eigen::Matrix4d A = d.Ad;
  const Eigen::Vector4d B = d.Bd;
  const Eigen::Matrix4d Q = cfg.control.lqr.q;
  const double R = cfg.control.lqr.r;
  // Riccati value iteration P <- Q + A'PA - A'PB (R + B'PB)^-1 B'PA.
  Eigen::Matrix4d P = Q;
  for (int it = 0; it < 200000; ++it) {
    const double s = R + B.dot(P * B);
    const Eigen::RowVector4d K = (B.transpose() * P * A) / s;
    const Eigen::Matrix4d Pn = Q + A.transpose() * P * (A - B * K);
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = 0.5 * (Pn + Pn.transpose());
    if (change <= 1e-12 * std::max(1.0, P.cwiseAbs().maxCoeff())) break;
  }
  LqrGain g;
  g.k = (B.transpose() * P * A) / (R + B.dot(P * B));
  const Eigen::Matrix4d Acl = A - B * g.k;
  Eigen::EigenSolver<Eigen::Matrix4d> es(Acl);
  if (!g.k.allFinite() || es.eigenvalues().cwiseAbs().maxCoeff() >= 1.0)
    throw std::runtime_error("lqr: no stabilising solution of the discrete Riccati equation for control.lqr");
  g.nbar = -g.k(kPhi);
  return g;
}

}  // namespace bb
