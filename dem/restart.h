// Restart files: the complete engine state plus the run's progress, written atomically (temporary
// name, then rename), so that a run can continue bit for bit.
#pragma once

#include <cstdint>
#include <string>

#include "dem/engine.h"

namespace gouge::dem {

/// Where the run driver stands (what is not part of the engine state).
struct RunProgress {
  int stage = 0;                    ///< index of the stage being run
  std::int64_t stage_start_step = 0;
  double strain = 0.0;              ///< cumulative shear strain
  double stage_strain = 0.0;        ///< shear strain within the current stage
  double next_output = 0.0;         ///< next output mark (strain in shear stages, step in compress stages)
  std::uint64_t scene_hash = 0;     ///< hash of the resolved scene the state belongs to
};

/// A 64-bit FNV-1a hash of a text (the resolved scene).
std::uint64_t HashText(const std::string& text);

void WriteRestart(const std::string& path, const EngineState& state, const RunProgress& progress);
/// Reads a restart file; throws SceneError if it is not one, is truncated, or belongs to another scene.
void ReadRestart(const std::string& path, std::uint64_t expected_scene_hash, EngineState& state,
                 RunProgress& progress);

}  // namespace gouge::dem
