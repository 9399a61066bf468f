// Damping parts. Restitution: the Hertz viscoelastic damping LIGGGHTS uses (Tsuji-type, from e):
//   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),  S_n = 2 Y* sqrt(R* delta)
//   gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*),  S_t = 8 G* sqrt(R* delta)
//   beta = ln e / sqrt(ln^2 e + pi^2)
#pragma once

#include <cmath>

namespace gouge::dem {

struct NoDamping {
  static constexpr bool kActive = false;
  static constexpr int kHistorySize = 0;
};

struct RestitutionDamping {
  static constexpr bool kActive = true;
  static constexpr int kHistorySize = 0;

  double y_star = 0.0;  ///< Pa
  double g_star = 0.0;  ///< Pa
  double beta = 0.0;    ///< ln e / sqrt(ln^2 e + pi^2), negative

  static RestitutionDamping FromRestitution(double e, double y_star, double g_star) {
    const double l = std::log(e);
    return {y_star, g_star, l / std::sqrt(l * l + M_PI * M_PI)};
  }
  /// Normal damping coefficient, N s/m.
  double GammaN(double sqrt_rd, double m_eff) const {
    return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2.0 * y_star * sqrt_rd * m_eff);
  }
  /// Tangential damping coefficient, N s/m.
  double GammaT(double sqrt_rd, double m_eff) const {
    return -2.0 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(8.0 * g_star * sqrt_rd * m_eff);
  }
};

}  // namespace gouge::dem
