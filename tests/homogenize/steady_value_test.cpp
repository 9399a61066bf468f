// The steady value of a stage and its error (common/steady_value.h): on series recorded from real
// runs (tests/homogenize/data/, written by make_series.py from the runs its README names) and on
// synthetic series with a known answer.
#include "common/steady_value.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace gouge {
namespace {

struct Recorded {
  std::vector<std::vector<double>> strain, mu, height;  // one per run
};

// Reads a make_series.py file: a comment line, a header, then per row (strain, mu, height) per run.
Recorded Load(const std::string& name) {
  const std::string path = std::string(GOUGE_SOURCE_DIR) + "/tests/homogenize/data/" + name;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  Recorded r;
  std::string line;
  std::getline(in, line);  // # source
  std::getline(in, line);  // header
  const std::size_t runs = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',') + 1) / 3;
  r.strain.resize(runs);
  r.mu.resize(runs);
  r.height.resize(runs);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    for (std::size_t k = 0; k < runs; ++k) {
      double v[3];
      for (double& x : v) {
        std::getline(ss, cell, ',');
        x = std::stod(cell);
      }
      if (std::isnan(v[0])) continue;
      r.strain[k].push_back(v[0]);
      r.mu[k].push_back(v[1]);
      r.height[k].push_back(v[2]);
    }
  }
  return r;
}

// Ratio of the seeds' standard deviation to the root-mean-square of their quoted errors, and the
// share of seeds within 2 quoted errors of the ensemble mean (the figures of bench/steady_coverage.sh).
struct Coverage {
  int steady = 0;
  double ratio = 0.0, within = 0.0;
};
Coverage Cover(const std::vector<SteadyValue>& v) {
  Coverage c;
  std::vector<const SteadyValue*> s;
  for (const auto& x : v) {
    if (x.steady) s.push_back(&x);
  }
  c.steady = static_cast<int>(s.size());
  if (s.size() < 2) return c;
  double mean = 0.0, ms = 0.0;
  for (const auto* x : s) mean += x->mean / static_cast<double>(s.size());
  double ss = 0.0;
  for (const auto* x : s) {
    ss += (x->mean - mean) * (x->mean - mean);
    ms += x->standard_error * x->standard_error / static_cast<double>(s.size());
    c.within += std::abs(x->mean - mean) < 2.0 * x->standard_error ? 1.0 / static_cast<double>(s.size()) : 0.0;
  }
  c.ratio = std::sqrt(ss / static_cast<double>(s.size() - 1)) / std::sqrt(ms);
  return c;
}

std::vector<SteadyValue> Measure(const Recorded& r, double max_stage_strain = 1e300) {
  std::vector<SteadyValue> out;
  for (std::size_t k = 0; k < r.mu.size(); ++k) {
    std::vector<double> g, m, h;
    for (std::size_t i = 0; i < r.mu[k].size(); ++i) {
      if (r.strain[k][i] - r.strain[k].front() > max_stage_strain) break;
      g.push_back(r.strain[k][i]);
      m.push_back(r.mu[k][i]);
      h.push_back(r.height[k][i]);
    }
    out.push_back(StageSteadyValue(g, m, h, 0.005));
  }
  return out;
}

// Ten seeds of the tiny scene sheared to strain 3 at a stable time step: (nearly) every one is
// steady, and the scatter of their values is what their own errors say (10 seeds: the ratio itself
// scatters by ~25 %). bench/steady_coverage.sh prints the same figures.
TEST(SteadyValueReal, TheSeedsScatterAsTheirQuotedErrorsSay) {
  const Recorded r = Load("tiny_calm_strain3.csv");
  ASSERT_EQ(r.mu.size(), 10u);
  const std::vector<SteadyValue> v = Measure(r);
  for (const auto& x : v) {
    if (x.steady) {
      EXPECT_GE(x.correlation_lengths, kMinCorrelationLengths);
    }
  }
  const Coverage c = Cover(v);
  EXPECT_GE(c.steady, 9);
  EXPECT_GT(c.ratio, 0.6);
  EXPECT_LT(c.ratio, 1.6);
  EXPECT_GE(c.within, 0.8);
}

// Cut to the first strain 0.4 (a few correlation strains after the transient), a real stage has no
// steady value: no error is quoted, and the strain it would need is longer than what it had.
TEST(SteadyValueReal, AStageTooShortForItsCorrelationSaysSoAndWhatItNeeds) {
  const Recorded r = Load("tiny_calm_strain3.csv");
  int not_steady = 0;
  for (const auto& x : Measure(r, 0.4)) {
    if (x.steady) continue;  // one seed's first 0.4 is quiet enough to pass (a known weakness)
    ++not_steady;
    EXPECT_FALSE(std::isfinite(x.standard_error));
    EXPECT_NE(x.Text().find("not steady"), std::string::npos);
    if (std::isfinite(x.needed_strain)) {  // NaN: the correlation itself was not resolved
      EXPECT_GT(x.needed_strain, 0.4) << x.Text();
    }
  }
  EXPECT_GE(not_steady, 9);
}

// The same runs as stages of strain 1.5: many say they are not steady (and need more than 1.5), and
// the errors of those that quote one still cover the seeds' scatter. (Seed by seed a short quiet
// window can quote less than its full-length run: the check is on the ensemble.)
TEST(SteadyValueReal, AShorterStageWidensOrSaysItIsNotSteady) {
  const Recorded r = Load("tiny_calm_strain3.csv");
  const std::vector<SteadyValue> part = Measure(r, 1.5);
  int not_steady = 0;
  for (std::size_t k = 0; k < part.size(); ++k) {
    if (!part[k].steady) {
      ++not_steady;
      if (std::isfinite(part[k].needed_strain)) {
        EXPECT_GT(part[k].needed_strain, 1.5) << part[k].Text();
      }
    }
  }
  const Coverage c = Cover(part);
  EXPECT_LT(c.ratio, 1.6);
  EXPECT_GE(c.within, 0.8);
  EXPECT_GE(not_steady, 3) << "many stages of strain 1.5 of this layer are too short for a steady value";
}

// The run summary and gouge homogenize compute the plate friction this way.
// A row the run's watchdog flagged inside the steady window makes the stage not steady, with no
// error and the reason; a flagged row before the window (in the transient) changes nothing.
TEST(SteadyValueReal, AWindowTheWatchdogFlaggedIsNotSteady) {
  const Recorded r = Load("tiny_calm_strain3.csv");
  const std::vector<SteadyValue> v = Measure(r);
  std::size_t k = 0;
  while (k < v.size() && !(v[k].steady && v[k].start_strain > r.strain[k].front())) ++k;
  ASSERT_LT(k, v.size()) << "no steady seed with a transient before its window";
  const SteadyValue& calm = v[k];
  const double inside = 0.5 * (calm.start_strain + calm.end_strain);
  const SteadyValue flagged = RefuseFlaggedWindow(calm, {inside});
  EXPECT_FALSE(flagged.steady);
  EXPECT_FALSE(std::isfinite(flagged.standard_error));
  EXPECT_NE(flagged.reason.find("watchdog"), std::string::npos) << flagged.reason;
  EXPECT_NE(flagged.Text().find("not steady"), std::string::npos) << flagged.Text();
  EXPECT_EQ(flagged.mean, calm.mean);  // the window's mean and spread are still reported
  const SteadyValue before = RefuseFlaggedWindow(calm, {r.strain[k].front()});
  EXPECT_TRUE(before.steady);
  EXPECT_EQ(before.standard_error, calm.standard_error);
  EXPECT_TRUE(RefuseFlaggedWindow(calm, {}).steady);
}

TEST(SteadyValue, PlateFrictionAveragesBothPlates) {
  EXPECT_DOUBLE_EQ(PlateFrictionRatio(3.0, -1.0, -10.0, 6.0), 4.0 / 16.0);
  EXPECT_DOUBLE_EQ(PlateFrictionRatio(1.0, 1.0, 0.0, 0.0), 0.0);
}

std::vector<double> Ar1(std::mt19937& rng, int n, double phi, double sigma, double mean) {
  // stationary AR(1) of standard deviation sigma, started in its stationary distribution
  std::normal_distribution<double> eps(0.0, sigma * std::sqrt(1.0 - phi * phi)), start(0.0, sigma);
  std::vector<double> x(static_cast<std::size_t>(n));
  double v = start(rng);
  for (auto& xi : x) {
    xi = mean + v;
    v = phi * v + eps(rng);
  }
  return x;
}

// AR(1) windows of 26 and 63 correlation strains: the quoted 1-sigma error matches the scatter of
// the means (ratio within 15 %) and 2 quoted errors cover the true mean in >= 88 % of the series.
TEST(SteadyValue, TheErrorHoldsOnShortCorrelatedSeries) {
  std::mt19937 rng(5);
  for (int n : {500, 1200}) {
    const double phi = 0.9;  // 2 tau = 19 samples: n / 19 = 26 and 63 correlation strains
    std::vector<double> strain(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) strain[static_cast<std::size_t>(i)] = 0.01 * i;
    const int runs = 300;
    double ss = 0.0, ms = 0.0;
    int covered = 0, steady = 0;
    for (int k = 0; k < runs; ++k) {
      const SteadyValue v = EstimateSteadyValue(strain, Ar1(rng, n, phi, 0.05, 0.6));
      if (!v.steady) continue;
      ++steady;
      ss += (v.mean - 0.6) * (v.mean - 0.6);
      ms += v.standard_error * v.standard_error;
      covered += std::abs(v.mean - 0.6) < 2.0 * v.standard_error;
    }
    ASSERT_GT(steady, 0.8 * runs) << "n = " << n;
    EXPECT_NEAR(std::sqrt(ss / ms), 1.0, 0.15) << "n = " << n;
    EXPECT_GE(covered, 0.88 * steady) << "n = " << n;
  }
}

TEST(SteadyValue, ARandomWalkIsNotSteady) {
  std::mt19937 rng(8);
  std::normal_distribution<double> eps(0.0, 0.01);
  const int n = 800;
  std::vector<double> strain(n), mu(n);
  double v = 0.6;
  for (int i = 0; i < n; ++i) {
    strain[i] = 0.005 * i;
    mu[i] = v;
    v += eps(rng);
  }
  const SteadyValue r = EstimateSteadyValue(strain, mu);
  EXPECT_FALSE(r.steady) << r.Text();
  EXPECT_FALSE(std::isfinite(r.standard_error));
}

TEST(SteadyValue, PrecisionPlanInvertsTheError) {
  // spread 0.05, correlation strain 0.02: +-0.005 needs 100 independent samples = strain 2;
  // a loose precision still needs kMinCorrelationLengths correlation strains
  EXPECT_NEAR(WindowStrainForPrecision(0.05, 0.02, 0.005), 2.0, 1e-12);
  EXPECT_NEAR(WindowStrainForPrecision(0.05, 0.02, 0.5), kMinCorrelationLengths * 0.02, 1e-12);
  EXPECT_TRUE(std::isnan(WindowStrainForPrecision(0.05, 0.0, 0.01)));
}

}  // namespace
}  // namespace gouge
