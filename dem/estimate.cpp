#include "dem/estimate.h"

#include <chrono>
#include <cmath>

#include "dem/engine.h"

namespace gouge::dem {

double MeasureSecondsPerStep(const Scene& scene, int steps) {
  // equal grains of the mean volume of the scene's classes, on a cubic lattice filling the box
  const auto counts = GrainsPerClass(scene);
  double v = 0.0;
  for (std::size_t k = 0; k < counts.size(); ++k) v += counts[k] * std::pow(scene.radii[k], 3);
  const double r_mean = std::cbrt(v / scene.count);
  const int nx = std::max(3, static_cast<int>(scene.lx / (2.0 * r_mean)));
  const int nz = std::max(3, static_cast<int>(scene.lz / (2.0 * r_mean)));
  const double ax = scene.lx / nx, az = scene.lz / nz, a = std::min(ax, az);
  const double r = 0.5005 * a;  // 0.1 % overlap with each lattice neighbour
  const int ny = (scene.count + nx * nz - 1) / (nx * nz);
  Scene s = scene;
  s.radii = {r};
  s.mass_fractions = {1.0};
  s.skin = std::min(scene.skin, 0.2 * r);
  Particles p;
  p.Resize(scene.count);
  for (int i = 0; i < scene.count; ++i) {
    const int ix = i % nx, iz = (i / nx) % nz, iy = i / (nx * nz);
    p.x.col(i) = Eigen::Vector3d((ix + 0.5) * ax, r + iy * a, (iz + 0.5) * az);
    p.SetGrain(i, r, scene.material.density, 0);
  }
  const double h = scene.roughness == Roughness::kSawtooth ? scene.tooth_height : 0.0;
  Engine engine(s, std::move(p), -h - 2.0 * r, (ny + 1) * a + h + 2.0 * r);
  engine.state().bottom.velocity.x() = 1e-3;
  for (int k = 0; k < 20; ++k) engine.Step();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k) engine.Step();
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sec / std::max(1, steps);
}

}  // namespace gouge::dem
