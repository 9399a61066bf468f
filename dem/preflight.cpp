#include "dem/preflight.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/input_error.h"
#include "dem/insertion.h"
#include "dem/scene_checks.h"

namespace gouge::dem {

void CheckInitialForces(const Engine& engine) {
  const Particles& p = engine.state().particles;
  if (!p.f.allFinite() || !p.t.allFinite()) {
    throw InputError(engine.scene().source, "material", "",
                     "the forces of the first force pass are not finite: the material and grain numbers overflow "
                     "the contact law (lower youngs_modulus or density to physical values)");
  }
}

PreflightResult PreflightScene(const Scene& scene) {
  CheckRunnable(scene);
  InsertedLayer layer = InsertGrains(scene);
  const Engine engine(scene, std::move(layer.grains), layer.bottom_base_y, layer.top_base_y);
  CheckInitialForces(engine);
  PreflightResult r;
  const EngineState& s = engine.state();
  r.grains = s.particles.size();
  r.pairs = s.list.partners().size();
  r.grid_cells = NeighborGridCells(scene);
  // 6 matrices of 3 doubles and 11 per-grain numbers; the list's partners, offsets and history; the
  // grid's start index and the rebuild test's two displacements per cell
  r.memory_bytes = r.grains * (6.0 * 24.0 + 11.0 * 8.0) + r.pairs * (4.0 + 8.0 * s.list.history_size()) +
                   r.grains * 4.0 + r.grid_cells * 24.0;
  return r;
}

}  // namespace gouge::dem
