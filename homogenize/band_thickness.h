// Shear band thickness (docs/theory/homogenization.md#shear-band-thickness): erf fit of particle velocities (primary), the
// wall-attached one-sided variant, and the secondary measures (FWHM of the CG shear rate corrected for
// the kernel width, 5-95 % width, tanh fit).
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

namespace gouge::homogenize {

/// 2 sqrt(2 ln 2): FWHM of a Gaussian over its standard deviation.
inline constexpr double kFwhmOverSigma = 2.3548200450309493;
/// tanh profile: FWHM of sech^2 over delta, 2 acosh(sqrt 2).
inline constexpr double kTanhFwhmOverDelta = 1.7627471740390860;
/// 5-95 % width of an erf profile over s: 2 * 1.6448536.
inline constexpr double kWidth5To95OverSigma = 3.2897072539029448;

/// Result of one band fit; standard errors from the least-squares covariance s_res^2 (J^T J)^-1.
struct BandFit {
  bool converged = false;
  bool wall_attached = false;   ///< y_c within 2 s of a plate: one-sided fit, t_b = half-width
  int wall = 0;                 ///< -1 bottom, +1 top, 0 none
  double v0 = 0.0, dv = 0.0;    ///< velocity far above the band, velocity jump, m/s
  double y_c = 0.0, s = 0.0;    ///< band centre and standard deviation, m
  double se_v0 = 0.0, se_dv = 0.0, se_y_c = 0.0, se_s = 0.0;
  double t_b = 0.0, se_t_b = 0.0;  ///< thickness 2.355 s (1.177 s if wall-attached), m
  double rms_residual = 0.0;    ///< m/s
  int iterations = 0;
};

/// Levenberg-Marquardt fit of v_x(y) = V0 + dV/2 [1 - erf((y - y_c)/(sqrt2 s))] to particle velocities
/// (y_i, v_i). If the fitted centre lies within 2 s of a plate (y_bottom, y_top), the one-sided form
/// v = V0 + dV [1 - erf(|y - y_w|/(sqrt2 s))] with y_w at that plate is fitted instead and flagged.
BandFit FitErfBand(const std::vector<double>& y, const std::vector<double>& v, double y_bottom, double y_top);

/// The one-sided (wall-attached) fit alone, centre fixed at y_wall.
BandFit FitWallBand(const std::vector<double>& y, const std::vector<double>& v, double y_wall, int wall);

/// Tanh fit v = V0 + dV/2 [1 - tanh((y - y_c)/delta)]: returns the fit with s := delta and t_b = 1.763 delta.
BandFit FitTanhBand(const std::vector<double>& y, const std::vector<double>& v);

/// Secondary measure from a coarse-grained shear-rate profile: FWHM of gamma_dot(y) -> s_w =
/// FWHM / 2.355, corrected s = sqrt(s_w^2 - var_kernel) (docs/theory/homogenization.md#coarse-graining); t_b = 2.355 s.
struct FwhmBand {
  bool found = false;        ///< both half-maximum crossings inside the profile
  double peak_y = 0.0;       ///< m
  double fwhm = 0.0;         ///< of the smoothed profile, m
  double s_w = 0.0, s = 0.0; ///< smoothed and corrected standard deviations, m
  double t_b = 0.0;          ///< m
  double width_5_95 = 0.0;   ///< 3.29 s, m
};
FwhmBand FwhmThickness(const Eigen::ArrayXd& y, const Eigen::ArrayXd& shear_rate, double kernel_variance);

/// Band measured per strain window and then averaged (docs/theory/homogenization.md#shear-band-thickness: bands wander).
struct BandAverage {
  int windows = 0;
  double t_b = 0.0, se_t_b = 0.0;  ///< mean over windows, SE = sd / sqrt(n) (or the fit SE if n = 1)
  double y_c = 0.0, se_y_c = 0.0;
  int wall_attached = 0;           ///< windows flagged wall-attached
};
BandAverage AverageBands(const std::vector<BandFit>& fits);

}  // namespace gouge::homogenize
