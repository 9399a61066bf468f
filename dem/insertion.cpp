#include "dem/insertion.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "common/input_error.h"

namespace gouge::dem {

InsertedLayer InsertGrains(const Scene& s) {
  constexpr int kMaxAttempts = 5000;
  InsertedLayer out;
  const double h = s.roughness == Roughness::kSawtooth ? s.tooth_height : 0.0;
  out.bottom_base_y = 0.0;
  out.top_base_y = h + s.ly + h;
  const double y_lo = h, y_hi = h + s.ly;

  // classes from large to small: large grains are the hardest to place
  const auto counts = GrainsPerClass(s);
  std::vector<int> order(s.radii.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return s.radii[a] > s.radii[b]; });

  Particles& p = out.grains;
  p.Resize(s.count);
  Random rng(s.seed);

  // hash grid over the gap, cell >= largest diameter, periodic in x and z
  const double cell = 2.0 * s.r_max();
  const int ncx = std::max(1, static_cast<int>(s.lx / cell));
  const int ncz = std::max(1, static_cast<int>(s.lz / cell));
  const int ncy = std::max(1, static_cast<int>(std::ceil((y_hi - y_lo) / cell)));
  const double csx = s.lx / ncx, csz = s.lz / ncz;
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(ncx) * ncy * ncz);
  auto cell_of = [&](double x, double y, double z, int& cx, int& cy, int& cz) {
    cx = std::min(ncx - 1, static_cast<int>(x / csx));
    cy = std::clamp(static_cast<int>((y - y_lo) / cell), 0, ncy - 1);
    cz = std::min(ncz - 1, static_cast<int>(z / csz));
  };

  int placed = 0;
  for (int k : order) {
    const double r = s.radii[k];
    for (int c = 0; c < counts[k]; ++c) {
      bool ok = false;
      for (int attempt = 0; attempt < kMaxAttempts && !ok; ++attempt) {
        const double x = rng.Uniform() * s.lx;
        const double y = y_lo + r + rng.Uniform() * (y_hi - y_lo - 2.0 * r);
        const double z = rng.Uniform() * s.lz;
        int cx, cy, cz;
        cell_of(x, y, z, cx, cy, cz);
        ok = true;
        for (int dy = -1; dy <= 1 && ok; ++dy) {
          const int yy = cy + dy;
          if (yy < 0 || yy >= ncy) continue;
          for (int dz = -1; dz <= 1 && ok; ++dz) {
            const int zz = (cz + dz + ncz) % ncz;
            for (int dx = -1; dx <= 1 && ok; ++dx) {
              const int xx = (cx + dx + ncx) % ncx;
              for (int j : grid[(static_cast<std::size_t>(yy) * ncz + zz) * ncx + xx]) {
                const double ddx = PeriodicBox::MinImage(p.x(0, j) - x, s.lx);
                const double ddy = p.x(1, j) - y;
                const double ddz = PeriodicBox::MinImage(p.x(2, j) - z, s.lz);
                const double rr = p.r[j] + r;
                if (ddx * ddx + ddy * ddy + ddz * ddz < rr * rr) {
                  ok = false;
                  break;
                }
              }
            }
          }
        }
        if (ok) {
          p.x.col(placed) = Eigen::Vector3d(x, y, z);
          p.SetGrain(placed, r, s.material.density, k);
          grid[(static_cast<std::size_t>(cy) * ncz + cz) * ncx + cx].push_back(placed);
          ++placed;
        }
      }
      if (!ok) {
        throw InputError(s.source, "particles.count", std::to_string(s.count),
                         "could not insert grain " + std::to_string(placed + 1) + " (radius " +
                             std::to_string(r) + " m) without overlap after " + std::to_string(kMaxAttempts) +
                             " attempts: allowed fewer grains or a larger box.ly");
      }
    }
  }
  out.random_state = rng.state();
  return out;
}

}  // namespace gouge::dem
