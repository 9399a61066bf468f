// Periodic lattices of equal grains in which a step limit is exact (tests/dem/test_spin_mode.cpp,
// tests/dem/test_stable_translation.cpp): a chain along x (Z = 2) and a square layer (Z = 4), every
// contact at the overlap kOverlap. The same-sense spin is an exact mode of the tangential spring (the
// tangential forces on each grain cancel, the torques add); the alternating ("checkerboard") x velocity
// an exact translational mode, m x'' = -2 Z k x.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "dem/contact/effective.h"
#include "dem/time_step.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem::testing {

constexpr double kR = 1e-3, kOverlap = 1e-7, kDensity = 2500.0, kYoungs = 7e10, kNu = 0.3;
constexpr double kW0 = 1e-3;  // rad/s: a same-sense spin, the springs far below the Coulomb cap
constexpr double kV0 = 1e-9;  // m/s: the alternating x velocity of the translational mode

// The lattice's stiffnesses at the overlap kOverlap (every contact alike).
struct Lattice {
  int nx = 8, nz = 1;  // grains along x and z (nz = 1: a chain along x, Z = 2; 4 x 4: a square layer, Z = 4)
  double z() const { return nz == 1 ? 2.0 : 4.0; }
  double mass() const { return kDensity * 4.0 / 3.0 * M_PI * kR * kR * kR; }
  double inertia() const { return 0.4 * mass() * kR * kR; }
  double lever() const { return kR - 0.5 * kOverlap; }
  double k_t() const { return 8.0 * EffectiveShear(kYoungs, kNu) * std::sqrt(0.5 * kR * kOverlap); }
  double k_n() const { return 2.0 * EffectiveYoungs(kYoungs, kNu) * std::sqrt(0.5 * kR * kOverlap); }  // tangent
  /// the explicit update's limit for the same-sense spin mode
  double spin_limit() const { return TangentialSpinStepLimit(k_t(), lever(), inertia(), z()); }
  /// the fastest translational mode, the checkerboard along x: m a'' = -4 k a with k = k_n for the chain
  /// (two normal contacts), k_n + k_t for the square layer (two normal, two tangential): the explicit
  /// velocity update's exact limit (the spins do not couple); stable = true: the bound the stable
  /// rotation guarantees, sqrt(3) / omega_t
  double translational_limit(bool stable = false) const {
    return TranslationalStepLimit(nz == 1 ? k_n() : k_n() + k_t(), mass(), 2.0, stable);
  }
  /// a grain's translational stiffness sum S_t: every contact k_n + k_t (spin_inertia.h)
  double stiffness_sum() const { return z() * (k_n() + k_t()); }
};

constexpr Lattice kChain{8, 1};
constexpr Lattice kSquare{4, 4};

/// The updates of a lattice run, and whether the checkerboard x velocity is seeded next to the spin.
struct LatticeRun {
  bool stable_rotation = false;
  bool stable_translation = false;
  bool seed_translation = false;
};

inline Engine LatticeEngine(const Lattice& l, double dt, LatticeRun run) {
  std::string t = BaseSceneText();
  t = Replace(t, "friction = 0.5", "friction = 1.0");
  const double spacing = 2.0 * kR - kOverlap;
  char box[160];
  std::snprintf(box, sizeof box, "lx = %.17g\nly = 0.01\nlz = %.17g", l.nx * spacing, l.nz == 1 ? 0.01 : l.nz * spacing);
  t = Replace(t, "lx = 0.01\nly = 0.01\nlz = 0.01", box);
  char dt_text[200];
  std::snprintf(dt_text, sizeof dt_text, "dt = %.17g\nallow_unstable = true\nrotation = \"%s\"\ntranslation = \"%s\"",
                dt, run.stable_rotation ? "stable" : "explicit", run.stable_translation ? "stable" : "explicit");
  t = Replace(t, "dt = 1.0e-8", dt_text);
  const Scene s = ParseSceneText(t, "lattice.toml");
  std::vector<Eigen::Vector3d> x, v, w;
  for (int k = 0; k < l.nz; ++k) {
    for (int i = 0; i < l.nx; ++i) {
      x.emplace_back((i + 0.5) * spacing, 5e-3, l.nz == 1 ? 5e-3 : (k + 0.5) * spacing);
      v.emplace_back(run.seed_translation ? ((i + k) % 2 == 0 ? kV0 : -kV0) : 0.0, 0.0, 0.0);
      // the same sense for every grain: about z for the chain, about y for the square layer
      w.emplace_back(0.0, l.nz == 1 ? 0.0 : kW0, l.nz == 1 ? kW0 : 0.0);
    }
  }
  return MakeEngine(s, x, v, kR, 0.0, 0.05, {}, w);
}

// Largest |w| / kW0 and |v| / kV0 over the grains after `steps` steps (or once either passes 1e3: an
// unstable lattice then flies apart, which only costs time).
struct Growth {
  double spin = 0.0, translation = 0.0;
};
inline Growth RunLattice(const Lattice& l, double dt, int steps, LatticeRun run) {
  Engine e = LatticeEngine(l, dt, run);
  Growth g;
  for (int k = 1; k <= steps; ++k) {
    e.Step();
    if (k % 50 != 0 && k != steps) continue;
    const Particles& p = e.state().particles;
    g = Growth{};
    for (int i = 0; i < p.size(); ++i) {
      g.spin = std::max(g.spin, p.w.col(i).norm() / kW0);
      g.translation = std::max(g.translation, p.v.col(i).norm() / kV0);
    }
    if (g.spin > 1e3 || g.translation > 1e3) break;
  }
  return g;
}

}  // namespace gouge::dem::testing
