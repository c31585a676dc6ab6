#pragma once
/// @file discrete_tf.hpp
/// Discrete-time SISO transfer functions in z and the discrete PID of the report's
/// cascade (Table I, eq. 17-18, 21, 31), with MATLAB `pid(Kp, Ki, Kd, Tf, Ts)` semantics.

#include "balancebot/core/pid_gains.hpp"
#include "balancebot/core/linear_system.hpp"

#include <complex>

namespace bb {

/// H(z) = num(z) / den(z), coefficients in descending powers of z (MATLAB order),
/// sampled with period dt_s. pid_discrete_tf returns den monic (den[0] == 1), so the
/// difference equation is y[k] = sum_i num[i] x[k-i+d] - sum_{i>=1} den[i] y[k-i]
/// with d = deg(den) - deg(num) samples of delay.
struct DiscreteTf {
  Polynomial num;
  Polynomial den;
  double dt_s = 0.0;  ///< sample period [s]
};

/// Discrete PID with a filtered derivative, exactly MATLAB `pid(Kp, Ki, Kd, Tf, Ts)`
/// with its defaults IFormula = DFormula = 'ForwardEuler':
///
///   C(z) = Kp + Ki Ts / (z - 1) + Kd / (Tf + Ts / (z - 1))
///
/// Over the common denominator (z - 1)(Tf z + Ts - Tf), made monic by dividing by Tf:
///
///   num = [Kp Tf + Kd,
///          Kp (Ts - 2 Tf) + Ki Ts Tf - 2 Kd,
///          Kp (Tf - Ts) + Ki Ts (Ts - Tf) + Kd] / Tf
///   den = [1, Ts/Tf - 2, 1 - Ts/Tf]
///
/// The filter pole is z = 1 - Ts/Tf, inside the unit circle iff Tf > Ts/2.
/// Terms with a zero gain are left out (MATLAB's minimal form): Kd = 0 drops the
/// filter factor, Ki = 0 drops the integrator factor, so a pure P gives Kp / 1.
/// @param g    gains; g.tf_s is Tf [s]
/// @param dt_s sample period Ts [s]
/// @throws std::invalid_argument if any gain, Tf or Ts is non-finite, Ts <= 0, or
///         Tf < Ts/2 (the ForwardEuler derivative filter would be unstable).
DiscreteTf pid_discrete_tf(const PidGains& g, double dt_s);

/// Evaluates H at complex z: num(z) / den(z).
std::complex<double> evaluate(const DiscreteTf& h, std::complex<double> z);

/// Frequency response H(e^{j omega Ts}) at angular frequency omega [rad/s].
std::complex<double> frequency_response(const DiscreteTf& h, double omega_radps);

/// Product H1 H2 (series connection). @throws std::invalid_argument if the sample periods differ.
DiscreteTf series(const DiscreteTf& h1, const DiscreteTf& h2);

/// DC gain H(1). +-infinity (sign of num(1)) when den(1) == 0 (an integrator); NaN only if
/// num(1) == den(1) == 0 (an uncancelled common factor z - 1).
double dc_gain(const DiscreteTf& h);

}  // namespace bb
