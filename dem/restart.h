// Restart files: the complete engine state plus the run's progress, written atomically (temporary
// name, then rename), so that a run can continue bit for bit. The file is in sections, each with a
// checksum, and carries the run's identity (scene hash, run id, step): a damaged file or one from
// another run folder is refused before any of its numbers is used.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/engine.h"
#include "dem/run_identity.h"  // HashText

namespace gouge::dem {

/// What the run driver keeps of a finished stage (the means in the summary are recomputed from
/// timeseries.csv on resume).
struct FinishedStage {
  std::int64_t steps = 0;
  double strain_reached = 0.0;
  double wall_seconds = 0.0;
  double final_rms_velocity = 0.0;  ///< compress stages: rms grain speed at the last check, m/s
  std::uint8_t completed = 0;
};

/// Where the run driver stands (what is not part of the engine state): enough to continue a stage
/// from any step exactly as if the run had not stopped.
struct RunProgress {
  static constexpr int kSettleRows = 5;  ///< rows a compress stage must stay settled for
  int stage = 0;                    ///< index of the stage being run (or about to start)
  bool stage_started = false;       ///< false: `stage` starts afresh (restart written at a stage end)
  std::int64_t stage_start_step = 0;
  double strain = 0.0;              ///< cumulative shear strain
  double stage_strain = 0.0;        ///< shear strain within the current stage
  double next_output = 0.0;         ///< next output mark (strain in shear stages, step in compress stages)
  double next_snapshot = 0.0;       ///< next HDF5 snapshot mark (stage strain)
  double next_vtk = 0.0;            ///< next VTK mark (stage strain)
  double top_sum[3] = {0, 0, 0};    ///< plate forces summed since the last output row, N
  double bottom_sum[3] = {0, 0, 0};
  std::int64_t sum_steps = 0;
  int settle_count = 0;             ///< compress: output rows so far (the last kSettleRows are kept)
  double settle_errors[kSettleRows] = {};
  double settle_heights[kSettleRows] = {};
  double final_rms_velocity = 0.0;  ///< compress: rms grain speed at the last output row, m/s
  double wall_seconds = 0.0;        ///< wall time of the run before this point, s
  double stage_wall_seconds = 0.0;  ///< same, of the current stage
  std::uint64_t scene_hash = 0;     ///< hash of the resolved scene the state belongs to
  std::uint64_t run_id = 0;         ///< the run folder's identity (its run.id), drawn when the run starts
  std::vector<FinishedStage> finished;  ///< one per stage already finished
};

/// Writes state and progress to path atomically (path.tmp, then rename).
void WriteRestart(const std::string& path, const EngineState& state, const RunProgress& progress);
/// Reads a restart file; throws InputError if it is not one, is truncated or damaged (a section that
/// does not match its checksum, sizes or indices that do not fit together), or belongs to another scene.
void ReadRestart(const std::string& path, std::uint64_t expected_scene_hash, EngineState& state,
                 RunProgress& progress);
/// Reads only the step and progress of a restart file (to choose which one to resume from).
void ReadRestartHeader(const std::string& path, std::int64_t& step, RunProgress& progress);

}  // namespace gouge::dem
