// Affine (Voigt) estimates of the Cosserat moduli from contact data (docs/theory/homogenization.md#parameter-export): G_voigt,
// Gc_voigt and the rolling bending modulus, with per-contact Hertz-Mindlin tangent stiffnesses
// computed here from the material constants and the overlap implied by |L| and the radii (the
// snapshot carries no stiffnesses).
#pragma once

#include "dem/snapshot.h"

namespace gouge::homogenize {

/// Rolling stiffness law: Ai et al. (2011) k_r = 2.25 k_n mu_r^2 R*^2, or Iwashita & Oda (1998)
/// k_r = k_t R*^2. Must match the DEM scene's rolling model.
enum class RollingStiffness { kAi2011, kTangential };

/// Grain material (identical grains; plates of the same material).
struct HertzMindlinMaterial {
  double young = 0.0;            ///< Young's modulus Y, Pa
  double poisson = 0.0;          ///< Poisson's ratio nu
  double rolling_friction = 0.0; ///< mu_r
  RollingStiffness rolling = RollingStiffness::kAi2011;
};

/// Tangent stiffnesses of one contact.
struct ContactStiffness {
  double overlap = 0.0;         ///< delta = r_p + r_q - |L| (particle) or r_p - |L| (plate), m
  double r_eff = 0.0;           ///< R* = r_p r_q / (r_p + r_q), or r_p for a plate, m
  double contact_radius = 0.0;  ///< a = sqrt(R* delta), m
  double k_n = 0.0;             ///< 2 E* a, E* = Y / (2 (1 - nu^2)), N/m
  double k_t = 0.0;             ///< 8 G* a, G* = Y / (4 (2 - nu)(1 + nu)), N/m
  double k_r = 0.0;             ///< rolling stiffness, N m/rad
};

/// Hertz-Mindlin tangent stiffnesses; r_q <= 0 denotes a plate partner. Zero when not overlapping.
ContactStiffness HertzMindlinStiffness(const HertzMindlinMaterial& m, double r_p, double r_q, double distance);

/// Affine contact moduli of the particle-particle contacts of a snapshot:
/// C_ijkl = (1/V) sum |L|^2 [(k_n - k_t) n_i n_j n_k n_l + k_t delta_ik n_j n_l],
/// G_V = (C_xyxy + C_xyyx)/2, Gc_V = (C_xyxy - C_xyyx)/2, and the rolling sum
/// (1/V) sum k_r |L|^2 n_y^2 (1 - n_z^2) that, times G/G_V, is M_roll.
struct AffineModuli {
  double volume = 0.0;       ///< V, m^3
  int contacts = 0;          ///< particle-particle contacts with overlap
  double g_voigt = 0.0;      ///< Pa
  double gc_voigt = 0.0;     ///< Pa
  double rolling_sum = 0.0;  ///< N (= M_roll for G = G_V)
  /// Gc = G Gc_V / G_V (docs/theory/homogenization.md#parameter-export), from a measured G.
  double Gc(double g_measured) const { return g_voigt > 0.0 ? g_measured * gc_voigt / g_voigt : 0.5 * g_measured; }
  /// M_roll = (G / G_V) rolling_sum.
  double MRoll(double g_measured) const { return g_voigt > 0.0 ? g_measured / g_voigt * rolling_sum : 0.0; }
};

/// volume <= 0 selects A (y_t - y_b) with the plate contact heights of the snapshot.
AffineModuli AffineEstimate(const dem::Snapshot& s, const HertzMindlinMaterial& m, double volume = 0.0);

}  // namespace gouge::homogenize
