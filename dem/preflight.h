// What a run does before its first step, as one function that `gouge check` calls too, so that every
// scene check accepts can run: the grains form a layer, they are inserted, the engine builds its
// neighbour grid and evaluates the first forces, and those are finite.
#pragma once

#include <cstddef>

#include "dem/engine.h"
#include "dem/scene.h"
#include "dem/scene_checks.h"  // CheckRunnable

namespace gouge::dem {

/// Throws InputError if the forces or torques of an initialised engine are not all finite.
void CheckInitialForces(const Engine& engine);

struct PreflightResult {
  int grains = 0;
  std::size_t pairs = 0;         ///< pairs in the neighbour list after the first build
  double grid_cells = 0.0;       ///< cells of the neighbour grid
  double memory_bytes = 0.0;     ///< engine state: grains, list and its history, grid
};

/// CheckRunnable, insertion, Engine (grid and first force pass) and CheckInitialForces, as a run
/// starts; nothing is written.
PreflightResult PreflightScene(const Scene& scene);

}  // namespace gouge::dem
