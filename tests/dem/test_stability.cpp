// The explicit rolling dashpot's time-step limit, predicted by DampedModeStepLimit and seen in the
// engine: a periodic chain of equal grains spinning in alternate senses (the fastest rolling mode)
// decays just below the predicted limit and grows just above it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <complex>
#include <utility>
#include <vector>

#include "dem/contact/effective.h"
#include "dem/contact/rolling.h"
#include "dem/time_step.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::MakeEngine;
using testing::Replace;

constexpr double kR = 1e-3, kOverlap = 1e-7;
constexpr int kGrains = 8;
constexpr double kW0 = 1e-3;  // rad/s: far below the rolling cap over these few steps

// The chain's rolling parameters. (0.5, 0.5) are the paper's; (1, 1) puts the explicit limit well
// below the chain's Hertz normal mode (omega_n dt < 1.5 up to 4x that limit), so that the stable
// scheme can be run far above it without the normal mode going unstable first.
struct Rolling {
  double mu_r = 0.5, eta_r = 0.5;
};
constexpr Rolling kPaper{0.5, 0.5};
constexpr Rolling kStiff{1.0, 1.0};

struct Chain {
  double limit = 0.0;  // predicted explicit step limit, s
  double k_r = 0.0, c_r = 0.0, inertia = 0.0;
  double w2 = 0.0, g = 0.0;  // the alternating mode theta'' = -w2 theta - g theta'
};

Chain Predict(Rolling roll) {
  const double y_star = EffectiveYoungs(7e10, 0.3);
  const double m = 2500.0 * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double r_eff = 0.5 * kR;
  Chain c;
  c.inertia = 0.4 * m * kR * kR;
  const double k_n = 4.0 / 3.0 * y_star * std::sqrt(r_eff * kOverlap);
  c.k_r = 2.25 * k_n * roll.mu_r * roll.mu_r * r_eff * r_eff;
  c.c_r = 2.0 * roll.eta_r * std::sqrt(0.5 * (c.inertia + m * kR * kR) * c.k_r);
  // two contacts per grain, each seeing twice the spin: I theta'' = -4 k_r theta - 4 C_r theta'
  c.w2 = 4.0 * c.k_r / c.inertia;
  c.g = 4.0 * c.c_r / c.inertia;
  c.limit = DampedModeStepLimit(c.w2, c.g);
  return c;
}

// The chain's engine at step dt with the explicit or the stable dashpot.
Engine ChainEngine(double dt, bool stable, Rolling roll = kPaper) {
  std::string t = BaseSceneText();
  t = Replace(t, "rolling_resistance = false", "rolling_resistance = true");
  t = Replace(t, "rolling_damping = false", "rolling_damping = true");
  // no tangential spring: it does not enter the alternating-spin mode of equal grains, and its own
  // (stiffer) mode would be unstable at these steps, which are above the Rayleigh step
  t = Replace(t, "tangential_friction = true", "tangential_friction = false");
  char material[128];
  std::snprintf(material, sizeof material, "rolling_friction = %.17g\nrolling_damping = %.17g", roll.mu_r, roll.eta_r);
  t = Replace(t, "friction = 0.5", material);
  const double spacing = 2.0 * kR - kOverlap;
  char lx[64];
  std::snprintf(lx, sizeof lx, "lx = %.17g", kGrains * spacing);  // every contact with the same overlap
  t = Replace(t, "lx = 0.01", lx);
  char dt_text[160];
  // the chain's normal contacts are in exact balance, so the Rayleigh rule does not apply to this
  // test (the Hertz normal mode stays below omega dt = 1.5 here); the dashpot limit lies above it
  std::snprintf(dt_text, sizeof dt_text, "dt = %.17g\nallow_unstable = true\nrolling_dashpot = \"%s\"", dt,
                stable ? "stable" : "explicit");
  t = Replace(t, "dt = 1.0e-8", dt_text);
  const Scene s = ParseSceneText(t, "chain.toml");
  std::vector<Eigen::Vector3d> x, v, w;
  for (int i = 0; i < kGrains; ++i) {
    x.emplace_back((i + 0.5) * spacing, 5e-3, 5e-3);
    v.emplace_back(0, 0, 0);
    w.emplace_back(0, 0, i % 2 == 0 ? kW0 : -kW0);
  }
  return MakeEngine(s, x, v, kR, 0.0, 0.05, {}, w);
}

// Ratio of the alternating-spin amplitude after `steps` steps to the initial one.
double Growth(double dt, int steps, bool stable = false, Rolling roll = kPaper) {
  Engine e = ChainEngine(dt, stable, roll);
  for (int k = 0; k < steps; ++k) e.Step();
  double amp = 0.0;
  for (int i = 0; i < kGrains; ++i) amp = std::max(amp, std::abs(e.state().particles.w(2, i)));
  return amp / kW0;
}

TEST(Stability, ExplicitRollingDashpotLimitIsWherePredicted) {
  const Chain c = Predict(kPaper);
  ASSERT_GT(c.limit, 0.0);
  const int steps = 400;
  const double below = Growth(0.95 * c.limit, steps);
  const double above = Growth(1.05 * c.limit, steps);
  EXPECT_LT(below, 1.0) << "decays below the limit";
  RecordProperty("growth_at_0_95", std::to_string(below));
  RecordProperty("growth_at_1_05", std::to_string(above));
  EXPECT_GT(above, 10.0) << "grows above it";
}

// The stable scheme's own limit for the chain: the spring's, with g_eff dt = 1 - exp(-g dt) (I_s = I/4
// here, Z = 2): omega0^2 dt^2 + 2 (1 - exp(-g dt)) <= 4 (time_step.h), between sqrt(2) and 2 / omega0.
double StableChainLimit(const Chain& c) {
  double lo = 0.0, hi = 2.0 / std::sqrt(c.w2);
  for (int k = 0; k < 100; ++k) {
    const double dt = 0.5 * (lo + hi);
    (c.w2 * dt * dt + 2.0 * (1.0 - std::exp(-c.g * dt)) <= 4.0 ? lo : hi) = dt;
  }
  return lo;
}

TEST(Stability, StableDashpotIsStableWhereTheExplicitOneIsNot) {
  const Chain c = Predict(kStiff);
  const double stable_limit = StableChainLimit(c);
  RecordProperty("explicit_limit_s", std::to_string(c.limit));
  RecordProperty("stable_limit_s", std::to_string(stable_limit));
  EXPECT_GT(stable_limit, 3.0 * c.limit);
  for (double f : {1.05, 2.0, 3.0}) {
    const double explicit_growth = Growth(f * c.limit, 400, false, kStiff);
    const double stable_growth = Growth(f * c.limit, 400, true, kStiff);
    RecordProperty("explicit_growth_at_" + std::to_string(f), std::to_string(explicit_growth));
    RecordProperty("stable_growth_at_" + std::to_string(f), std::to_string(stable_growth));
    EXPECT_GT(explicit_growth, 10.0) << "explicit dashpot at " << f << " x its limit";
    EXPECT_LT(stable_growth, 1.0) << "stable dashpot at " << f << " x the explicit limit";
  }
  // what is left is the spring's limit, where predicted
  EXPECT_LT(Growth(0.97 * stable_limit, 2000, true, kStiff), 1.0);
  EXPECT_GT(Growth(1.03 * stable_limit, 2000, true, kStiff), 10.0);
}

// The alternating mode's exact spin at time t (theta(0) = 0, theta'(0) = 1), any damping.
double ExactSpin(const Chain& c, double t) {
  const std::complex<double> root = std::sqrt(std::complex<double>(c.g * c.g - 4.0 * c.w2, 0.0));
  const std::complex<double> l1 = 0.5 * (-c.g + root), l2 = 0.5 * (-c.g - root);
  return std::real((l1 * std::exp(l1 * t) - l2 * std::exp(l2 * t)) / (l1 - l2));
}

// The alternating spin of grain 0 after a fixed time, for a step dt, relative to the initial spin.
double SpinAt(double dt, double t_end, bool stable, Rolling roll) {
  Engine e = ChainEngine(dt, stable, roll);
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) e.Step();
  return e.state().particles.w(2, 0) / kW0;
}

TEST(Stability, BothDashpotsConvergeAtFirstOrderAndAgreeAsTheStepShrinks) {
  for (Rolling roll : {kPaper, kStiff}) {
    const Chain c = Predict(roll);
    const double t_end = 1.0 / std::sqrt(c.w2);  // the spin has decayed to a few tens of per cent
    const double exact = ExactSpin(c, t_end);
    std::vector<double> err_explicit, err_stable, diff;
    for (double f : {0.16, 0.08, 0.04, 0.02}) {
      const double dt = t_end / std::round(t_end / (f * c.limit));
      const double a = SpinAt(dt, t_end, false, roll), b = SpinAt(dt, t_end, true, roll);
      err_explicit.push_back(std::abs(a - exact));
      err_stable.push_back(std::abs(b - exact));
      diff.push_back(std::abs(a - b));
    }
    const std::string tag = roll.mu_r == kPaper.mu_r ? "paper_" : "stiff_";
    for (std::size_t k = 1; k < diff.size(); ++k) {
      for (auto [name, v] : {std::pair<const char*, const std::vector<double>*>{"explicit", &err_explicit},
                             {"stable", &err_stable},
                             {"difference", &diff}}) {
        const double order = std::log2((*v)[k - 1] / (*v)[k]);
        RecordProperty(tag + name + "_order_" + std::to_string(k), std::to_string(order));
        std::printf("%s%s: %.4g -> %.4g, order %.3f\n", tag.c_str(), name, (*v)[k - 1], (*v)[k], order);
        EXPECT_GT(order, 0.8) << tag << name << " " << (*v)[k - 1] << " -> " << (*v)[k];
        // first order once asymptotic (the coarsest pairs of the stiff chain are pre-asymptotic)
        EXPECT_LT(order, k + 1 == diff.size() ? 1.4 : 1.8) << tag << name;
      }
    }
    RecordProperty(tag + "exact", std::to_string(exact));
    RecordProperty(tag + "err_explicit_finest", std::to_string(err_explicit.back()));
    RecordProperty(tag + "err_stable_finest", std::to_string(err_stable.back()));
    EXPECT_LT(diff.back(), 0.05 * std::abs(exact)) << "the schemes agree to 5 % at dt = 0.02 of the limit";
  }
}

TEST(Stability, StableCoefficientTendsToTheExplicitOneAndIsCapped) {
  const double c_r = 2.0, i_s = 1e-3;
  EXPECT_DOUBLE_EQ(StableDashpotCoefficient(c_r, i_s, 0.0), c_r);
  for (double dt : {1e-9, 1e-7, 1e-5, 1e-3, 1e-1, 10.0}) {
    const double c = StableDashpotCoefficient(c_r, i_s, dt);
    EXPECT_GT(c, 0.0);
    EXPECT_LE(c, c_r);
    EXPECT_LE(c * dt, i_s * (1.0 + 1e-15)) << "never more than I_s / dt";
    // first order: C_eff = C_r (1 - x / 2 + x^2 / 6 ...), x = C_r dt / I_s
    const double x = c_r * dt / i_s;
    if (x < 0.1) {
      EXPECT_NEAR(c / c_r, 1.0 - 0.5 * x, 0.2 * x * x);
    }
  }
}

TEST(Stability, StableDashpotDissipatesNonNegativeEnergy) {
  const Chain c = Predict(kStiff);
  Engine e = ChainEngine(2.0 * c.limit, true, kStiff);
  double last = 0.0;
  for (int k = 0; k < 300; ++k) {
    e.Step();
    const double d = e.state().dissipation.rolling_viscous;
    ASSERT_GE(d, last) << "step " << k;
    last = d;
  }
  EXPECT_GT(last, 0.0);
}

TEST(Stability, ClosedFormLimitMatchesTheBisection) {
  for (double w2 : {1.0, 4.0, 1e6}) {
    for (double g : {0.0, 0.1, 1.0, 10.0, 1e4}) {
      const double a = DampedModeStepLimit(w2, g * std::sqrt(w2));
      const double b = DampedModeStepLimitClosedForm(w2, g * std::sqrt(w2));
      EXPECT_NEAR(a / b, 1.0, 1e-8) << "w2 " << w2 << " g " << g;
    }
  }
}

TEST(Stability, DampedModeLimitMatchesTheUndampedVerletBound) {
  // no damping: velocity Verlet is stable up to omega dt = 2
  EXPECT_NEAR(DampedModeStepLimit(4.0, 0.0), 1.0, 1e-9);
  // heavy damping: the limit approaches 2 / gamma (explicit Euler on the velocity)
  const double g = 1e4;
  EXPECT_NEAR(DampedModeStepLimit(1.0, g) * g, 2.0, 1e-3);
}

TEST(Stability, ThePapersStepIsAboveTheLimitAndTheQuickScenesBelow) {
  const Scene paper = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/paper.toml");
  const Scene quick = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/quick.toml");
  EXPECT_GT(paper.dt, ComputeStepBounds(paper).rolling_dashpot_limit);
  EXPECT_LT(quick.dt, ComputeStepBounds(quick).rolling_dashpot_limit);
}

}  // namespace
}  // namespace gouge::dem
