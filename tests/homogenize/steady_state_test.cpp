// Steady state and block averaging (docs/theory/homogenization.md#steady-state-and-uncertainty) on synthetic series with known statistics.
#include "homogenize/steady_state.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace gouge::homogenize {
namespace {

std::vector<double> Ar1(std::mt19937& rng, int n, double phi, double sigma_eps, double mean = 0.0) {
  std::normal_distribution<double> eps(0.0, sigma_eps);
  std::vector<double> x(n);
  double v = eps(rng) / std::sqrt(1.0 - phi * phi);  // start in the stationary distribution
  for (int i = 0; i < n; ++i) {
    x[i] = mean + v;
    v = phi * v + eps(rng);
  }
  return x;
}

// Exact standard error of the mean of n samples of AR(1): var = s^2/n [1 + 2 sum (1 - k/n) phi^k].
double Ar1StandardError(int n, double phi, double sigma_eps) {
  const double s2 = sigma_eps * sigma_eps / (1.0 - phi * phi);
  double sum = 1.0, pk = 1.0;
  for (int k = 1; k < n; ++k) {
    pk *= phi;
    sum += 2.0 * (1.0 - static_cast<double>(k) / n) * pk;
  }
  return std::sqrt(s2 / n * sum);
}

TEST(SteadyState, BlockAveragingRecoversTheVarianceOfTheMeanOfAr1) {
  const int n = 1 << 16;
  for (double phi : {0.0, 0.5, 0.9, 0.97}) {
    std::mt19937 rng(static_cast<unsigned>(100 * phi) + 1);
    const auto x = Ar1(rng, n, phi, 0.01, 0.6);
    const BlockAverageResult r = BlockAverage(x, 1e-3);
    const double exact = Ar1StandardError(n, phi, 0.01);
    EXPECT_TRUE(r.plateau_found) << "phi = " << phi;
    // The plateau SE has its own error ~ 1/sqrt(2 nb): 25 % covers 3 sigma at the plateau levels.
    EXPECT_NEAR(r.standard_error / exact, 1.0, 0.25) << "phi = " << phi;
    // The naive (level 0) SE underestimates by sqrt((1 - phi)/(1 + phi)).
    EXPECT_NEAR(r.levels[0].standard_error / exact, std::sqrt((1 - phi) / (1 + phi)), 0.05) << "phi = " << phi;
    // Decorrelation strain grows with the correlation time tau = (1 + phi)/(1 - phi) samples.
    EXPECT_GE(r.decorrelation_strain, 1e-3 * (phi > 0.4 ? 0.5 * (1 + phi) / (1 - phi) : 1.0)) << "phi = " << phi;
  }
}

TEST(SteadyState, BlockAverageErrorsCoverTheTrueMean) {
  // 200 short series: the mean lies within 2 SE in about 95 % of them (binomial sd 1.5 %).
  std::mt19937 rng(42);
  int covered = 0;
  const int runs = 200;
  for (int k = 0; k < runs; ++k) {
    const auto x = Ar1(rng, 4096, 0.8, 1.0, 3.0);
    const BlockAverageResult r = BlockAverage(x);
    covered += std::abs(r.mean - 3.0) < 2.0 * r.standard_error;
  }
  EXPECT_GT(covered, 0.88 * runs);
  EXPECT_LE(covered, runs);
}

TEST(SteadyState, TooShortForItsCorrelationTimeIsFlagged) {
  std::mt19937 rng(3);
  const auto x = Ar1(rng, 256, 0.995, 1.0);
  EXPECT_FALSE(BlockAverage(x).plateau_found);
}

TEST(SteadyState, MserRemovesAnExponentialTransient) {
  // mu(gamma) = 0.55 + 0.25 exp(-gamma / 0.2) + AR(1) noise of sd 0.01, sampled every 0.005.
  std::mt19937 rng(9);
  const int n = 2000;
  const double dg = 0.005, g0 = 0.2, a = 0.25, mu_ss = 0.55;
  auto noise = Ar1(rng, n, 0.6, 0.008);
  std::vector<double> strain(n), mu(n), h(n);
  for (int i = 0; i < n; ++i) {
    strain[i] = i * dg;
    mu[i] = mu_ss + a * std::exp(-strain[i] / g0) + noise[i];
    h[i] = 1e-2 + 2.5e-5 * (1.0 - std::exp(-strain[i] / (1.5 * g0))) + 1e-4 * noise[(i + 7) % n];
  }
  const SteadyStateResult r = DetectSteadyState(strain, {mu, h});
  EXPECT_TRUE(r.steady) << r.reason;
  // The transient has decayed below the noise (0.25 e^{-g/0.2} < 0.01 at g = 0.64) by the start,
  // and MSER does not throw away more than half.
  EXPECT_GT(r.start_strain, 0.5);
  EXPECT_LT(r.start_strain, 0.5 * strain.back());
  // H relaxes 1.5 times slower than mu, with the same transient-to-noise ratio: the later
  // truncation is taken.
  EXPECT_GE(r.start_index, std::max(MserTruncation(mu), MserTruncation(h)));
  EXPECT_LT(r.trend, r.trend_limit);
  std::vector<double> tail(mu.begin() + r.start_index, mu.end());
  const BlockAverageResult ba = BlockAverage(tail, dg);
  EXPECT_NEAR(ba.mean, mu_ss, 3.0 * ba.standard_error);
}

TEST(SteadyState, TrendTestAcceptsStationarySeriesAtItsNominalRate) {
  // Stationary AR(1): |slope * span| < 2 SE(trend) should hold in ~95 % of the series (the first
  // window already, before any moving on of the start).
  std::mt19937 rng(17);
  const int runs = 200, n = 1000;
  int steady_first = 0;
  std::vector<double> strain(n);
  for (int i = 0; i < n; ++i) strain[i] = 0.01 * i;
  for (int k = 0; k < runs; ++k) {
    const auto x = Ar1(rng, n, 0.7, 0.01, 0.5);
    const SteadyStateResult r = DetectSteadyState(strain, {x});
    EXPECT_TRUE(r.steady) << r.reason;
    steady_first += r.steady && r.start_index == MserTruncation(x);
  }
  EXPECT_GT(steady_first, 0.88 * runs);
}

TEST(SteadyState, ARampHasNoSteadyState) {
  std::mt19937 rng(4);
  const int n = 1000;
  auto noise = Ar1(rng, n, 0.3, 0.005);
  std::vector<double> strain(n), mu(n);
  for (int i = 0; i < n; ++i) {
    strain[i] = i * 0.01;
    mu[i] = 0.4 + 0.02 * strain[i] + noise[i];
  }
  const SteadyStateResult r = DetectSteadyState(strain, {mu});
  EXPECT_FALSE(r.steady);
  EXPECT_GT(r.trend, r.trend_limit);
}

TEST(SteadyState, SeedEnsembleChi2) {
  // Consistent seeds: values scattered by their own errors.
  const std::vector<double> se = {0.01, 0.01, 0.02, 0.01};
  const std::vector<double> ok = {0.600, 0.612, 0.590, 0.605};
  const EnsembleResult a = CombineSeeds(ok, se);
  const double mean = (0.600 + 0.612 + 0.590 + 0.605) / 4;
  EXPECT_NEAR(a.mean, mean, 1e-15);
  double ss = 0, chi2 = 0;
  for (int k = 0; k < 4; ++k) {
    ss += (ok[k] - mean) * (ok[k] - mean);
    chi2 += (ok[k] - mean) * (ok[k] - mean) / (se[k] * se[k]);
  }
  EXPECT_NEAR(a.standard_error, std::sqrt(ss / 3) / 2, 1e-15);
  EXPECT_NEAR(a.chi2, chi2, 1e-12);
  EXPECT_EQ(a.dof, 3);
  EXPECT_TRUE(a.consistent);
  // Seed-dependent values: flagged.
  const EnsembleResult b = CombineSeeds({0.60, 0.70, 0.50, 0.65}, se);
  EXPECT_FALSE(b.consistent);
  EXPECT_LT(b.p_value, 1e-6);
}

TEST(SteadyState, Chi2TailAgainstClosedForms) {
  // dof = 2: Q = exp(-x/2); dof = 1: Q = erfc(sqrt(x/2)); dof = 4: Q = (1 + x/2) exp(-x/2).
  for (double x : {0.1, 1.0, 3.0, 10.0, 40.0}) {
    EXPECT_NEAR(GammaQ(1.0, x / 2), std::exp(-x / 2), 1e-13);
    EXPECT_NEAR(GammaQ(0.5, x / 2), std::erfc(std::sqrt(x / 2)), 1e-13);
    EXPECT_NEAR(GammaQ(2.0, x / 2), (1 + x / 2) * std::exp(-x / 2), 1e-13);
  }
}

TEST(SteadyState, ResampleAtFixedStrainSpacing) {
  const std::vector<double> g = {0.0, 0.013, 0.02, 0.041, 0.05};
  std::vector<double> x;
  for (double v : g) x.push_back(2.0 + 3.0 * v);
  std::vector<double> gs;
  const auto y = ResampleAtStrain(g, x, 0.01, &gs);
  ASSERT_EQ(y.size(), 6u);
  for (std::size_t i = 0; i < y.size(); ++i) {
    EXPECT_NEAR(gs[i], 0.01 * i, 1e-15);
    EXPECT_NEAR(y[i], 2.0 + 3.0 * gs[i], 1e-14);
  }
}

}  // namespace
}  // namespace gouge::homogenize
