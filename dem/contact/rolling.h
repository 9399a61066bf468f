// Rolling resistance parts. EPSD, the elastic-plastic spring-dashpot of Iwashita & Oda (1998) and
// Ai et al. (2011) as LIGGGHTS' `rolling_friction epsd` implements it (docs/theory/contact-law.md,
// "Rolling resistance: elastic-plastic spring-dashpot"):
//   relative rotation rate   w_r = (w_i - w_j) projected onto the contact plane
//   spring                   M^k <- M^k - k_r w_r dt,  k_r = 2.25 k_n mu_r^2 R*^2
//   plastic cap              |M^k| <= M^m = mu_r R* |f_n|  (rescaled at the cap)
//   dashpot                  M^d = -C_r w_r while |M^k| < M^m, zero at the cap,  C_r = 2 eta_r sqrt(I* k_r)
// The stored M^k is the moment on i; it turns with the contact frame (LIGGGHTS keeps it fixed in
// space), which makes a rigidly co-rotating pair feel no rolling moment.
//
// The dashpot comes in two updates (docs/theory/time-integration.md, "The stable rolling dashpot"):
//   explicit  M^d = -C_r w_r (the paper's and LIGGGHTS' scheme): stable only below a step limit that
//             falls with eta_r, mu_r and the pressure (time_step.h, DampedModeStepLimit)
//   stable    M^d = -C_eff w_r with C_eff = (I_s / dt) (1 - exp(-C_r dt / I_s)), I_s the contact's share
//             of the spin inertia, 1/2 min(I_i / Z_i, I_j / Z_j) (Z: touching contacts of the grain).
//             C_eff <= I_s / dt bounds every grain's Gershgorin row of the damping map by 1/2, so no
//             spin mode is over-damped for any dt; C_eff = C_r (1 - C_r dt / (2 I_s) + ...) as dt -> 0.
//   implicit  M^d = -C_r w_r at the spins the next kick gives (backward Euler over the contact network):
//             the law applies no dashpot moment but records C_r (0 at the cap) and n in the contact's
//             history; the kernel then solves (M + dt C) w' = M w + dt T for the spins and adds the
//             moments -C_r P_n (w'_i - w'_j) (dem/implicit_dashpot.h). Stable for every dt, the full C_r.
#pragma once

#include <cmath>

namespace gouge::dem {

/// How the rolling dashpot enters the step (scene key time.rolling_dashpot).
enum class DashpotUpdate { kExplicit, kStable, kImplicit };

struct NoRolling {
  static constexpr bool kActive = false;
  static constexpr bool kDashpot = false;
  static constexpr bool kStableDashpot = false;
  static constexpr bool kImplicitDashpot = false;
  static constexpr int kHistorySize = 0;
};

template <bool kWithDashpot, DashpotUpdate kUpdate = DashpotUpdate::kExplicit>
struct EpsdRolling {
  static constexpr bool kActive = true;
  static constexpr bool kDashpot = kWithDashpot;
  /// true: the force loop fills ContactGeometry::i_share and the dashpot uses C_eff
  static constexpr bool kStableDashpot = kWithDashpot && kUpdate == DashpotUpdate::kStable;
  /// true: the law records the dashpot (C_r and n) for the kernel's spin solve instead of applying it
  static constexpr bool kImplicitDashpot = kWithDashpot && kUpdate == DashpotUpdate::kImplicit;
  /// offset of the implicit dashpot's record within the part's history: C_r (N m s/rad, 0 while the
  /// spring is at its cap) and the contact normal n (3)
  static constexpr int kRecordOffset = 3;
  static constexpr int kHistorySize = kImplicitDashpot ? 7 : 3;  ///< M^k, N m (and the implicit record)

  double mu_r = 0.0;   ///< rolling friction coefficient
  double eta_r = 0.0;  ///< rolling viscous damping ratio (used only if kDashpot)

  /// Rolling stiffness 2.25 k_n mu_r^2 R*^2, N m/rad.
  double Stiffness(double k_n, double r_eff) const { return 2.25 * k_n * mu_r * mu_r * r_eff * r_eff; }

  /// Dashpot coefficient C_r = 2 eta_r sqrt(I* k_r), N m s/rad.
  double DashpotCoefficient(double i_eff, double k_r) const { return 2.0 * eta_r * std::sqrt(i_eff * k_r); }
};

/// The stable scheme's coefficient (I_s / dt) (1 - exp(-C_r dt / I_s)), N m s/rad: C_r for small
/// steps, never more than I_s / dt.
inline double StableDashpotCoefficient(double c_r, double i_share, double dt) {
  const double x = c_r * dt / i_share;
  if (!(x > 1e-12)) return c_r;  // also c_r = 0
  return c_r * (-std::expm1(-x) / x);
}

}  // namespace gouge::dem
