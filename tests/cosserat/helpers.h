// Shared setups for the Cosserat tests: a 2.5 mm layer at 10 MPa with grain-scale internal length.
#pragma once

#include <petscsys.h>

#include <cmath>
#include <vector>

#include "cosserat/layer_1d.h"
#include "cosserat/run.h"

namespace gouge::cosserat::testing {

/// A purely elastic layer (friction far above any stress ratio reached).
inline LayerSetup ElasticSetup(int cells, double R = 1e-4) {
  LayerSetup s;
  Material& m = s.material;
  m.K = 3e9;
  m.G = 1e9;
  m.Gc = 0.5e9;
  m.R = R;
  m.M0 = m.G * R * R;  // M = 4 G R^2 (docs/theory/cosserat.md#elasticity)
  m.friction_law = FrictionLaw::kExponential;
  m.mu_peak = m.mu_ss = 50.0;
  m.gamma_s = 1.0;
  m.beta_peak = 0.0;
  s.height = 2.5e-3;
  s.normal_stress = 1e7;
  s.K0 = 1.0;
  s.cells = cells;
  s.rotation_bottom = s.rotation_top = RotationBc::kLocked;
  return s;
}

/// A softening Cosserat layer with the band centred by a small imperfection.
inline LayerSetup SofteningSetup(int cells, double R, double gamma_s = 0.02) {
  LayerSetup s = ElasticSetup(cells, R);
  Material& m = s.material;
  m.G = 2e9;
  m.K = 4e9;
  m.Gc = 1e9;
  m.M0 = m.G * R * R;
  m.mu_peak = 0.6;
  m.mu_ss = 0.45;
  m.gamma_s = gamma_s;
  m.beta_peak = 0.0;
  if (R == 0) {
    m.Gc = 0;
    m.M0 = 0;
    m.h3 = m.h4 = 0;
  }
  s.imperfection = 1e-2;
  s.imperfection_y0 = 0.5 * s.height;
  s.imperfection_width = 2 * R;
  if (R == 0) {
    // Classical limit: weaken the middle of one element (2R = 0 would give no imperfection).
    const double h = s.height / cells;
    s.imperfection_y0 = (cells / 2 + 0.5) * h;
    s.imperfection_width = 0.5 * h;
  }
  return s;
}

/// One stage to strain `gamma`.
inline std::vector<Stage> To(double gamma) { return {Stage{gamma, 1e-5}}; }

}  // namespace gouge::cosserat::testing
