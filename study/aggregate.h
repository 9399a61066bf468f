// Aggregation of a study: per run and shear stage the numbers homogenize and the time series give,
// and per parameter set (point of a set's product) the ensemble over seeds. Written as
// DIR/results.csv (one row per record; kind = run | ensemble) and DIR/results.h5 (/runs, /ensemble:
// one dataset per column).
//
// Per run and stage (StageRecord):
//   mu_ss, mu_ss_se        homogenize_checks.json (the steady value, common/steady_value.h: 1 sigma of
//                                             the mean with the correlation; not steady: the mean over
//                                             the stage's second half and no error, steady = 0)
//   omega_z_mean, omega_z_abs_mean, omega_abs_mean, omega_rms
//                          timeseries.csv rows of the stage inside the window of mu_ss (homogenize's
//                          steady window, or the second half when the stage was not steady), means of
//                          the per-row values, rad/s
//   height                 same rows, mean layer height, m
//   t_b, t_b_over_d50      params_stage_K.json (band thickness, erf fit)
//   f_sliding, f_rolling_plastic, f_rolling_viscous, f_normal_viscous, f_tangential_viscous
//                          homogenize_checks.json, dissipation fractions over the steady window
// Per ensemble (EnsembleRecord), each quantity q over the N seeds of the point: q = the mean of the
// per-seed values, q_se = s / sqrt(N) with s the sample standard deviation (divisor N - 1), the
// standard error of the ensemble mean from the scatter between seeds. With N = 1, mu_ss_se is the
// run's own (batch-means) SE and the other errors are NaN. NaN per-run values are left out of both.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "study/study_file.h"

namespace gouge::study {

/// The per-stage quantities, in column order.
const std::vector<std::string>& QuantityNames();

struct StageRecord {
  std::size_t run = 0;         ///< index into StudyPlan::runs
  int stage = 0;
  double velocity = 0.0;       ///< m/s
  double normal_stress = 0.0;  ///< Pa
  bool steady = false;         ///< homogenize found a steady window
  std::map<std::string, double> q;  ///< QuantityNames() -> value (NaN if not available)
  double mu_ss_se = 0.0;
};

struct EnsembleValue {
  double mean = 0.0;
  double se = 0.0;
  int n = 0;
};

/// Mean over seeds and its standard error as above; single_se is used when only one value is finite.
EnsembleValue Ensemble(const std::vector<double>& values, double single_se);

struct EnsembleRecord {
  std::size_t set = 0;
  std::vector<std::size_t> point;
  int stage = 0;
  double velocity = 0.0, normal_stress = 0.0;
  std::vector<std::size_t> runs;  ///< indices into StudyPlan::runs
  int steady_seeds = 0;           ///< members whose stage homogenize found steady
  std::map<std::string, EnsembleValue> q;
};

/// Reads one finished run folder: a record per shear stage. Throws InputError naming the file if a
/// homogenize output is missing or malformed.
std::vector<StageRecord> ReadRunRecords(const std::string& run_dir, std::size_t run_index);

/// Groups the stage records by (set, point, stage).
std::vector<EnsembleRecord> MakeEnsembles(const StudyPlan& plan, const std::vector<StageRecord>& records);

/// Writes results.csv and results.h5 into out_dir (atomically: temporary names, then rename).
void WriteResults(const Study& study, const StudyPlan& plan, const std::vector<StageRecord>& records,
                  const std::vector<EnsembleRecord>& ensembles, const std::string& out_dir);

/// The one-screen table of ensemble means (mu_ss +- SE, omega_z_abs_mean, t_b/d50 per point and stage);
/// an ensemble with a member that reached no steady state shows its mean marked "not steady k/n", no error.
std::string SummaryTable(const Study& study, const std::vector<EnsembleRecord>& ensembles);

}  // namespace gouge::study
