// Closed-form solutions of the linear elastic Cosserat layer used by the verification tests (docs/theory/cosserat.md#closed-form-solutions).
#pragma once

#include <cmath>

namespace gouge::cosserat::exact {

/// Elastic layer of height H, bottom u_x = U, top u_x = 0, omega_z = 0 at both plates (docs/theory/cosserat.md#closed-form-solutions, elastic boundary layer).
struct ElasticBoundaryLayer {
  double G, Gc, M, H, U;  ///< Pa, Pa, N, m, m

  /// Characteristic length l_c = sqrt(M (G + Gc) / (4 G Gc)), m.
  double Length() const { return std::sqrt(M * (G + Gc) / (4.0 * G * Gc)); }
  /// Uniform shear stress sigma_xy, Pa (negative for U > 0).
  double SigmaXY() const {
    const double l = Length();
    return -G * U / (H - 2.0 * Gc * l / (G + Gc) * std::tanh(H / (2.0 * l)));
  }
  /// Micro-rotation omega_z(y), rad.
  double Omega(double y) const {
    const double l = Length();
    return -SigmaXY() / (2.0 * G) * (1.0 - std::cosh((y - H / 2) / l) / std::cosh(H / (2 * l)));
  }
  /// Displacement u_x(y) = U + int_0^y (sigma_xy - 2 Gc omega)/(G + Gc), m.
  double Ux(double y) const {
    const double l = Length(), s = SigmaXY();
    const double c = std::cosh(H / (2 * l));
    const double int_omega =
        -s / (2.0 * G) * (y - l * (std::sinh((y - H / 2) / l) + std::sinh(H / (2 * l))) / c);
    return U + (s * y - 2.0 * Gc * int_omega) / (G + Gc);
  }
  /// Couple stress mu_zy(y) = M omega', N/m.
  double MuZY(double y) const {
    const double l = Length();
    return M * (-SigmaXY() / (2.0 * G)) * (-std::sinh((y - H / 2) / l) / (l * std::cosh(H / (2 * l))));
  }
};

/// Perfect plasticity, K0 = 1, free rotation (docs/theory/cosserat.md#closed-form-solutions, perfect plasticity): tau = min(G gamma, mu P).
inline double PerfectPlasticTau(double G, double mu, double P, double gamma) {
  return std::min(G * gamma, mu * P);
}

/// Linear hardening mu_f = mu0 + h gamma^p (docs/theory/cosserat.md#closed-form-solutions, linear hardening): tau after yield, Pa.
inline double LinearHardeningTau(double G, double mu0, double h, double P, double gamma) {
  const double elastic = G * gamma;
  if (elastic <= mu0 * P) return elastic;
  return P * (mu0 + h * gamma) / (1.0 + h * P / G);
}

}  // namespace gouge::cosserat::exact
