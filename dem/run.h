// Running a scene: insertion, the stages in order (compress with the servo, shear with the bottom
// plate), the run folder (scene.toml, timeseries.csv, restart/), progress lines and the summary.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/steady_value.h"
#include "dem/engine.h"
#include "dem/scene.h"

namespace gouge::dem {

struct RunOptions {
  std::string out_dir;            ///< run folder
  bool force = false;             ///< overwrite an existing run folder
  bool progress = true;           ///< print progress lines
  std::int64_t max_steps = 0;     ///< stop after this many steps in total (0: run all stages)
  int last_stage = -1;            ///< stop after this stage (-1: run all stages)
  std::int64_t max_shear_stage_steps = 0;  ///< cut every shear stage after this many steps (0: no cut)
  std::string command_line;       ///< stored in run.h5
  bool resume = false;            ///< continue the run in out_dir from its newest restart file
  bool handle_signals = true;     ///< SIGINT/SIGTERM: flush, write restart/latest.restart, return
};

struct StageSummary {
  int index = 0;
  StageSpec spec;
  std::int64_t steps = 0;
  double sim_time = 0.0;         ///< s
  double wall_seconds = 0.0;
  double strain_reached = 0.0;   ///< shear stages
  bool completed = false;        ///< reached its strain, or settled (compress)
  // means and standard deviations over the second half of the stage's output rows
  double mu_mean = 0.0, mu_std = 0.0;
  /// shear stages: mu's steady value (common/steady_value.h), the one gouge homogenize quotes
  SteadyValue mu_steady;
  bool has_mu_steady = false;
  double normal_stress_mean = 0.0, normal_stress_std = 0.0;  ///< Pa
  double height_mean = 0.0;      ///< m
  double omega_rms_mean = 0.0;   ///< rad/s
  double coordination_mean = 0.0;
  double final_rms_velocity = 0.0;  ///< compress: rms grain speed at the last check, m/s
  int rows = 0;
};

struct RunSummary {
  std::vector<StageSummary> stages;
  std::int64_t steps = 0;
  double wall_seconds = 0.0;
  double particle_steps_per_second = 0.0;
  std::int64_t neighbor_builds = 0;
  int grains = 0;
  std::string kernel;
  /// Set when the run stopped before its last stage ended (--max-steps or a signal): the state is in
  /// stop_restart and `gouge run --resume` continues it.
  bool stopped = false;
  int stop_signal = 0;            ///< SIGINT or SIGTERM if a signal stopped the run, else 0
  std::string stop_restart;       ///< restart file written at the stop
  std::int64_t resumed_from_step = -1;  ///< step of the restart this run continued from (-1: fresh run)
  double hdf5_seconds = 0.0;      ///< wall time spent writing run.h5 and its snapshots (this process)
  double vtk_seconds = 0.0;       ///< wall time spent writing vtk/ (this process)
  // watchdog (scene [guards]; docs/theory/time-integration.md, "The watchdog")
  int guard_rows = 0;             ///< time-series rows of this process with a watchdog flag
  int guard_bits = 0;             ///< OR of every flag seen (kGuardEnergyDrift | kGuardSpin)
  double max_spin_ratio = 0.0;    ///< largest spin_ratio of this process's rows
  double max_abs_drift = 0.0;     ///< largest |energy_residual_rel| of this process's rows
  // time.translation = "stable" (docs/theory/time-integration.md, "The stable translation"): the mass the velocity update adds, over this
  // process's output rows (0 when the scene uses the explicit translation)
  double mass_ratio_max = 0.0;        ///< largest m_eff / m of a grain
  double mass_ratio_mean_max = 0.0;   ///< largest mass-weighted mean m_eff / m of a row
  double mass_ratio_mean_end = 0.0;   ///< mass-weighted mean m_eff / m at the last row
  double mass_scaling_work = 0.0;     ///< EngineState::mass_scaling_work at the last row, J
  double plate_work_end = 0.0;        ///< cumulative plate work at the last row, J (scale for the above)
  /// set when guards.stop_on_guard stopped the run: what went wrong and what to change (the state is
  /// in stop_restart, as for any stop)
  std::string guard_stop;
  /// the rolling dashpot over this process's output rows: C_eff / C_r (the sum of the coefficients the
  /// scheme applied over the sum of the scene's C_r; 1 for the explicit and implicit schemes) and the
  /// number of dashpot contacts it is taken over (0 without the dashpot)
  double dashpot_fraction = 0.0;
  std::int64_t dashpot_contacts = 0;
  /// time.rolling_dashpot = "implicit": the kernel's spin solves (this process)
  DashpotSolveStats dashpot_solves;
};

/// Runs every stage of the scene into options.out_dir (or, with options.resume, continues the run in
/// it from its newest restart file; the scene must then be that folder's scene.toml, see
/// ReadResumeScene in resume.h). Throws InputError for input problems (before anything is written)
/// and std::runtime_error if the state turns non-finite (restart/failed.restart then holds the last
/// finite output state). The watchdog flags rows (column `watchdog`) and the log; with
/// guards.stop_on_guard it stops the run like --max-steps, with RunSummary::guard_stop set.
RunSummary RunScene(const Scene& scene, const RunOptions& options);

/// The one-screen summary of a run.
std::string FormatSummary(const Scene& scene, const RunSummary& summary);

/// The derived numbers of a scene (time-step bounds, kappa, inertial numbers, steps per stage).
std::string DescribeScene(const Scene& scene);

/// Steps a shear stage takes at layer height h (m).
double ShearStageSteps(const Scene& scene, const StageSpec& stage, double height);

}  // namespace gouge::dem
