// Regularisation by the internal length (docs/theory/cosserat.md#band-thickness): with R > 0 the band thickness
// converges under mesh refinement; with R = 0 it collapses to one cell (de Borst 1991).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "helpers.h"

namespace gouge::cosserat {
namespace {

using testing::SofteningSetup;
using testing::To;

struct BandResult {
  double thickness, tau_end;
  bool wall;
};

BandResult Band(int cells, double R, double gamma_s, double strain, double height = 2.5e-3) {
  LayerSetup s = SofteningSetup(cells, R, gamma_s);
  s.height = height;
  s.imperfection_y0 = 0.5 * height;
  if (R == 0) s.imperfection_y0 = (cells / 2 + 0.5) * height / cells;
  // omega = Omega at the plates: no rotation boundary layer, so that the band forms at the
  // imperfection and not at a plate (with omega = 0 the plates yield first in the generalised
  // invariant through the skew stress of the boundary layer).
  s.rotation_bottom = s.rotation_top = RotationBc::kFollow;
  Layer1D layer(PETSC_COMM_WORLD, s);
  StepControl c;
  c.dgamma = c.dgamma_max = 2e-4;
  struct Keep : RunObserver {
    ProfileRecord last;
    void OnProfile(const ProfileRecord& r) override { last = r; }
  } keep;
  const RunSummary run = RunLayer(layer, To(strain), c, {strain}, &keep);
  return {keep.last.band.thickness, run.steps.back().tau, keep.last.band.wall_attached};
}

TEST(CosseratBand, ThicknessConvergesWithTheMeshWhenRIsPositive) {
  const double R = 1e-4;
  const int cells[] = {50, 100, 200, 400};  // h = R/2 ... R/16 on H = 25 R
  double t[4];
  for (int k = 0; k < 4; ++k) {
    const BandResult b = Band(cells[k], R, 0.02, 0.02);
    t[k] = b.thickness;
    EXPECT_FALSE(b.wall);
    std::printf("  R = %.1e  N = %3d  h = R/%-4.0f  t_b = %.4e m = %.3f R  tau_end = %.4e\n", R, cells[k],
                R * cells[k] / 2.5e-3, t[k], t[k] / R, b.tau_end);
  }
  for (int k = 1; k < 4; ++k) std::printf("  change N=%d->%d: %.2f %%\n", cells[k - 1], cells[k], 100 * (t[k] / t[k - 1] - 1));
  EXPECT_LT(std::abs(t[3] / t[2] - 1.0), 0.05);
  EXPECT_GT(t[3], 4 * 2.5e-3 / 400);  // resolved by many cells, not one
}

TEST(CosseratBand, ThicknessScalesWithR) {
  // H0 = 5 mm fixed (H0 >> t_b), h = R/4: with R the only length left, t_b / R is the same for
  // R = 0.05 and 0.1 mm when compared at the same band-local plastic strain (gamma - gamma_peak) H0 / t_b,
  // i.e. at half the post-peak strain for half the R (the band widens as it softens).
  const double peak = 3.0e-3;
  const BandResult a = Band(400, 0.5e-4, 0.02, peak + 0.5 * (0.02 - peak), 5e-3);
  const BandResult b = Band(200, 1.0e-4, 0.02, 0.02, 5e-3);
  std::printf("  H0 = 5 mm: t_b/R = %.3f (R = 0.05 mm), %.3f (R = 0.1 mm)\n", a.thickness / 0.5e-4, b.thickness / 1e-4);
  EXPECT_NEAR(b.thickness / a.thickness, 2.0, 0.1);
}

TEST(CosseratBand, ClassicalLimitCollapsesToOneCell) {
  const int cells[] = {25, 50, 100};
  double t[3], tau[3];
  for (int k = 0; k < 3; ++k) {
    const BandResult b = Band(cells[k], 0.0, 0.2, 0.01);
    t[k] = b.thickness;
    tau[k] = b.tau_end;
    const double h = 2.5e-3 / cells[k];
    std::printf("  R = 0  N = %3d  t_b = %.4e m = %.3f h  tau_end = %.5e\n", cells[k], t[k], t[k] / h, tau[k]);
  }
  // t_b follows h: halves with the cell size and stays within two cells.
  for (int k = 1; k < 3; ++k) {
    EXPECT_NEAR(t[k] / t[k - 1], 0.5, 0.1);
    EXPECT_LT(t[k], 2.0 * 2.5e-3 / cells[k]);
  }
  // Post-peak response depends on N: the finer mesh softens faster.
  EXPECT_LT(tau[2], tau[1]);
  EXPECT_LT(tau[1], tau[0]);
}

}  // namespace
}  // namespace gouge::cosserat
