// Effective (pair) material constants of the Hertz-Mindlin contact, one material for grains and plates
// (the LIGGGHTS shear cell gives the meshes the grains' material type).
#pragma once

namespace gouge::dem {

/// Y* = Y / (2 (1 - nu^2)) for two bodies of the same material, Pa.
inline double EffectiveYoungs(double youngs, double nu) { return youngs / (2.0 * (1.0 - nu * nu)); }

/// G* = Y / (4 (2 - nu)(1 + nu)) for two bodies of the same material, Pa.
inline double EffectiveShear(double youngs, double nu) { return youngs / (4.0 * (2.0 - nu) * (1.0 + nu)); }

}  // namespace gouge::dem
