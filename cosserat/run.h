// Load stepping of the layer (docs/theory/cosserat.md#discretisation-and-solution): displacement control in pseudo-time, step halving on
// non-convergence down to a minimum, growth after easy steps, state committed only after convergence,
// profiles and band thickness at requested strains.
#pragma once

#include <string>
#include <vector>

#include "cosserat/band.h"
#include "cosserat/layer_1d.h"

namespace gouge::cosserat {

/// One velocity stage of the bottom plate: drive to a target strain U/H0 at plate speed `velocity`.
struct Stage {
  double strain = 0;    ///< target cumulative strain U/H0 (may be below the current one: reversal), -
  double velocity = 0;  ///< plate speed |V|, m/s (pseudo-time; the plastic rate of the mu(I) law when it is on)
};

/// Step control.
struct StepControl {
  double dgamma = 1e-4;      ///< initial strain step, -
  double dgamma_min = 1e-8;  ///< smallest step before giving up, -
  double dgamma_max = 1e-4;  ///< largest step after growth, -
  int easy_iterations = 4;   ///< a step with at most this many Newton iterations is easy
  int easy_steps = 3;        ///< grow by 1.5 after this many easy steps in a row
  double growth = 1.5;       ///< growth factor
  long max_steps = 10000000; ///< hard cap on committed steps
};

/// One committed step as written to response.csv.
struct StepRecord {
  long step = 0;              ///< committed step number (1-based)
  double strain = 0;          ///< gamma = U / H0, -
  double U = 0;               ///< bottom displacement, m
  double time = 0;            ///< pseudo-time sum(dU / V), s
  double tau = 0;             ///< -sigma_xy at the top plate, Pa
  double sigma_n = 0;         ///< -sigma_yy at the top plate, Pa
  double stress_ratio = 0;    ///< tau / sigma_n, -
  double height = 0;          ///< layer height, m
  double dgamma = 0;          ///< strain step, -
  int iterations = 0;         ///< Newton iterations of this step
  int cuts = 0;               ///< step cuts before this step converged
  int plastic_points = 0;     ///< yielding integration points
  double max_gp_eq = 0;       ///< largest gamma^p_eq, -
  double work_external = 0;   ///< J/m^2
  double energy_elastic = 0;  ///< J/m^2
  double dissipation = 0;     ///< J/m^2
  double dissipation_rolling = 0;  ///< J/m^2
  double energy_balance = 0;  ///< work - elastic - midpoint dissipation, J/m^2
};

/// Profiles at one requested strain.
struct ProfileRecord {
  int index = 0;          ///< 0, 1, ... in the order reached
  long step = 0;          ///< step at which it was taken
  double strain = 0;      ///< -
  Profile profile;        ///< complete on rank 0
  BandFit band;           ///< band thickness of the plastic rate profile (rank 0)
};

/// Receives progress; all callbacks run on every rank (profiles are complete on rank 0 only).
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// A step was committed.
  virtual void OnStep(const StepRecord& /*record*/) {}
  /// A step failed and was cut.
  virtual void OnCut(long /*step*/, double /*strain*/, double /*dgamma*/, const SolveInfo& /*info*/) {}
  /// Profiles were taken.
  virtual void OnProfile(const ProfileRecord& /*record*/) {}
};

/// Totals of a run.
struct RunSummary {
  std::vector<StepRecord> steps;  ///< every committed step
  long total_iterations = 0;      ///< Newton iterations over all committed steps
  long cuts = 0;                  ///< step cuts
  double peak_ratio = 0;          ///< max tau / sigma_n
  double peak_strain = 0;         ///< strain at the peak
};

/// Drives `layer` through `stages`, calling `observer` (may be null). Throws SolverError when the step
/// size falls below dgamma_min, when a non-finite value appears, or when the material reaches the apex.
/// In the first case and at the step limit, profile requests not yet reached are first answered by one
/// profile of the last converged state (observer->OnProfile, at that strain).
RunSummary RunLayer(Layer1D& layer, const std::vector<Stage>& stages, const StepControl& control,
                    const std::vector<double>& profile_strains, RunObserver* observer);

}  // namespace gouge::cosserat
