// Wall-time estimate for a scene before running it (`gouge check`).
#pragma once

#include "dem/scene.h"

namespace gouge::dem {

/// Times `steps` steps of the scene's contact kernel on a cubic lattice of scene.count grains at
/// contact (6 contacts per grain, as a dense sheared layer has 5-6), and returns seconds per step.
double MeasureSecondsPerStep(const Scene& scene, int steps);

}  // namespace gouge::dem
