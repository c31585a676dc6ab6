#pragma once
/// @file cascade_impl.hpp
/// Template definition of loop_margins (included by cascade.hpp).

#include <cmath>
#include "balancebot/core/bisect.hpp"
#include <numbers>

namespace bb {

template <class F>
LoopMargins loop_margins(F&& loop, double dt_s) {
  constexpr int kPoints = 4000;
  const double w_lo = 1e-3, w_hi = std::numbers::pi / dt_s;
  const double ratio = std::log(w_hi / w_lo);
  auto w_at = [&](int i) { return w_lo * std::exp(ratio * i / (kPoints - 1)); };
  auto bisect_w = [&](double a, double b, auto&& f) { return bisect(a, b, f, {0.0, 1e-10, 200}); };
  auto im = [&](double w) { return std::imag(loop(w)); };
  auto mag = [&](double w) { return std::abs(loop(w)) - 1.0; };
  LoopMargins m;
  double best_gm = INFINITY, best_pm = INFINITY;
  auto take_gm = [&](double w) {
    const std::complex<double> l = loop(w);
    if (!(std::real(l) < 0.0)) return;
    const double gm = 1.0 / std::abs(l);
    const double db = 20.0 * std::log10(gm);
    if (std::abs(db) < best_gm) {
      best_gm = std::abs(db);
      m.gain_margin_abs = gm;
      m.gain_margin_db = db;
      m.phase_crossover_radps = w;
    }
  };
  double w_prev = w_at(0);
  std::complex<double> l_prev = loop(w_prev);
  for (int i = 1; i < kPoints; ++i) {
    const double w = w_at(i);
    const std::complex<double> l = loop(w);
    if ((std::imag(l) < 0) != (std::imag(l_prev) < 0) && (std::real(l) < 0 || std::real(l_prev) < 0)) take_gm(bisect_w(w_prev, w, im));
    if ((std::abs(l) < 1.0) != (std::abs(l_prev) < 1.0)) {
      const double wc = bisect_w(w_prev, w, mag);
      double pm = 180.0 + std::arg(loop(wc)) * 180.0 / std::numbers::pi;
      if (pm > 180.0) pm -= 360.0;
      if (std::abs(pm) < best_pm) {
        best_pm = std::abs(pm);
        m.phase_margin_deg = pm;
        m.gain_crossover_radps = wc;
      }
    }
    w_prev = w;
    l_prev = l;
  }
  // At the Nyquist frequency L is real: a negative value there is a phase crossover too.
  const std::complex<double> l_ny = loop(w_hi);
  if (std::abs(std::imag(l_ny)) <= 1e-9 * std::abs(l_ny)) take_gm(w_hi);
  return m;
}

}  // namespace bb
