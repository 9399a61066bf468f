// The explicit rolling dashpot's time-step limit, predicted by DampedModeStepLimit and seen in the
// engine: a periodic chain of equal grains spinning in alternate senses (the fastest rolling mode)
// decays just below the predicted limit and grows just above it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dem/contact/effective.h"
#include "dem/time_step.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::MakeEngine;
using testing::Replace;

constexpr double kR = 1e-3, kOverlap = 1e-7, kMuR = 0.5, kEtaR = 0.5;
constexpr int kGrains = 8;

struct Chain {
  double limit = 0.0;  // predicted step limit, s
  double k_r = 0.0, c_r = 0.0, inertia = 0.0;
};

Chain Predict() {
  const double y_star = EffectiveYoungs(7e10, 0.3);
  const double m = 2500.0 * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double r_eff = 0.5 * kR;
  Chain c;
  c.inertia = 0.4 * m * kR * kR;
  const double k_n = 4.0 / 3.0 * y_star * std::sqrt(r_eff * kOverlap);
  c.k_r = 2.25 * k_n * kMuR * kMuR * r_eff * r_eff;
  c.c_r = 2.0 * kEtaR * std::sqrt(0.5 * (c.inertia + m * kR * kR) * c.k_r);
  // two contacts per grain, each seeing twice the spin: I theta'' = -4 k_r theta - 4 C_r theta'
  c.limit = DampedModeStepLimit(4.0 * c.k_r / c.inertia, 4.0 * c.c_r / c.inertia);
  return c;
}

// Ratio of the alternating-spin amplitude after `steps` steps to the initial one.
double Growth(double dt, int steps) {
  std::string t = BaseSceneText();
  t = Replace(t, "rolling_resistance = false", "rolling_resistance = true");
  t = Replace(t, "rolling_damping = false", "rolling_damping = true");
  // no tangential spring: it does not enter the alternating-spin mode of equal grains, and its own
  // (stiffer) mode would be unstable at these steps, which are above the Rayleigh step
  t = Replace(t, "tangential_friction = true", "tangential_friction = false");
  t = Replace(t, "friction = 0.5", "rolling_friction = 0.5\nrolling_damping = 0.5");
  const double spacing = 2.0 * kR - kOverlap;
  t = Replace(t, "lx = 0.01", "lx = " + std::to_string(kGrains * spacing));
  char dt_text[64];
  // the chain's normal contacts are in exact balance, so the Rayleigh rule does not apply to this
  // test (the Hertz normal mode stays below omega dt = 1 here); the dashpot limit lies above it
  std::snprintf(dt_text, sizeof dt_text, "dt = %.17g\nallow_unstable = true", dt);
  t = Replace(t, "dt = 1.0e-8", dt_text);
  const Scene s = ParseSceneText(t, "chain.toml");
  std::vector<Eigen::Vector3d> x, v, w;
  const double w0 = 1e-3;  // rad/s: far below the rolling cap over these few steps
  for (int i = 0; i < kGrains; ++i) {
    x.emplace_back((i + 0.5) * spacing, 5e-3, 5e-3);
    v.emplace_back(0, 0, 0);
    w.emplace_back(0, 0, i % 2 == 0 ? w0 : -w0);
  }
  Engine e = MakeEngine(s, x, v, kR, 0.0, 0.05, {}, w);
  for (int k = 0; k < steps; ++k) e.Step();
  double amp = 0.0;
  for (int i = 0; i < kGrains; ++i) amp = std::max(amp, std::abs(e.state().particles.w(2, i)));
  return amp / w0;
}

TEST(Stability, ExplicitRollingDashpotLimitIsWherePredicted) {
  const Chain c = Predict();
  ASSERT_GT(c.limit, 0.0);
  const int steps = 400;
  const double below = Growth(0.95 * c.limit, steps);
  const double above = Growth(1.05 * c.limit, steps);
  EXPECT_LT(below, 1.0) << "decays below the limit";
  RecordProperty("growth_at_0_95", std::to_string(below));
  RecordProperty("growth_at_1_05", std::to_string(above));
  EXPECT_GT(above, 10.0) << "grows above it";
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
