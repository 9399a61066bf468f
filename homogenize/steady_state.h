// Steady state and uncertainty (docs/theory/homogenization.md#steady-state-and-uncertainty): MSER-5 truncation with a trend test,
// Flyvbjerg-Petersen block averaging with plateau detection, and seed ensembles with chi^2.
#pragma once

#include <string>
#include <vector>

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

/// Start of steady state for one stage (docs/theory/homogenization.md#steady-state-and-uncertainty).
struct SteadyStateResult {
  bool steady = false;          ///< a steady state was found and passed the trend test
  int start_index = 0;          ///< first sample of the steady window
  double start_strain = 0.0;    ///< gamma_ss
  double end_strain = 0.0;      ///< last strain of the window
  double trend = 0.0;           ///< slope of a linear fit of the retained part times its strain span
  double trend_limit = 0.0;     ///< 2 SE of the trend = 2 sqrt(12) SE(mean) of the retained part
  std::string reason;           ///< why not steady, empty if steady
};

/// Truncation by MSER-5 on each series (mu and H: take the larger start), then the trend test on
/// each retained series: |slope| * span < 2 SE of that trend (sqrt(12) SE of the mean, by blocks). If the trend test fails,
/// the start moves on by a tenth of the stage while a quarter of the stage remains. strain: sample strains.
SteadyStateResult DetectSteadyState(const std::vector<double>& strain,
                                    const std::vector<std::vector<double>>& series);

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
