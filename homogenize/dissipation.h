// Energy dissipation split and energy balance per stage (docs/theory/homogenization.md#energy-dissipation-split). The DEM keeps the
// per-contact ledgers; this works on their stage totals (from timeseries.csv), never on snapshots.
#pragma once

#include <string>
#include <vector>

#include "dem/snapshot.h"

namespace gouge::homogenize {

/// Cumulative energy terms at one output step, J (the columns of the run's time series).
struct EnergyRecord {
  double strain = 0.0;
  double plate_work = 0.0;      ///< work done by the plates on the grains, cumulative
  double kinetic = 0.0;         ///< translational + rotational kinetic energy (state)
  double elastic = 0.0;         ///< stored elastic energy of the contact springs (state)
  double sliding = 0.0;         ///< D_s: tangential plastic work, cumulative
  double rolling_plastic = 0.0; ///< D_rp, cumulative
  double rolling_viscous = 0.0; ///< D_rv, cumulative
  double normal_viscous = 0.0;  ///< D_nv, cumulative (0 when damping is off)
  double tangential_viscous = 0.0;  ///< D_tv, cumulative
};

/// Stage totals between two records (increments of the cumulative terms, changes of the states).
struct DissipationLedger {
  double plate_work = 0.0, d_kinetic = 0.0, d_elastic = 0.0;
  double sliding = 0.0, rolling_plastic = 0.0, rolling_viscous = 0.0, normal_viscous = 0.0,
         tangential_viscous = 0.0;
  /// Sum of all dissipation channels, J.
  double Dissipated() const {
    return sliding + rolling_plastic + rolling_viscous + normal_viscous + tangential_viscous;
  }
};

/// Increments from record `a` to record `b`.
DissipationLedger LedgerBetween(const EnergyRecord& a, const EnergyRecord& b);

/// Fractions of docs/theory/homogenization.md#energy-dissipation-split.
struct DissipationFractions {
  double chi_r = 0.0;          ///< (D_rp + D_rv) / (D_s + D_rp + D_rv)
  double chi_r_plastic = 0.0;  ///< D_rp / (D_s + D_rp)
  double chi_v = 0.0;          ///< (D_rv + D_nv + D_tv) / D_tot
  double sliding = 0.0, rolling_plastic = 0.0, rolling_viscous = 0.0, normal_viscous = 0.0,
         tangential_viscous = 0.0;  ///< each channel over D_tot
};
DissipationFractions Fractions(const DissipationLedger& l);

/// C5: W_plates = D + dE_el + dE_kin, closed within `tolerance` of W_plates (1 % on the quick scene).
struct EnergyBalance {
  double input = 0.0;       ///< plate work, J
  double accounted = 0.0;   ///< dissipated + change of stored elastic + kinetic, J
  double relative_residual = 0.0;  ///< (input - accounted) / |input|
  double tolerance = 0.01;
  bool closed = false;
  std::string Summary() const;
};
EnergyBalance CheckEnergyBalance(const DissipationLedger& l, double tolerance = 0.01);

/// Power the plates deliver to the grains, W: -(F_bot . V_bot + F_top . V_top), the plate forces
/// being those the grains exert on the plates (dem::Snapshot convention).
double PlatePower(const dem::Snapshot& s);

/// Trapezoid integral of power samples over time, J (plate work between snapshots).
double IntegratePower(const std::vector<double>& time, const std::vector<double>& power);

}  // namespace gouge::homogenize
