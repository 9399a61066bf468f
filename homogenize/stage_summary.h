// Per-stage analysis that `gouge homogenize RUN_DIR [--stage K]` runs: steady state, mu with its
// error, band thickness, band-averaged stress measures, dissipation fractions and balance checks,
// the exported parameters (docs/theory/homogenization.md, "Parameter export"), and the one-screen summary.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "dem/snapshot.h"
#include "homogenize/affine_moduli.h"
#include "homogenize/band_thickness.h"
#include "homogenize/balance_checks.h"
#include "homogenize/cosserat_fields.h"
#include "homogenize/dissipation.h"
#include "homogenize/parameter_export.h"
#include "homogenize/profiles.h"
#include "homogenize/steady_state.h"

namespace gouge::homogenize {

/// tau, sigma_n and mu from the plate forces of one snapshot (docs/theory/homogenization.md#steady-state-and-uncertainty): tau = (|F_top_x| +
/// |F_bot_x|) / (2A), sigma_n = (|F_top_y| + |F_bot_y|) / (2A).
struct PlateStress {
  double tau = 0.0, sigma_n = 0.0, mu = 0.0;
};
PlateStress PlateFriction(const dem::Snapshot& s);

/// Peak of a noisy series from batch means of 5 samples: value, its strain, SE of the batch mean.
struct Peak {
  double value = 0.0, strain = 0.0, standard_error = 0.0;
  int index = 0;  ///< first sample of the peak batch
};
Peak FindPeak(const std::vector<double>& strain, const std::vector<double>& x);

/// Dilatancy beta = dH/dU = (dH/dgamma) / H0 (docs/theory/homogenization.md#parameter-export) from batch means, its peak and the strain
/// scale of beta = beta_peak exp(-(gamma - gamma_peak)/gamma_beta) (log-linear fit where beta > 0).
struct DilatancyFit {
  double beta_peak = 0.0, gamma_peak = 0.0, gamma_beta = 0.0, se_gamma_beta = 0.0;
  bool decay_found = false;
};
DilatancyFit FitDilatancy(const std::vector<double>& strain, const std::vector<double>& height, double h0);

/// Softening scale gamma_s of mu = mu_ss + (mu_peak - mu_ss) exp(-(gamma_b^p - gamma_b^p_peak)/gamma_s)
/// with gamma_b^p = (U - U_peak)/t_b = (gamma - gamma_peak) H0 / t_b (log-linear fit, docs/theory/homogenization.md#parameter-export).
struct SofteningFit {
  double gamma_s = 0.0, standard_error = 0.0;
  bool found = false;
  /// found, but from one point: the excess over mu_ss fell below 5 % of the peak's within fewer than
  /// three batch means after the peak (faster than the output spacing resolves), or did not decay
  /// among them; gamma_s = x_5 / ln 20, x_5 the band-local strain at which it fell, standard_error NaN
  bool one_point = false;
  double x_5 = 0.0;
};
SofteningFit FitSoftening(const std::vector<double>& strain, const std::vector<double>& mu, double mu_ss,
                          const Peak& peak, double h0, double t_b);

/// Band averages of the stress measures (docs/theory/homogenization.md#parameter-export,
/// docs/theory/cosserat.md#plasticity) over |y - y_c| < t_b/2 of one profile.
struct BandStress {
  double p = 0.0;           ///< <-tr sigma / 3>, Pa
  double tau_s = 0.0;       ///< <sqrt(h1 s:s + h2 s:s^T)>, Pa
  double tau_m = 0.0;       ///< <sqrt(h3 mu:mu + h4 mu:mu^T) / R>, Pa
  double tau_inv = 0.0;     ///< <sqrt(tau_s^2 + tau_m^2)>, Pa
  double abs_mu_zy = 0.0;   ///< <|mu_zy|>, N/m
  double shear_rate = 0.0;  ///< <gamma_dot>, 1/s
  int points = 0;
};
BandStress BandAverages(const Profile& p, double y_c, double t_b, double r_internal, const std::array<double, 4>& h);

/// Internal length from the plastic flow rule (docs/theory/cosserat.md#internal-length-from-the-grains): in steady
/// flow the couple stress, the curvature rate and the shear rate of a profile satisfy
/// kappa_dot_zy = (h3 mu_zy + h4 mu_yz) gamma_dot / (2 (h1 + h2) tau_xy R^2); R^2 is the least-squares slope
/// over the points of [lo, hi] that flow (gamma_dot above a tenth of its largest value). NaN if none.
double InternalLengthFromFlow(const Profile& p, double lo, double hi, const std::array<double, 4>& h);

/// K0 = sigma_xx/sigma_yy and sigma_zz/sigma_yy averaged over the bulk (y_b + max(3w, c), y_t - max(3w, c)).
std::pair<double, double> K0FromProfile(const Profile& p);

/// What one stage provides (the lead fills it from the run folder).
struct StageInput {
  std::string run;                  ///< run folder
  int stage = 0;
  int seed = 0;
  // Plate-based time series at fixed strain spacing (timeseries.csv, docs/theory/homogenization.md#steady-state-and-uncertainty).
  std::vector<double> strain, mu, height;
  std::vector<double> flagged_strains;  ///< strains of the rows the run's watchdog flagged (not resampled)
  // Profiles of the stage's snapshots on one grid, with their strains, and the snapshots' particle
  // velocities per strain window for the band fit (one BandFit per window, FitErfBand).
  std::vector<Profile> profiles;
  std::vector<double> profile_strain;
  std::vector<BandFit> band_fits;
  std::optional<DissipationLedger> steady_ledger;  ///< ledger over the steady window
  std::vector<BalanceReport> snapshot_checks;      ///< C1-C4 per snapshot (CheckBalances)
  double d50 = 0.0, r_mean = 0.0, solid_density = 0.0;  ///< m, m, kg/m^3
  double pressure = 0.0;            ///< target normal stress P, Pa
  double plate_velocity = 0.0;      ///< V, m/s
  double h0 = 0.0;                  ///< layer height at the start of shear, m
  double stage_strain = 0.0;        ///< shear strain U/H0 the stage applies (0: unknown)
  double internal_length = 0.0;     ///< R, m (<= 0: d50/2)
  double rolling_friction = 0.0;    ///< DEM mu_r (exported alongside zeta_r)
  /// DEM eta_r of the scene and the damping ratio its rolling-dashpot scheme applies at its step
  /// (eta_r C_eff / C_r, docs/theory/time-integration.md); 0 without the rolling dashpot
  double rolling_damping = 0.0, rolling_damping_effective = 0.0;
  std::optional<AffineModuli> affine;
  std::optional<double> g_measured, k_measured;  ///< from the confinement / elastic stage
  std::array<double, 4> h = {2.0 / 3.0, -1.0 / 6.0, 2.0 / 3.0, -1.0 / 6.0};
  double energy_tolerance = 0.01;
};

/// Everything the summary reports for a stage.
struct StageSummary {
  SteadyStateResult steady;
  BlockAverageResult mu;
  Peak mu_peak;
  BandAverage band;
  std::optional<DissipationFractions> fractions;
  std::optional<EnergyBalance> energy;
  std::optional<SteadyProfileCheck> profile_check;
  double c1_shear_mismatch = 0.0, c1_normal_mismatch = 0.0;  ///< steady-window averages
  double c1_shear_error = 0.0;      ///< SE of the C1 shear mismatch over snapshots
  double worst_c2 = 0.0, worst_c3 = 0.0, worst_c4 = 0.0;     ///< per-snapshot identities
  ParameterSet params;
  std::vector<std::string> failures;  ///< checks that failed, loud in the summary
  /// The one-screen text.
  std::string Text() const;
  /// No check failed (apps/ exits non-zero otherwise: the checks fail loudly).
  bool ok() const { return failures.empty(); }
};

/// Runs the analysis of one stage; fills params with provenance (run, stage, strain window, seed).
StageSummary SummarizeStage(const StageInput& in);

/// Ensemble of stage summaries of the same parameters over seeds: every parameter present in all
/// is combined by CombineSeeds (mean, s_between / sqrt(N), chi^2 in the method line).
ParameterSet CombineSeedParameters(const std::vector<StageSummary>& runs);

}  // namespace gouge::homogenize
