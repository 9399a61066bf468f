// Tangential parts. Mindlin: a tangential spring with history, k_t = 8 G* sqrt(R* delta), Coulomb
// cap |f_t| <= mu_p |f_n|. As in LIGGGHTS' `tangential history`, the history is the accumulated
// tangential displacement xi and the spring force is -k_t xi with the current k_t; at the cap xi is
// rescaled so that k_t |xi| = mu_p |f_n| and the dashpot (if any) is off. Unlike LIGGGHTS, xi is
// rotated (not only projected) into the current tangent plane, keeping its length.
#pragma once

#include <Eigen/Core>

#include "dem/contact/geometry.h"

namespace gouge::dem {

struct NoTangential {
  static constexpr bool kActive = false;
  static constexpr int kHistorySize = 0;
};

struct MindlinTangential {
  static constexpr bool kActive = true;
  static constexpr int kHistorySize = 3;  ///< xi, m

  double g_star = 0.0;  ///< effective shear modulus, Pa
  double mu = 0.0;      ///< particle friction coefficient mu_p

  /// Stiffness 8 G* sqrt(R* delta), N/m.
  double Stiffness(double sqrt_rd) const { return 8.0 * g_star * sqrt_rd; }
};

}  // namespace gouge::dem
