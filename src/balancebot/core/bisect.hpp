#pragma once
/// @file bisect.hpp
/// Bisection for a sign change of f on [a, b]: halves the interval, keeping
/// the end where f has the other sign than at a, until it is no wider than
/// abs_tol + rel_tol * b or max_iter halvings are done; returns its middle.
/// f(a) and f(b) must differ in sign (the caller checks; otherwise the middle
/// of where the halving ends is no root).

namespace bb {

struct BisectTolerance {
  double abs_tol = 0.0;  ///< width below which it stops, in the units of x
  double rel_tol = 0.0;  ///< plus this fraction of the upper end
  int max_iter = 100;
};

template <class F>
double bisect(double a, double b, F&& f, const BisectTolerance& tol) {
  double fa = f(a);
  for (int it = 0; it < tol.max_iter && b - a > tol.abs_tol + tol.rel_tol * b; ++it) {
    const double mid = 0.5 * (a + b);
    const double fm = f(mid);
    if ((fm < 0) == (fa < 0)) {
      a = mid;
      fa = fm;
    } else {
      b = mid;
    }
  }
  return 0.5 * (a + b);
}

}  // namespace bb
