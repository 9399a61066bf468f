// Shear band thickness of the Cosserat layer by the definitions of docs/theory/homogenization.md#shear-band-thickness, applied to the
// plastic shear-rate profile (docs/theory/cosserat.md#discretisation-and-solution) so that t_b compares like for like with the DEM.
#pragma once

#include <vector>

namespace gouge::cosserat {

/// Result of the band fit.
struct BandFit {
  bool valid = false;          ///< a plastic band exists (some yielding, fitted t_b < H0)
  bool wall_attached = false;  ///< centre within 2 s of a plate: one-sided fit, t_b = 1.177 s
  double thickness = 0;        ///< primary t_b: 2 sqrt(2 ln 2) s of the erf fit (or 1.177 s), m
  double centre = 0;           ///< y_c, m
  double s = 0;                ///< erf standard deviation, m
  double fwhm = 0;             ///< secondary: full width at half maximum of the rate profile, m
  double width_5_95 = 0;       ///< secondary: 5-95 % width of the integrated plastic velocity, m
  double rms = 0;              ///< fit residual over the velocity jump, -
};

/// Fits the band to a plastic shear-rate profile given at integration points y_gp (2 per element of a
/// uniform mesh of `cells` elements over [0, height]); rate >= 0 (any unit).
BandFit FitBand(const std::vector<double>& y_gp, const std::vector<double>& rate, double height, int cells);

}  // namespace gouge::cosserat
