#pragma once
/// @file design.hpp
/// Everything `balancebot design` computes from a configuration: the linear
/// model, its discretisation, transfer functions and the controllers the robot
/// will run. Replaces the report's MATLAB design work (§II.B, Table IV).

#include "balancebot/io/config.hpp"
#include "balancebot/model/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

#include <complex>
#include <vector>

namespace bb {

struct DesignResult {
  double dt_s = 0.0;
  LinearModel continuous;                          ///< A, B about upright
  DiscreteSystem discrete;                         ///< Ad, Bd (zero-order hold at dt)
  std::vector<std::complex<double>> open_loop_poles;  ///< eigenvalues of A (continuous)
  TransferFunction g1;                             ///< theta / u
  TransferFunction g2;                             ///< phi / theta
};

/// Runs the whole design for `config`.
/// @throws std::runtime_error when a design step fails (e.g. the LQR problem has no stabilising solution).
DesignResult design(const Config& config);

}  // namespace bb
