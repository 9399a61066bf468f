// The band-thickness fit (docs/theory/homogenization.md#shear-band-thickness) on synthetic shear-rate profiles with known widths.
#include <gtest/gtest.h>

#include <cmath>

#include "cosserat/band.h"

namespace gouge::cosserat {
namespace {

// Gaussian rate profile of standard deviation s centred at yc, sampled at 2-point Gauss points.
void Sample(double height, int cells, double yc, double s, std::vector<double>* y, std::vector<double>* r) {
  const double h = height / cells, g = 1.0 / std::sqrt(3.0);
  for (int e = 0; e < cells; ++e)
    for (double xi : {-g, g}) {
      const double yy = (e + 0.5 + 0.5 * xi) * h;
      y->push_back(yy);
      r->push_back(std::exp(-0.5 * (yy - yc) * (yy - yc) / (s * s)));
    }
}

TEST(CosseratBandFit, RecoversTheWidthOfAGaussianBand) {
  std::vector<double> y, r;
  Sample(1.0, 400, 0.45, 0.03, &y, &r);
  const BandFit b = FitBand(y, r, 1.0, 400);
  ASSERT_TRUE(b.valid);
  EXPECT_FALSE(b.wall_attached);
  EXPECT_NEAR(b.s, 0.03, 0.03 * 2e-3);
  EXPECT_NEAR(b.thickness, 2.3548 * 0.03, 0.03 * 5e-3);
  EXPECT_NEAR(b.centre, 0.45, 1e-4);
  EXPECT_NEAR(b.fwhm, 2.3548 * 0.03, 0.03 * 1e-2);
  EXPECT_NEAR(b.width_5_95, 3.29 * 0.03, 0.03 * 2e-2);
}

TEST(CosseratBandFit, WallAttachedBandUsesTheHalfWidth) {
  std::vector<double> y, r;
  Sample(1.0, 400, 0.0, 0.05, &y, &r);
  const BandFit b = FitBand(y, r, 1.0, 400);
  ASSERT_TRUE(b.valid);
  EXPECT_TRUE(b.wall_attached);
  EXPECT_NEAR(b.s, 0.05, 0.05 * 1e-2);
  EXPECT_NEAR(b.thickness, 1.1774 * 0.05, 0.05 * 1e-2);
  EXPECT_DOUBLE_EQ(b.centre, 0.0);
}

TEST(CosseratBandFit, NoYieldingOrUniformYieldingIsNoBand) {
  std::vector<double> y, r;
  Sample(1.0, 50, 0.5, 0.1, &y, &r);
  std::vector<double> zero(r.size(), 0.0), uniform(r.size(), 1.0);
  EXPECT_FALSE(FitBand(y, zero, 1.0, 50).valid);
  EXPECT_FALSE(FitBand(y, uniform, 1.0, 50).valid);
}

}  // namespace
}  // namespace gouge::cosserat
