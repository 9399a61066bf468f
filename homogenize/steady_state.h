// Steady state and uncertainty (docs/theory/homogenization.md#steady-state-and-uncertainty): MSER-5 truncation with a trend test,
// Flyvbjerg-Petersen block averaging with plateau detection, and seed ensembles with chi^2.
#pragma once

#include <string>
#include <vector>

#include "common/steady_value.h"

namespace gouge::homogenize {

/// One level of the Flyvbjerg-Petersen blocking transformation.
struct BlockingLevel {
  int block_length = 1;         ///< samples per block
  int blocks = 0;               ///< number of blocks at this level
  double standard_error = 0.0;  ///< sqrt(c0 / (blocks - 1)) of the block means
  double error_of_error = 0.0;  ///< standard_error / sqrt(2 (blocks - 1))
};

/// Mean and standard error of a correlated series by block averaging (Flyvbjerg & Petersen 1989).
struct BlockAverageResult {
  double mean = 0.0;
  double standard_error = 0.0;   ///< SE at the plateau (or the largest reliable SE if none)
  int plateau_block_length = 0;  ///< samples per block at the plateau
  double decorrelation_strain = 0.0;  ///< plateau block length times the sample spacing in strain
  bool plateau_found = false;    ///< false: the series is too short for its correlation time
  std::vector<BlockingLevel> levels;
};

/// Levels with at least this many blocks are used for the plateau (fewer give an unreliable SE).
inline constexpr int kMinBlocks = 8;

/// Block averaging of x sampled at strain spacing dgamma. The plateau is the first level k whose SE
/// the next two levels do not exceed by more than their combined error bars (a rise beyond that is
/// correlation still being uncovered).
BlockAverageResult BlockAverage(const std::vector<double>& x, double dgamma = 1.0);

/// MSER-5 (White 1997): batch means of 5 samples b_1..b_m; the truncation d (in batches, d <= m/2)
/// minimises sum_{j>d} (b_j - mean)^2 / (m - d)^2. Returns the first retained sample index (5 d).
int MserTruncation(const std::vector<double>& x, int batch = 5);

/// Steady window of one stage (docs/theory/homogenization.md#steady-state-and-uncertainty): the window of the one steady-value definition
/// (common/steady_value.h, EstimateSteadyValue), whose full result is `value`.
struct SteadyStateResult {
  bool steady = false;          ///< a window of >= kMinCorrelationLengths correlation strains passed the trend test
  int start_index = 0;          ///< first sample of the window (not steady: of the stage's second half)
  double start_strain = 0.0;    ///< gamma_ss
  double end_strain = 0.0;      ///< last strain of the window
  double trend = 0.0;           ///< |slope| times span of the worst series over the last window tried
  double trend_limit = 0.0;     ///< 2 SE of that trend = 2 sqrt(12) SE(mean)
  std::string reason;           ///< why not steady, empty if steady
  SteadyValue value;            ///< mean, 1-sigma error (steady only), spread, correlation strain
};

/// series.front() is the quantity (mu), the others (H) must be steady over the same window; a window
/// holding one of flagged_strains (rows the run's watchdog flagged) is not steady (RefuseFlaggedWindow).
SteadyStateResult DetectSteadyState(const std::vector<double>& strain,
                                    const std::vector<std::vector<double>>& series,
                                    const std::vector<double>& flagged_strains = {});

/// Linear interpolation of a series onto fixed strain spacing dgamma from strain.front().
std::vector<double> ResampleAtStrain(const std::vector<double>& strain, const std::vector<double>& x,
                                     double dgamma, std::vector<double>* new_strain = nullptr);

/// Ensemble of N_s seeds (docs/theory/homogenization.md#steady-state-and-uncertainty): mean over seeds, SE = s_between / sqrt(N_s), and the
/// consistency chi^2 = sum (x_k - mean)^2 / SE_k^2 against N_s - 1 degrees of freedom.
struct EnsembleResult {
  int seeds = 0;
  double mean = 0.0;
  double standard_error = 0.0;
  double chi2 = 0.0;
  int dof = 0;
  double p_value = 1.0;           ///< P(chi^2_dof >= chi2)
  bool consistent = true;         ///< p_value >= 0.01: seeds agree within their own errors
};
EnsembleResult CombineSeeds(const std::vector<double>& values, const std::vector<double>& standard_errors);

/// Upper regularised incomplete gamma Q(a, x) (chi^2 tail: Q(dof/2, chi2/2)).
double GammaQ(double a, double x);

/// Least-squares line through (x, y): returns {slope, intercept}.
std::pair<double, double> LinearFit(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace gouge::homogenize
