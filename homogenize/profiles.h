// Run-time entry points of the coarse graining (kernel chosen by keyword), and time averages of
// profiles over a steady window with block errors (docs/theory/homogenization.md#coarse-graining, docs/theory/homogenization.md#consistency-checks, docs/theory/homogenization.md#steady-state-and-uncertainty).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "dem/snapshot.h"
#include "homogenize/cg_kernel.h"
#include "homogenize/cosserat_fields.h"

namespace gouge::homogenize {

/// How to coarse-grain. width <= 0 selects the default w = 0.5 d50 (docs/theory/homogenization.md#coarse-graining).
struct CgOptions {
  KernelKind kernel = KernelKind::kGaussian;
  double width = 0.0;    ///< kernel standard deviation w, m
  double spacing = 0.0;  ///< grid spacing, m; <= 0 selects w/4
};

/// Kernel keyword ("gaussian", "lucy", "heaviside") to kind; throws gouge::InputError otherwise.
KernelKind ParseKernel(std::string_view name, const std::string& source = "command line");

/// Median diameter d50 of the grains (by number), m.
double MedianDiameter(const dem::ParticleSnapshot& p);

/// Width the options resolve to for this snapshot: options.width, or 0.5 d50, m.
double ResolveWidth(const dem::Snapshot& s, const CgOptions& o);

/// Cutoff of the kernel the options select, m.
double ResolveCutoff(const dem::Snapshot& s, const CgOptions& o);

/// Variance of the kernel the options select, m^2 (w^2 for Lucy and Heaviside, m1 w^2 for the
/// truncated Gaussian): what FwhmThickness subtracts (docs/theory/homogenization.md#coarse-graining).
double KernelVariance(const dem::Snapshot& s, const CgOptions& o);

/// Default grid of a snapshot (docs/theory/homogenization.md#coarse-graining): spacing w/4 from y_b - c to y_t + c, widened to cover
/// every grain's kernel (MakeCoveringGrid).
ProfileGrid GridFor(const dem::Snapshot& s, const CgOptions& o);

/// Profile of one snapshot on the given grid.
Profile ComputeProfile(const dem::Snapshot& s, const CgOptions& o, const ProfileGrid& grid);

/// Window fields between two snapshots of the same run (matched by particle id).
WindowProfile ComputeWindowProfile(const dem::Snapshot& begin, const dem::Snapshot& end,
                                   const CgOptions& o, const ProfileGrid& grid);

/// Rotation boundary ratio eta_omega = W_z / Omega_dot_z at y_b + d50 and y_t - d50 (docs/theory/homogenization.md#fields).
struct RotationBoundaryRatio {
  double bottom = 0.0, top = 0.0;
};
RotationBoundaryRatio EtaOmega(const dem::Snapshot& s, const CgOptions& o);
/// The same from a (time-averaged) profile, by linear interpolation at y_b + d50 and y_t - d50.
RotationBoundaryRatio EtaOmega(const Profile& p, double d50);

/// Linear interpolation of row `row` of a per-point field at y (NaN outside the grid).
double Interpolate(const Profile& p, const Eigen::ArrayXXd& field, int row, double y);

/// Mean of profiles on a common grid, field by field (NaN entries are skipped per point).
Profile MeanProfile(const std::vector<Profile>& profiles);

/// Transient profiles averaged over consecutive strain windows of width dgamma_w (default 0.25),
/// labelled by their centre (docs/theory/homogenization.md#steady-state-and-uncertainty). strain[k] is the strain of profiles[k] (increasing).
struct WindowedProfile {
  double strain_begin = 0.0, strain_end = 0.0, strain_centre = 0.0;
  int count = 0;  ///< profiles in the window
  Profile mean;
};
std::vector<WindowedProfile> StrainWindows(const std::vector<Profile>& profiles, const std::vector<double>& strain,
                                           double dgamma_w = 0.25);

/// Time-averaged profile with a standard error per grid point from non-overlapping blocks of
/// `block_length` consecutive profiles (one mean profile per block, docs/theory/homogenization.md#steady-state-and-uncertainty).
struct ProfileStatistics {
  Profile mean;
  Profile standard_error;  ///< same layout; entries are SE of the mean, NaN if fewer than 2 blocks
  int blocks = 0;
};
ProfileStatistics BlockAverage(const std::vector<Profile>& profiles, int block_length);

/// Width study of docs/theory/homogenization.md#coarse-graining: bulk means (over (y_b + max(3w, c), y_t - max(3w, c)) of each width's own kernel)
/// of tau = -sigma_xy, sigma_n = -sigma_yy, p and the solid fraction, for each width, averaged over
/// the snapshots; `plateau` when every width's value lies within `tolerance` (relative) of the
/// default width's (the one closest to 0.5 d50).
struct WidthStudyRow {
  double width = 0.0;  ///< m
  double tau = 0.0, sigma_n = 0.0, pressure = 0.0, solid_fraction = 0.0;
  int bulk_points = 0;
};
struct WidthStudy {
  std::vector<WidthStudyRow> rows;
  double max_deviation = 0.0;  ///< max relative deviation of tau, sigma_n, p, nu from the default width's
  bool plateau = false;
};
WidthStudy StudyWidths(const std::vector<dem::Snapshot>& snapshots, KernelKind kernel,
                       const std::vector<double>& widths_over_d50 = {0.25, 0.5, 1.0, 2.0}, double tolerance = 0.02);

/// Writes a profile as CSV (atomically: temporary name, then rename): columns y, near_plate, then
/// one column per field component (vectors _x/_y/_z, tensors _xx.._zz, force-first), a second
/// line with the units. If `standard_error` is given (same grid), each column is followed by
/// <name>_se.
void WriteProfileCsv(const std::string& path, const Profile& p, const Profile* standard_error = nullptr);

/// Steady-state profile checks (docs/theory/homogenization.md#consistency-checks): constancy of sigma_xy and sigma_yy over the bulk
/// (y_b + max(3w, c), y_t - max(3w, c)) within 2 standard errors (C2, steady; the limit on the largest
/// deviation is corrected for the number of independent points, see deviation_limit), and the time-averaged moment balance
/// d_y mu_zy + sigma_yx - sigma_xy + c_z relative to tau = -<sigma_xy> (C3, target < 1e-2).
struct SteadyProfileCheck {
  double tau = 0.0;                  ///< -bulk mean of sigma_xy, Pa
  double sigma_n = 0.0;              ///< -bulk mean of sigma_yy, Pa
  double shear_max_deviation = 0.0;  ///< max |sigma_xy - mean| / SE over the bulk (pass: <= 2)
  double normal_max_deviation = 0.0; ///< same for sigma_yy
  double shear_gradient = 0.0;       ///< max |d_y sigma_xy + t_x| (y_t - y_b) / tau over the bulk
  double moment_residual = 0.0;      ///< max |d_y mu_zy + sigma_yx - sigma_xy + c_z| / tau over the bulk
  double moment_residual_rms = 0.0;  ///< rms of the same over the bulk
  int bulk_points = 0;               ///< grid points in (y_b + max(3w, c), y_t - max(3w, c))
  int independent_points = 1;        ///< bulk length / (2w): points whose smoothed noise is independent
  double deviation_limit = 2.0;      ///< 2, or the Bonferroni 95 % point for independent_points if larger
  bool constant_stress = false;      ///< both deviations <= deviation_limit
  bool moment_balance = false;       ///< moment_residual_rms < 1e-2
  std::string Summary() const;
};
SteadyProfileCheck CheckSteadyProfile(const ProfileStatistics& stats);

}  // namespace gouge::homogenize
