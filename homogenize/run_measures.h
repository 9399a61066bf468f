// Measurements `gouge homogenize` takes from a run beyond the coarse-grained profiles: the elastic
// moduli G and K from the plate series, the plate friction series from both plates, and the band fits
// per strain window (docs/theory/homogenization.md, "Parameter export", "Steady state and
// uncertainty", "Shear band thickness"). Plain data in, plain
// data out: apps/ reads the run folder and passes the columns.
#pragma once

#include <string>
#include <vector>

#include "dem/snapshot.h"
#include "homogenize/band_thickness.h"

namespace gouge::homogenize {

/// A modulus measured from a series, with how.
struct ModulusEstimate {
  bool found = false;
  double value = 0.0, standard_error = 0.0;  ///< Pa (SE NaN if from two points)
  double strain_begin = 0.0, strain_end = 0.0;  ///< range of the series used
  int points = 0;
  std::string method;  ///< one line for the provenance
};

/// G = initial slope of tau vs gamma (docs/theory/homogenization.md#parameter-export). tau[i] is the mean shear stress over the output
/// interval (strain[i-1], strain[i]] of the first shear stage, strain[i] its stage strain (strain[-1]
/// = 0), so it is fitted at the interval midpoints: tau = tau_0 + G gamma_mid over the intervals with
/// gamma_mid < gamma_max (the elastic range, 1e-4), or, if fewer than two lie there, over the first three
/// intervals (then the initial loading tangent: a lower bound of the elastic G, and the method line
/// says so). tau is signed (positive in the direction of shear), so a residual shear stress left by
/// the compaction enters as the intercept, not as stiffness.
ModulusEstimate ShearModulusFromSeries(const std::vector<double>& stage_strain, const std::vector<double>& tau,
                                       double gamma_max = 1e-4);

/// K = dp/d eps_v in confinement (docs/theory/homogenization.md#parameter-export) from the compress stage: sigma_n[i] (Pa) and height[i]
/// (m). The layer is compressed uniaxially (x, z periodic and fixed), so d sigma_yy / d eps_yy is
/// the constrained modulus M; with the K0 of the end of compaction p = sigma_n (1 + 2 K0) / 3 and
/// K = M (1 + 2 K0) / 3. M is the slope of sigma_n vs eps_v = ln(H_ref / H) over the loading branch
/// where sigma_n first rises from 0.5 P to P (up to the first sample at or above P). Rearrangement contributes, so this is a lower
/// bound of the elastic K (the method line says so).
ModulusEstimate ConfinementModulus(const std::vector<double>& sigma_n, const std::vector<double>& height,
                                   double target_pressure, double k0_mean);

/// Plate friction series of docs/theory/homogenization.md#steady-state-and-uncertainty: tau = (|F_top_x| + |F_bot_x|) / (2A), sigma_n likewise,
/// mu = tau / sigma_n, from the time-series plate force columns (N).
void PlateSeries(const std::vector<double>& top_fx, const std::vector<double>& bottom_fx,
                 const std::vector<double>& top_fy, const std::vector<double>& bottom_fy, double area,
                 std::vector<double>* tau, std::vector<double>* sigma_n, std::vector<double>* mu);

/// Band fits per strain window (docs/theory/homogenization.md#shear-band-thickness): the snapshots (ordered by strain) with strain >=
/// strain_begin are grouped into consecutive windows of `window` strain; in each, the particle
/// heights and x velocities of all its snapshots are pooled and fitted by FitErfBand between the
/// plates y_bottom, y_top. Windows with fewer than `min_snapshots` snapshots are merged into the
/// previous one.
std::vector<BandFit> BandFitsByWindow(const std::vector<const dem::Snapshot*>& snapshots, double strain_begin,
                                      double window, double y_bottom, double y_top, int min_snapshots = 1);

}  // namespace gouge::homogenize
