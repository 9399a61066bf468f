// Consistency checks C1-C4 (docs/theory/homogenization.md, "Consistency checks"), per snapshot. C2 and C3 are identities of the
// coarse-graining (they close to round-off whatever the forces); C1 and C4 compare the profile with
// plate forces and grain masses, and C1 closes exactly only in static equilibrium (otherwise the
// Love-Weber remainder -sum F_p y_p / (A H_c) is what is left; it averages out in steady state).
#pragma once

#include <string>

#include "dem/snapshot.h"
#include "homogenize/cosserat_fields.h"

namespace gouge::homogenize {

/// C1 for one stress component sigma_iy (i = x: shear, i = y: normal).
struct GlobalStressCheck {
  int component = 0;            ///< i
  double h_c = 0.0;             ///< difference of f_i-weighted mean plate contact heights, m
  double profile_mean = 0.0;    ///< (1/H_c) int sigma_iy dy over the grid (trapezoid), Pa
  double contact_mean = 0.0;    ///< (1/(A H_c)) sum_c f_i L_y: exact layer integral of sigma^c_iy / H_c, Pa
  double plate_traction = 0.0;  ///< F^top_i / A, force of the top plate on the grains over A, Pa
  double love_weber_remainder = 0.0;  ///< -(1/(A H_c)) sum_p F_pi y_p, Pa (zero in static equilibrium)
  double identity_error = 0.0;  ///< |contact_mean - plate_traction - love_weber_remainder| / |plate_traction|
  double mismatch = 0.0;        ///< (profile_mean - plate_traction) / |plate_traction|
};

/// All checks of one snapshot.
struct BalanceReport {
  double momentum_error = 0.0;  ///< C2: max_y |residual| / max_y |terms|, per snapshot (round-off)
  double angular_error = 0.0;   ///< C3: same for the angular momentum balance
  double mass_grains = 0.0;     ///< sum m_p, kg
  double mass_profile = 0.0;    ///< C4: A int rho dy, exact through the CDF (mass_below), kg
  double mass_profile_trapezoid = 0.0;  ///< A int rho dy by the trapezoid rule on the grid, kg
  double mass_error = 0.0;      ///< |mass_profile - mass_grains| / mass_grains
  GlobalStressCheck shear, normal;  ///< C1 for sigma_xy and sigma_yy
  /// One line per check with the numbers, for the run summary.
  std::string Summary() const;
};

/// C1: global stress check for sigma_iy from the snapshot's contacts and the profile.
GlobalStressCheck CheckGlobalStress(const dem::Snapshot& s, const Profile& p, int component);

/// C1-C4 for one snapshot and its profile (which must cover the whole layer).
BalanceReport CheckBalances(const dem::Snapshot& s, const Profile& p);

/// Trapezoid integral of a per-point field over the grid.
double Integrate(const Eigen::ArrayXd& y, const Eigen::ArrayXd& f);

}  // namespace gouge::homogenize
