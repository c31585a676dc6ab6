#include "balancebot/model/transfer_functions.hpp"

namespace bb {

TransferFunction g1_theta_per_duty(const LinearModel& m) {
  Eigen::RowVectorXd C = Eigen::RowVectorXd::Zero(4);
  C(kTheta) = 1.0;
  return ss_to_tf(m.A, m.B, C);
}

TransferFunction phi_per_duty(const LinearModel& m) {
  Eigen::RowVectorXd C = Eigen::RowVectorXd::Zero(4);
  C(kPhi) = 1.0;
  return ss_to_tf(m.A, m.B, C);
}

TransferFunction g2_phi_per_theta(const PlanarCoefficients& k_in) {
  const PlanarCoefficients k = upright_coefficients(k_in);
  const double den_lead = k.a + k.c;
  return {{-(k.c + k.d) / den_lead, 0.0, k.mgl / den_lead}, {1.0, 0.0, 0.0}};
}

}  // namespace bb
