// The tangential spring's spin mode and the stable rotation update (time.rotation; docs/theory/time-integration.md):
// neighbours spinning in the same sense slide by 2 l w at each contact, I theta'' = -2 Z k_t l^2 theta.
// On a periodic chain (Z = 2) and a periodic square layer (Z = 4) of equal grains that uniform spin is an
// exact mode (the tangential forces on each grain cancel, the torques add), so TangentialSpinStepLimit
// is the exact limit of the explicit update there. The stable update must be stable above it, up to
// the translational limit (the bound it leaves), and tend to the explicit update at second order in dt.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <filesystem>
#include <unistd.h>

#include "dem/contact/effective.h"
#include "dem/restart.h"
#include "dem/spin_inertia.h"
#include "dem/time_step.h"
#include "tests/dem/lattice_fixture.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::MakeEngine;
using testing::Replace;

using testing::Growth;
using testing::kChain;
using testing::kSquare;
using testing::kV0;
using testing::kW0;
using testing::Lattice;
using testing::LatticeEngine;
using testing::LatticeRun;
using testing::RunLattice;

TEST(SpinMode, ExplicitLimitIsWherePredictedForTwoAndFourContacts) {
  for (const Lattice& l : {kChain, kSquare}) {
    const double limit = l.spin_limit();
    const Growth below = RunLattice(l, 0.97 * limit, 2000, {});
    const Growth above = RunLattice(l, 1.03 * limit, 2000, {});
    char name[8];
    std::snprintf(name, sizeof name, "z%d", static_cast<int>(l.z()));
    const std::string tag = name;
    RecordProperty(tag + "_limit_s", std::to_string(limit));
    RecordProperty(tag + "_growth_at_0_97", std::to_string(below.spin));
    RecordProperty(tag + "_growth_at_1_03", std::to_string(above.spin));
    std::printf("%s: spin limit %.4g s; explicit growth %.3g at 0.97, %.3g at 1.03\n", tag.c_str(), limit, below.spin,
                above.spin);
    EXPECT_LT(below.spin, 1.01) << tag << ": bounded below the limit";
    EXPECT_GT(above.spin, 10.0) << tag << ": grows above it";
  }
}

TEST(SpinMode, StableRotationIsStableAboveTheSpinLimit) {
  for (const Lattice& l : {kChain, kSquare}) {
    const double limit = l.spin_limit();
    // up to the translational bound the stable update guarantees (1.24 x the spin limit for the
    // chain, 1.30 x for the square layer)
    const double top = 0.99 * l.translational_limit(true) / limit;
    ASSERT_GT(top, 1.2);
    for (double f : {1.1, top}) {
      const Growth ex = RunLattice(l, f * limit, 2000, {});
      const Growth st = RunLattice(l, f * limit, 2000, {.stable_rotation = true});
      std::printf("z%.0f at %.2f x the spin limit: explicit growth %.3g, stable %.3g\n", l.z(), f, ex.spin, st.spin);
      EXPECT_GT(ex.spin, 10.0) << "explicit at " << f << " x the spin limit";
      EXPECT_LT(st.spin, 1.01) << "stable at " << f << " x the spin limit";
    }
  }
}

TEST(SpinMode, StableRotationLeavesTheTranslationalLimit) {
  // the chain's normal checkerboard mode does not couple to the spins: its limit 2 / sqrt(4 k_n / m)
  // is what remains, exactly
  const double limit = kChain.translational_limit();
  const Growth below = RunLattice(kChain, 0.97 * limit, 2000, {.stable_rotation = true, .seed_translation = true});
  const Growth above = RunLattice(kChain, 1.03 * limit, 2000, {.stable_rotation = true, .seed_translation = true});
  RecordProperty("translational_limit_s", std::to_string(limit));
  RecordProperty("growth_at_0_97", std::to_string(below.translation));
  RecordProperty("growth_at_1_03", std::to_string(above.translation));
  EXPECT_LT(below.translation, 1.01);
  EXPECT_LT(below.spin, 1.01);
  EXPECT_GT(above.translation, 10.0);
  // the guaranteed bound of spin_inertia.h for the stable update is sqrt(3) / omega_t
  EXPECT_NEAR(kChain.translational_limit(true) / limit, std::sqrt(3.0) / 2.0, 1e-12);
}

TEST(SpinMode, EffectiveInertiaIsTheContactStiffnessSum) {
  // every grain of the chain: S = 2 k_t l^2 (two contacts), I_eff = I + dt^2 S / c
  const double dt = 2.0 * kChain.spin_limit();
  Engine e = LatticeEngine(kChain, dt, {.stable_rotation = true});
  const EngineState& s = e.state();
  ASSERT_EQ(s.inv_inertia_eff.size(), 8u);
  const double S = 2.0 * kChain.k_t() * kChain.lever() * kChain.lever();
  for (double inv : s.inv_inertia_eff) {
    EXPECT_NEAR(inv * (kChain.inertia() + dt * dt * S / kSpinSafety), 1.0, 1e-6);
    // the grain's spin takes less than c of the budget 4, whatever dt
    EXPECT_LT(dt * dt * S * inv, kSpinSafety);
  }
  // the explicit update keeps no effective inertia
  EXPECT_TRUE(LatticeEngine(kChain, dt, {}).state().inv_inertia_eff.empty());
}

TEST(SpinMode, RestartContinuesTheStableRotationBitForBit) {
  // the restart carries 1 / I_eff of the last force evaluation, which the first half kick after it uses
  const double dt = 1.1 * kChain.spin_limit();
  Engine a = LatticeEngine(kChain, dt, {.stable_rotation = true});
  for (int k = 0; k < 300; ++k) a.Step();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("gouge_spin_" + std::to_string(::getpid()) + ".restart")).string();
  RunProgress progress;
  progress.scene_hash = 42;
  WriteRestart(path, a.state(), progress);
  EngineState restored;
  RunProgress read;
  ReadRestart(path, 42, restored, read);
  std::filesystem::remove(path);
  ASSERT_TRUE(restored.inv_inertia_eff == a.state().inv_inertia_eff);
  Engine b(a.scene(), std::move(restored));
  for (int k = 0; k < 300; ++k) {
    a.Step();
    b.Step();
  }
  EXPECT_TRUE(a.state().particles.w == b.state().particles.w);
  EXPECT_TRUE(a.state().particles.x == b.state().particles.x);
  EXPECT_TRUE(a.state().list.history() == b.state().list.history());
}

// Spin of grain 0 after time t_end (about a sixth of the mode's period), relative to the initial spin.
double SpinAt(double dt, double t_end, bool stable) {
  Engine e = LatticeEngine(kChain, dt, {.stable_rotation = stable});
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int k = 0; k < steps; ++k) e.Step();
  return e.state().particles.w(2, 0) / kW0;
}

TEST(SpinMode, StableRotationTendsToTheExplicitOneAtSecondOrder) {
  // I_eff / I = 1 + (omega0 dt)^2 / (2 c) for this mode: the frequency is lowered by (omega0 dt)^2 / 2
  // (Verlet's own error raises it by (omega0 dt)^2 / 24), so the two differ at second order in dt
  const double omega0 = 2.0 / kChain.spin_limit();
  const double t_end = 1.0 / omega0;
  const double exact = std::cos(omega0 * t_end);
  std::vector<double> diff, err_explicit, err_stable;
  for (double f : {0.1, 0.05, 0.025, 0.0125}) {
    const double dt = t_end / std::round(t_end / (f * kChain.spin_limit()));
    const double a = SpinAt(dt, t_end, false), b = SpinAt(dt, t_end, true);
    diff.push_back(std::abs(a - b));
    err_explicit.push_back(std::abs(a - exact));
    err_stable.push_back(std::abs(b - exact));
  }
  for (std::size_t k = 1; k < diff.size(); ++k) {
    const double order = std::log2(diff[k - 1] / diff[k]);
    const double order_stable = std::log2(err_stable[k - 1] / err_stable[k]);
    std::printf("difference %.4g -> %.4g (order %.3f); stable error %.4g -> %.4g (order %.3f); explicit error %.4g\n",
                diff[k - 1], diff[k], order, err_stable[k - 1], err_stable[k], order_stable, err_explicit[k]);
    RecordProperty("difference_order_" + std::to_string(k), std::to_string(order));
    RecordProperty("stable_error_order_" + std::to_string(k), std::to_string(order_stable));
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 2.2);
    EXPECT_GT(order_stable, 1.8);
    EXPECT_LT(order_stable, 2.2);
  }
  EXPECT_LT(diff.back(), 1e-3) << "at 0.0125 of the spin limit the two agree to 0.1 % of the initial spin";
  RecordProperty("explicit_error_finest", std::to_string(err_explicit.back()));
  RecordProperty("stable_error_finest", std::to_string(err_stable.back()));
}

}  // namespace
}  // namespace gouge::dem
