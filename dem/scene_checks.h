// The checks of a parsed scene that need its derived numbers rather than one key at a time: that the
// numbers a run computes from the material and the grains (masses, the time-step bounds, the contact
// stiffnesses) are finite and positive in floating point, that the neighbour-list grid the run will
// build fits in memory, and that the grains make a layer between the plates. ParseSceneText calls them
// last, so `gouge check`, `gouge run` and `gouge study` refuse the same scenes before anything runs.
#pragma once

#include <cstdint>

#include "dem/scene.h"

namespace gouge::dem {

/// The largest neighbour-list grid a run may build: cells per grain and a floor for small layers.
/// A cell costs about 24 bytes (its start index and the rebuild test's two displacements).
inline constexpr double kMaxCellsPerGrain = 64.0;
inline constexpr double kMaxCellsFloor = 1.0e6;

/// Cells of the grid NeighborList::Build makes for the scene's grains (cells of 2 r + skin, with r the
/// largest radius that has grains, over the box and its height ly), as a double so that no box
/// overflows it.
double NeighborGridCells(const Scene& scene);

/// Throws InputError naming the key to change when a derived number is not finite and positive, the
/// grid exceeds kMaxCellsPerGrain * count + kMaxCellsFloor cells, or the grains cannot make a layer.
void CheckDerivedNumbers(const Scene& scene);

/// Throws InputError (particles.count) unless the grains fill the gap to a layer at least one largest
/// grain diameter above the teeth (solid fraction kPackedSolidFraction: the volume of the grains over
/// 0.6 lx lz); fewer grains leave the plates' teeth touching through a layer of negative height.
void CheckRunnable(const Scene& scene);

}  // namespace gouge::dem
