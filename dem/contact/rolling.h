// Rolling resistance parts. EPSD, the elastic-plastic spring-dashpot of Iwashita & Oda (1998) and
// Ai et al. (2011) as LIGGGHTS' `rolling_friction epsd` implements it (issue 2, SCIENCE.md 1.9):
//   relative rotation rate   w_r = (w_i - w_j) projected onto the contact plane
//   spring                   M^k <- M^k - k_r w_r dt,  k_r = 2.25 k_n mu_r^2 R*^2
//   plastic cap              |M^k| <= M^m = mu_r R* |f_n|  (rescaled at the cap)
//   dashpot                  M^d = -C_r w_r while |M^k| < M^m, zero at the cap,  C_r = 2 eta_r sqrt(I* k_r)
// The stored M^k is the moment on i; it turns with the contact frame (LIGGGHTS keeps it fixed in
// space: FIELD.md item 7), which makes a rigidly co-rotating pair feel no rolling moment.
#pragma once

namespace gouge::dem {

struct NoRolling {
  static constexpr bool kActive = false;
  static constexpr bool kDashpot = false;
  static constexpr int kHistorySize = 0;
};

template <bool kWithDashpot>
struct EpsdRolling {
  static constexpr bool kActive = true;
  static constexpr bool kDashpot = kWithDashpot;
  static constexpr int kHistorySize = 3;  ///< M^k, N m

  double mu_r = 0.0;   ///< rolling friction coefficient
  double eta_r = 0.0;  ///< rolling viscous damping ratio (used only if kDashpot)

  /// Rolling stiffness 2.25 k_n mu_r^2 R*^2, N m/rad.
  double Stiffness(double k_n, double r_eff) const { return 2.25 * k_n * mu_r * mu_r * r_eff * r_eff; }
};

}  // namespace gouge::dem
