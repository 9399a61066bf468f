// Shear band thickness (docs/theory/homogenization.md#shear-band-thickness) on synthetic particle velocities with a known band.
#include "homogenize/band_thickness.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "homogenize/coarse_grain.h"
#include "synthetic.h"

namespace gouge::homogenize {
namespace {

struct Band {
  double v0 = 0.0, dv = 0.2, yc = 0.01, s = 1.5e-3;
  double operator()(double y) const { return v0 + 0.5 * dv * (1.0 - std::erf((y - yc) / (std::sqrt(2.0) * s))); }
};

void Sample(std::mt19937& rng, int n, double y0, double y1, const std::function<double(double)>& f, double noise,
            std::vector<double>& y, std::vector<double>& v) {
  std::uniform_real_distribution<double> uy(y0, y1);
  std::normal_distribution<double> nv(0.0, noise);
  y.resize(n);
  v.resize(n);
  for (int i = 0; i < n; ++i) {
    y[i] = uy(rng);
    v[i] = f(y[i]) + nv(rng);
  }
}

TEST(BandThickness, NoiselessErfBandIsRecoveredExactly) {
  std::mt19937 rng(1);
  const Band band;
  std::vector<double> y, v;
  Sample(rng, 400, 0.0, 0.02, band, 0.0, y, v);
  const BandFit f = FitErfBand(y, v, 0.0, 0.02);
  ASSERT_TRUE(f.converged);
  EXPECT_FALSE(f.wall_attached);
  EXPECT_NEAR(f.s, band.s, 1e-9 * band.s);
  EXPECT_NEAR(f.y_c, band.yc, 1e-9 * band.s);
  EXPECT_NEAR(f.dv, band.dv, 1e-9);
  EXPECT_NEAR(f.v0, band.v0, 1e-9);
  EXPECT_NEAR(f.t_b, 2.0 * std::sqrt(2.0 * std::log(2.0)) * band.s, 1e-9 * band.s);
}

TEST(BandThickness, NoisyBandWithinItsStandardError) {
  // Noise of 10 % of dV on 2500 grains (a paper-sized layer); repeated 40 times the scatter of the
  // fitted s matches the reported standard error (covariance of the least-squares fit).
  const Band band;
  std::vector<double> s_fit, se_fit;
  for (int rep = 0; rep < 40; ++rep) {
    std::mt19937 rng(100 + rep);
    std::vector<double> y, v;
    Sample(rng, 2500, 0.0, 0.02, band, 0.02, y, v);
    const BandFit f = FitErfBand(y, v, 0.0, 0.02);
    ASSERT_TRUE(f.converged);
    EXPECT_NEAR(f.s, band.s, 4.0 * f.se_s);
    EXPECT_NEAR(f.y_c, band.yc, 4.0 * f.se_y_c);
    s_fit.push_back(f.s);
    se_fit.push_back(f.se_s);
  }
  double m = 0, ss = 0, se_mean = 0;
  for (double s : s_fit) m += s / s_fit.size();
  for (double s : s_fit) ss += (s - m) * (s - m);
  for (double se : se_fit) se_mean += se / se_fit.size();
  const double scatter = std::sqrt(ss / (s_fit.size() - 1));
  // sd estimated from 40 samples carries ~11 % error: 35 % is 3 sigma.
  EXPECT_NEAR(scatter / se_mean, 1.0, 0.35);
  EXPECT_LT(se_mean, 0.05 * band.s);
}

TEST(BandThickness, WallAttachedBandIsFlaggedAndFittedOneSided) {
  // Band hugging the bottom plate (driven at 0.2 m/s): v = 0.2 erfc(y / (sqrt2 s)).
  const double s = 1.2e-3;
  auto f_true = [s](double yy) { return 0.2 * (1.0 - std::erf(yy / (std::sqrt(2.0) * s))); };
  std::mt19937 rng(5);
  std::vector<double> y, v;
  Sample(rng, 1500, 0.0, 0.02, f_true, 0.005, y, v);
  const BandFit f = FitErfBand(y, v, 0.0, 0.02);
  ASSERT_TRUE(f.converged);
  EXPECT_TRUE(f.wall_attached);
  EXPECT_EQ(f.wall, -1);
  EXPECT_NEAR(f.s, s, 4.0 * f.se_s);
  EXPECT_NEAR(f.dv, 0.2, 4.0 * f.se_dv);
  EXPECT_NEAR(f.t_b, std::sqrt(2.0 * std::log(2.0)) * f.s, 1e-12);
  // Same at the top plate (moving at 0.2 m/s, bottom fixed).
  auto g_true = [s](double yy) { return 0.2 * (1.0 - std::erf((0.02 - yy) / (std::sqrt(2.0) * s))); };
  Sample(rng, 1500, 0.0, 0.02, g_true, 0.005, y, v);
  const BandFit g = FitErfBand(y, v, 0.0, 0.02);
  EXPECT_TRUE(g.wall_attached);
  EXPECT_EQ(g.wall, 1);
  EXPECT_NEAR(g.s, s, 4.0 * g.se_s);
}

TEST(BandThickness, TanhBandRecovered) {
  const double delta = 2e-3, yc = 0.011;
  auto f_true = [&](double y) { return 0.1 + 0.05 * (1.0 - std::tanh((y - yc) / delta)); };
  std::mt19937 rng(6);
  std::vector<double> y, v;
  Sample(rng, 600, 0.0, 0.02, f_true, 0.0, y, v);
  const BandFit f = FitTanhBand(y, v);
  EXPECT_NEAR(f.s, delta, 1e-9 * delta);
  EXPECT_NEAR(f.t_b, 2.0 * std::acosh(std::sqrt(2.0)) * delta, 1e-9 * delta);
}

TEST(BandThickness, FwhmOfTheCoarseGrainedShearRateCorrectedForTheKernel) {
  // Grains at finely staggered heights carrying an erf velocity band of s = 2.5 d; the CG shear rate
  // has FWHM 2.355 sqrt(s^2 + var_w), and sqrt(s_w^2 - var_w) recovers s (docs/theory/homogenization.md#coarse-graining).
  const double d = 1e-3, sb = 2.5 * d, delta = d / 100;
  const int n = 4000;
  dem::Snapshot s = testing::EmptySnapshot(4e-3, 4e-3, 0.0, n * delta);
  const double yc = 0.5 * n * delta;
  for (int k = 0; k < n; ++k) {
    const double y = (k + 0.5) * delta;
    const Eigen::Vector3d v(0.05 * (1.0 - std::erf((y - yc) / (std::sqrt(2.0) * sb))), 0, 0);
    testing::AddGrain(s, {std::fmod(k * 0.618034, 1.0) * 4e-3, y, 0.0}, 0.5 * d, 2650.0, v);
  }
  for (double w_over_d : {0.5, 1.0, 2.0}) {
    LucyKernel k(w_over_d * d);
    CoarseGrain<YCoordinates, LucyKernel> cg(k, MakeProfileGrid(yc - 12 * d, yc + 12 * d, k.width(), 0.0, d / 20));
    const Profile p = cg.Evaluate(s);
    const FwhmBand b = FwhmThickness(p.grid.y, p.shear_rate, k.width() * k.width());
    ASSERT_TRUE(b.found);
    EXPECT_NEAR(b.peak_y, yc, d / 20);
    // Exact for a Gaussian kernel; Lucy's flatter shape adds a kurtosis term that grows with w/s
    // (measured 1.2 % at w = 0.8 s).
    const double tol = w_over_d <= 1.0 ? 0.01 : 0.03;
    EXPECT_NEAR(b.s_w, std::sqrt(sb * sb + k.width() * k.width()), tol * sb) << w_over_d;
    EXPECT_NEAR(b.s, sb, 2 * tol * sb) << w_over_d;
    EXPECT_NEAR(b.width_5_95, 3.29 * b.s, 1e-3 * b.s);
  }
}

TEST(BandThickness, WindowAverage) {
  std::vector<BandFit> fits(4);
  const double t[] = {4e-3, 5e-3, 6e-3, 5e-3}, y[] = {1e-2, 1.1e-2, 0.9e-2, 1e-2};
  for (int i = 0; i < 4; ++i) {
    fits[i].converged = true;
    fits[i].t_b = t[i];
    fits[i].y_c = y[i];
  }
  const BandAverage a = AverageBands(fits);
  EXPECT_EQ(a.windows, 4);
  EXPECT_NEAR(a.t_b, 5e-3, 1e-15);
  // sd = sqrt(2e-6 / 3) = 8.165e-4, SE = sd / 2.
  EXPECT_NEAR(a.se_t_b, std::sqrt(2e-6 / 3) / 2, 1e-15);
  EXPECT_NEAR(a.y_c, 1e-2, 1e-15);
}

}  // namespace
}  // namespace gouge::homogenize
