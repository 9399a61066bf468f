// Normal contact parts. Hertz: f_n = k_n delta with k_n = (4/3) Y* sqrt(R* delta) (the secant
// stiffness LIGGGHTS calls kn; docs/theory/contact-law.md, "Normal force: Hertz").
#pragma once

#include <cmath>

namespace gouge::dem {

struct HertzNormal {
  static constexpr bool kActive = true;
  static constexpr int kHistorySize = 0;

  double y_star = 0.0;  ///< effective Young's modulus, Pa

  struct Out {
    double k_n;      ///< secant stiffness, N/m
    double force;    ///< elastic normal force, N
    double sqrt_rd;  ///< sqrt(R* delta), m
  };
  Out Evaluate(double delta, double r_eff) const {
    const double sqrt_rd = std::sqrt(r_eff * delta);
    const double k_n = (4.0 / 3.0) * y_star * sqrt_rd;
    return {k_n, k_n * delta, sqrt_rd};
  }
  /// Stored elastic energy (2/5) k_n delta^2, J.
  static double Energy(const Out& o, double delta) { return 0.4 * o.force * delta; }
};

}  // namespace gouge::dem
