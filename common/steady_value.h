// The steady value of a stage: the one definition of "mu_ss +- SE" that the run summary, gouge homogenize, gouge pipeline, gouge study and gouge bench accuracy quote.
//
// A stage is steady when a window at its end passes the trend test and spans at least
// kMinCorrelationLengths correlation strains. The value is the window mean; its error is one standard
// deviation of that mean including the correlation of the series (batch means with batches of two
// correlation strains, never below the zero-frequency spectral estimate from the integrated
// autocorrelation, widened on short windows by kShortWindowWidening). Where no window qualifies the stage is "not steady": no error is quoted, only the
// mean and spread over the stage's second half and the strain a steady value would need.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace gouge {

/// The stage's friction sample: tau / sigma_n with both averaged over the two plates,
/// (|F_top_x| + |F_bot_x|) / (|F_top_y| + |F_bot_y|) (0 without normal force). The time series' mu
/// column is the top plate's alone; the steady value is of this one.
inline double PlateFrictionRatio(double top_fx, double bottom_fx, double top_fy, double bottom_fy) {
  const double n = (top_fy < 0 ? -top_fy : top_fy) + (bottom_fy < 0 ? -bottom_fy : bottom_fy);
  const double t = (top_fx < 0 ? -top_fx : top_fx) + (bottom_fx < 0 ? -bottom_fx : bottom_fx);
  return n > 0.0 ? t / n : 0.0;
}

/// A window shorter than this many (measured) correlation strains carries no error bar: its correlation
/// strain and so its error are too uncertain, and biased low, to be quoted. On 10 seeds of the tiny
/// scene (bench/steady_coverage.sh) the errors of windows above it match the seeds' scatter at stage
/// strains 1.5 and 3 (tests/homogenize/steady_value_test.cpp checks it on the recorded series).
inline constexpr double kMinCorrelationLengths = 15.0;

/// On a window of L correlation strains the error is widened by sqrt(1 + kShortWindowWidening / L):
/// the correlation strain measured on a short window is biased low, and a window tends to be accepted
/// when it happens to be low, so the plain estimate falls short of the true scatter there (on AR(1)
/// series of 15-40 correlation strains by 15-45 %; tests/homogenize/steady_value_test.cpp). With it the
/// seed-to-seed scatter of real runs matches the quoted error (bench/steady_coverage.sh).
inline constexpr double kShortWindowWidening = 10.0;

/// Mean, standard deviation and correlation of one series over [begin, end) at spacing dgamma.
struct SeriesStatistics {
  double mean = 0.0;
  double spread = 0.0;              ///< sample standard deviation
  double tau_int = 0.5;             ///< integrated autocorrelation time, samples (0.5: uncorrelated)
  bool tau_converged = false;       ///< Sokal's window M >= 5 tau was reached within half the series
  double correlation_strain = 0.0;  ///< 2 tau_int dgamma: strain per independent sample
  double spectral_error = 0.0;      ///< spread sqrt(2 tau / n) / sqrt(1 - 2 tau / n)
  double batch_error = 0.0;         ///< SE of the means of batches of 2 correlation strains
  int batches = 0;
  double standard_error = 0.0;      ///< max(batch_error, spectral_error), widened on short windows
};
SeriesStatistics MeasureSeries(const std::vector<double>& x, std::size_t begin, std::size_t end, double dgamma);

struct SteadyValue {
  bool steady = false;
  std::size_t start_index = 0, end_index = 0;  ///< window [start, end) of the samples
  double start_strain = 0.0, end_strain = 0.0;
  double mean = 0.0;               ///< over the window (steady) or over the stated window (not steady)
  double standard_error = 0.0;     ///< 1 sigma of the mean; NaN when not steady
  double spread = 0.0;             ///< standard deviation of the samples over the window
  double correlation_strain = 0.0; ///< of the window (2 tau_int dgamma)
  double correlation_lengths = 0.0;  ///< window span / correlation strain
  double spectral_error = 0.0, batch_error = 0.0;
  int batches = 0;
  double trend = 0.0, trend_limit = 0.0;  ///< |slope| span of the worst series, and 2 sqrt(12) SE of it
  /// strain from the stage's start to the end of its transient: the window start if steady, else the
  /// MSER-5 truncation (the whole stage when the trend persisted on every long window)
  double transient_strain = 0.0;
  /// strain the stage would need for a steady value (its transient plus kMinCorrelationLengths
  /// correlation strains); NaN if steady or if the correlation could not be measured
  double needed_strain = 0.0;
  bool needed_is_lower_bound = false;  ///< the transient had not ended: at least needed_strain
  std::string reason;              ///< why not steady, empty if steady
  /// One line: "0.6203 +- 0.0123 (1 sigma; window 0.25-0.5, 14 correlation strains of 0.018)" or
  /// "not steady (...): mean 0.61, spread 0.04 over strain 0.25-0.5; needs a stage of strain 1.2".
  std::string Text() const;
};

/// The steady value of x (mu) over a stage sampled at `strain` (equal spacing; resample first), with
/// `also` (e.g. the layer height) required to be steady over the same window. The window start is the
/// MSER-5 truncation of each series (the latest), moved on by a twentieth of the stage while the trend
/// test fails and the window still spans kMinCorrelationLengths correlation strains.
SteadyValue EstimateSteadyValue(const std::vector<double>& strain, const std::vector<double>& x,
                                const std::vector<std::vector<double>>& also = {});

/// The steady value of a stage from its raw output rows: mu and the layer height resampled onto the
/// strain spacing dgamma (the scene's output.timeseries_strain), then EstimateSteadyValue. The run
/// summary, gouge homogenize and gouge check all measure a stage through this.
SteadyValue StageSteadyValue(const std::vector<double>& strain, const std::vector<double>& mu,
                             const std::vector<double>& height, double dgamma);

/// The run's watchdog on a steady value: a window that holds a row the watchdog flagged (energy drift,
/// spin jitter, a non-finite state; docs/theory/time-integration.md) is not steady, whatever its
/// statistics. Such a series shows the integration scheme's jitter rather than the layer, and seeds of it
/// scatter several times the error one run would quote (bench/steady_coverage.sh, the jittering point).
/// flagged_strains: the strains of the flagged rows, on v's strain axis. A value that is not steady
/// already is returned as it is.
SteadyValue RefuseFlaggedWindow(SteadyValue v, const std::vector<double>& flagged_strains);

/// Strain a stage needs so that its steady window (correlation strain ell) quotes mu to +- precision
/// (1 sigma) given the spread of the series: the window holds (spread / precision)^2 independent
/// samples of ell each, and no fewer than kMinCorrelationLengths.
double WindowStrainForPrecision(double spread, double correlation_strain, double precision);

/// Linear interpolation of x(strain) onto the spacing dgamma from strain.front() (the grid the
/// steady value is measured on).
std::vector<double> ResampleSeries(const std::vector<double>& strain, const std::vector<double>& x, double dgamma,
                                   std::vector<double>* new_strain = nullptr);

/// MSER-5 (White 1997): batch means of 5 samples b_1..b_m; the truncation d (in batches, d <= m/2)
/// minimises sum_{j>d} (b_j - mean)^2 / (m - d)^2. Returns the first retained sample index (5 d).
std::size_t MserStart(const std::vector<double>& x, int batch = 5);

}  // namespace gouge
