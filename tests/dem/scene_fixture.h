// Small scenes written inline for the DEM tests: a base text with the keys every scene needs, and
// helpers to build an Engine with grains placed by hand.
#pragma once

#include <string>

#include "dem/engine.h"
#include "dem/scene.h"

namespace gouge::dem::testing {

/// A valid scene with flat plates far apart, no stages beyond one compress; `extra` is appended
/// (TOML allows a table only once, so pass whole extra tables, or use Replace below).
inline std::string BaseSceneText() {
  return R"(
[scene]
name = "fixture"
seed = 7

[effects]
normal_damping = false
tangential_friction = true
rolling_resistance = false
rolling_damping = false

[box]
lx = 0.01
ly = 0.01
lz = 0.01

[particles]
count = 2
radii = [0.001]
mass_fractions = [1.0]

[material]
youngs_modulus = 7.0e10
poisson_ratio = 0.3
density = 2500.0
friction = 0.5

[plates]
roughness = "flat"

[time]
dt = 1.0e-8

[[stages]]
type = "compress"
normal_stress = 1.0e6
)";
}

/// Replaces the first occurrence of `from` in `text` by `to` (the test fails loudly if absent).
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) throw std::logic_error("fixture: '" + from + "' not found");
  return text.replace(pos, from.size(), to);
}

/// An engine with grains of radius r at given positions, velocities and angular velocities (set
/// before the set-up force evaluation); plates at y_bottom / y_top.
inline Engine MakeEngine(const Scene& scene, const std::vector<Eigen::Vector3d>& x,
                         const std::vector<Eigen::Vector3d>& v, double r, double y_bottom, double y_top,
                         const std::vector<double>& radii = {}, const std::vector<Eigen::Vector3d>& w = {}) {
  Particles p;
  p.Resize(static_cast<int>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    p.x.col(i) = x[i];
    p.v.col(i) = v[i];
    if (!w.empty()) p.w.col(i) = w[i];
    p.SetGrain(static_cast<int>(i), radii.empty() ? r : radii[i], scene.material.density, 0);
  }
  return Engine(scene, std::move(p), y_bottom, y_top);
}

}  // namespace gouge::dem::testing
