// Moduli from plate series and band fits per window (homogenize/run_measures.h), against series
// built from known constants.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "homogenize/run_measures.h"
#include "synthetic.h"

namespace gouge::homogenize {
namespace {

TEST(RunMeasures, ShearModulusFromIntervalMeansOfALinearRise) {
  // tau(gamma) = tau0 + G gamma; the series holds interval means over (gamma_{i-1}, gamma_i], which
  // for a line equal its value at the midpoint.
  const double g = 3.0e9, tau0 = -2.0e5, dgamma = 2e-5;
  std::vector<double> strain, tau;
  for (int i = 1; i <= 20; ++i) {
    strain.push_back(i * dgamma);
    tau.push_back(tau0 + g * (i - 0.5) * dgamma);
  }
  const ModulusEstimate e = ShearModulusFromSeries(strain, tau, 1e-4);
  ASSERT_TRUE(e.found);
  EXPECT_NEAR(e.value, g, 1e-6 * g);
  EXPECT_EQ(e.points, 5);  // midpoints 1e-5 .. 9e-5 below 1e-4
  EXPECT_EQ(e.method.find("lower bound"), std::string::npos);
  // Spacing coarser than 1e-4: the first three intervals, flagged as a lower bound.
  std::vector<double> coarse_strain, coarse_tau;
  for (int i = 1; i <= 20; ++i) {
    coarse_strain.push_back(i * 2e-3);
    coarse_tau.push_back(std::min(tau0 + g * (i - 0.5) * 2e-3, 5e6));  // saturates after the first interval
  }
  const ModulusEstimate c = ShearModulusFromSeries(coarse_strain, coarse_tau, 1e-4);
  ASSERT_TRUE(c.found);
  EXPECT_EQ(c.points, 3);
  EXPECT_LT(c.value, g);
  EXPECT_NE(c.method.find("lower bound"), std::string::npos);
}

TEST(RunMeasures, ShearModulusWhenTheStressPeaksInsideTheFirstInterval) {
  // Coarse output: the layer loads and yields inside the first interval, then softens, so the first
  // three interval means fall (as in data/scenes/quick.toml's run-in). The estimate is the secant from
  // zero stress to the first mean, flagged as a lower bound; a falling series from a negative start has none.
  const std::vector<double> strain = {2e-3, 4e-3, 6e-3, 8e-3};
  const std::vector<double> tau = {2.7e6, 2.35e6, 2.25e6, 2.2e6};
  const ModulusEstimate e = ShearModulusFromSeries(strain, tau, 1e-4);
  ASSERT_TRUE(e.found);
  EXPECT_NEAR(e.value, 2.7e6 / 1e-3, 1e-3);
  EXPECT_EQ(e.points, 1);
  EXPECT_NE(e.method.find("lower bound"), std::string::npos);
  EXPECT_FALSE(ShearModulusFromSeries(strain, {-1e5, -2e5, -3e5, -4e5}, 1e-4).found);
}

TEST(RunMeasures, ConfinementModulusFromTheLoadingBranch) {
  // sigma_n = M ln(H_ref/H) on the loading branch; the fit runs from 0.5 P to the first sample at or
  // above P, so the overshoot beyond P is not used.
  const double m = 8e8, p = 1e7, k0 = 0.45, h_ref = 3e-3;
  std::vector<double> sn, h;
  for (int i = 0; i < 40; ++i) {
    const double eps = i * 4e-4;  // sigma_n from 0 to 1.25 P
    h.push_back(h_ref * std::exp(-eps));
    sn.push_back(m * eps);
  }
  const ModulusEstimate e = ConfinementModulus(sn, h, p, k0);
  ASSERT_TRUE(e.found);
  EXPECT_NEAR(e.value, m * (1 + 2 * k0) / 3, 1e-6 * m);
  EXPECT_GE(e.points, 3);
  // No branch reaching 0.5 P: not measured.
  std::vector<double> low(sn.size(), 0.1 * p);
  EXPECT_FALSE(ConfinementModulus(low, h, p, k0).found);
}

TEST(RunMeasures, PlateSeriesAveragesBothPlates) {
  std::vector<double> tau, sn, mu;
  PlateSeries({3.0}, {-1.0}, {10.0}, {-6.0}, 2.0, &tau, &sn, &mu);
  EXPECT_DOUBLE_EQ(tau[0], 1.0);
  EXPECT_DOUBLE_EQ(sn[0], 4.0);
  EXPECT_DOUBLE_EQ(mu[0], 0.25);
}

TEST(RunMeasures, BandFitsPerWindowRecoverAnImposedErfBand) {
  // Snapshots every 0.01 of strain with particle velocities on an erf band (centre 5 mm, s = 0.8 mm):
  // windows of 0.05 from strain 0.1 hold 5 snapshots each.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1e-4);
  const double yc = 5e-3, s = 0.8e-3, v0 = 0.0, dv = 1e-2;
  std::vector<dem::Snapshot> snaps;
  for (int k = 0; k < 20; ++k) {
    dem::Snapshot sn = testing::EmptySnapshot(4e-3, 4e-3, 0.0, 1e-2);
    sn.strain = 0.01 * k;
    for (int p = 0; p < 200; ++p) {
      const double y = 1e-2 * u(rng);
      const double v = v0 + 0.5 * dv * (1 - std::erf((y - yc) / (std::sqrt(2.0) * s))) + noise(rng);
      testing::AddGrain(sn, {u(rng) * 4e-3, y, u(rng) * 4e-3}, 1e-4, 2650.0, {v, 0, 0}, {0, 0, 0});
    }
    snaps.push_back(sn);
  }
  std::vector<const dem::Snapshot*> ptr;
  for (const auto& x : snaps) ptr.push_back(&x);
  const std::vector<BandFit> fits = BandFitsByWindow(ptr, 0.1, 0.05, 0.0, 1e-2);
  ASSERT_EQ(fits.size(), 2u);  // strains 0.10-0.14 and 0.15-0.19
  for (const BandFit& f : fits) {
    EXPECT_FALSE(f.wall_attached);
    EXPECT_NEAR(f.s, s, 4 * f.se_s + 1e-6);
    EXPECT_NEAR(f.y_c, yc, 4 * f.se_y_c + 1e-6);
    EXPECT_NEAR(f.t_b, 2.3548 * s, 0.05 * 2.3548 * s);
  }
}

}  // namespace
}  // namespace gouge::homogenize
