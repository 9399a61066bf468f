// The stable translation update (time.translation = "stable", dem/spin_inertia.h,
// docs/theory/time-integration.md, "The stable translation"):
// each grain's velocity moves with m_eff = m + dt^2 S_t / c_t, S_t its contacts' translational stiffness
// sum. On a periodic chain (Z = 2) and a periodic square layer (Z = 4) of equal grains the alternating
// ("checkerboard") x velocity is an exact translational mode, m x'' = -2 Z k x, so TranslationalStepLimit
// is the exact limit of the explicit velocity update there, which the stable rotation leaves in place.
// The stable translation must stay bounded above it (1.1 ... 10 x), and its m_eff must be the stiffness
// sum of its contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "dem/contact/effective.h"
#include "dem/restart.h"
#include "dem/run.h"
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

TEST(StableTranslation, ExplicitVelocityUpdateGrowsAboveTheTranslationalLimitAndTheStableOneStaysBounded) {
  for (const Lattice& l : {kChain, kSquare}) {
    const double limit = l.translational_limit();
    char name[8];
    std::snprintf(name, sizeof name, "z%d", static_cast<int>(l.z()));
    const std::string tag = name;
    const Growth below = RunLattice(l, 0.97 * limit, 2000, {.stable_rotation = true, .seed_translation = true});
    const Growth above = RunLattice(l, 1.03 * limit, 2000, {.stable_rotation = true, .seed_translation = true});
    std::printf("%s: translational limit %.4g s; explicit translation growth %.3g at 0.97, %.3g at 1.03\n",
                tag.c_str(), limit, below.translation, above.translation);
    RecordProperty(tag + "_explicit_growth_at_0_97", std::to_string(below.translation));
    RecordProperty(tag + "_explicit_growth_at_1_03", std::to_string(above.translation));
    EXPECT_LT(below.translation, 1.01) << tag << ": the explicit update is bounded below the limit";
    EXPECT_GT(above.translation, 10.0) << tag << ": and grows above it";
    for (double f : {1.03, 1.1, 1.5, 3.0, 10.0}) {
      const Growth st = RunLattice(l, f * limit, 2000, {true, true, true});
      std::printf("%s at %.2f x the translational limit: stable translation growth %.4g (spin %.4g)\n", tag.c_str(),
                  f, st.translation, st.spin);
      char key[48];
      std::snprintf(key, sizeof key, "%s_stable_growth_at_%g", tag.c_str(), f);
      RecordProperty(key, std::to_string(st.translation));
      EXPECT_LT(st.translation, 1.01) << tag << ": stable translation at " << f << " x the limit";
      EXPECT_LT(st.spin, 1.01) << tag << ": and the spins with it";
    }
  }
}

TEST(StableTranslation, EffectiveMassIsTheContactStiffnessSum) {
  // every grain of the chain: S_t = 2 (k_n + k_t) (two contacts), m_eff = m + dt^2 S_t / c_t
  for (double f : {0.5, 3.0}) {
    const double dt = f * kChain.translational_limit();
    Engine e = LatticeEngine(kChain, dt, {true, true, true});
    const EngineState& s = e.state();
    ASSERT_EQ(s.inv_mass_eff.size(), 8u);
    const double S = kChain.stiffness_sum();
    for (double inv : s.inv_mass_eff) {
      EXPECT_NEAR(inv * (kChain.mass() + dt * dt * S / kTranslationSafety), 1.0, 1e-6);
      // the grain's translation takes less than c_t of the budget 4, whatever dt
      EXPECT_LT(dt * dt * S * inv, kTranslationSafety);
      EXPECT_LT(inv, 1.0 / kChain.mass());
    }
  }
  // the explicit rotation's kernels keep no effective mass
  EXPECT_TRUE(LatticeEngine(kChain, kChain.translational_limit(), {.seed_translation = true}).state().inv_mass_eff.empty());
}

TEST(StableTranslation, ExplicitTranslationWithTheStableRotationKeepsThePhysicalMass) {
  // the stable-rotation kernels sum the translational stiffness and fill inv_mass_eff only for
  // time.translation = "stable" (a term the scene does not enable is not computed). In the chain the x velocities feel only the normal springs (the spins' tangential forces
  // are along y), so with the explicit translation they are those of the explicit rotation, bit for bit,
  // and the stable translation's differ
  const double dt = 0.5 * kChain.translational_limit();
  Engine a = LatticeEngine(kChain, dt, {.stable_rotation = true, .seed_translation = true}), b = LatticeEngine(kChain, dt, {true, true, true}),
         c = LatticeEngine(kChain, dt, {.seed_translation = true});
  EXPECT_TRUE(a.state().inv_mass_eff.empty());
  ASSERT_FALSE(b.state().inv_mass_eff.empty());
  for (int k = 0; k < 200; ++k) {
    a.Step();
    b.Step();
    c.Step();
  }
  EXPECT_TRUE(a.state().particles.v.row(0) == c.state().particles.v.row(0));
  EXPECT_TRUE(a.state().particles.x.row(0) == c.state().particles.x.row(0));
  EXPECT_FALSE(a.state().particles.v.row(0) == b.state().particles.v.row(0));
  EXPECT_GT(std::abs(a.state().particles.v(0, 0) - b.state().particles.v(0, 0)), 1e-3 * kV0);
}

TEST(StableTranslation, RestartContinuesTheStableTranslationBitForBit) {
  // the restart (version 4) carries 1 / m_eff of the last force evaluation, which the first half kick uses
  const double dt = 1.5 * kChain.translational_limit();
  Engine a = LatticeEngine(kChain, dt, {true, true, true});
  for (int k = 0; k < 300; ++k) a.Step();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("gouge_trans_" + std::to_string(::getpid()) + ".restart")).string();
  RunProgress progress;
  progress.scene_hash = 42;
  WriteRestart(path, a.state(), progress);
  EngineState restored;
  RunProgress read;
  ReadRestart(path, 42, restored, read);
  std::filesystem::remove(path);
  ASSERT_EQ(restored.inv_mass_eff.size(), 8u);
  ASSERT_TRUE(restored.inv_mass_eff == a.state().inv_mass_eff);
  Engine b(a.scene(), std::move(restored));
  for (int k = 0; k < 300; ++k) {
    a.Step();
    b.Step();
  }
  EXPECT_TRUE(a.state().particles.v == b.state().particles.v);
  EXPECT_TRUE(a.state().particles.x == b.state().particles.x);
  EXPECT_TRUE(a.state().inv_mass_eff == b.state().inv_mass_eff);
}

TEST(StableTranslation, RestartOfTheFormerVersionIsRefusedWithTheVersionMessage) {
  // version 3 files have no inv_mass_eff: refused as version 2 files were when version 3 came
  Engine a = LatticeEngine(kChain, kChain.translational_limit(), {true, true, true});
  const std::string path =
      (std::filesystem::temp_directory_path() / ("gouge_trans_v3_" + std::to_string(::getpid()) + ".restart")).string();
  RunProgress progress;
  progress.scene_hash = 42;
  WriteRestart(path, a.state(), progress);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);  // after the 8-byte magic: the uint32 version
    const std::uint32_t old_version = 3;
    f.write(reinterpret_cast<const char*>(&old_version), sizeof old_version);
  }
  EngineState s;
  RunProgress read;
  try {
    ReadRestart(path, 42, s, read);
    ADD_FAILURE() << "read a version 3 restart";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("version 3, this gouge reads 5"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(StableTranslation, CheckReportsNoTranslationalLimitAndTheMassAdded) {
  const double dt = 3.0 * kChain.translational_limit();
  const Scene stable = LatticeEngine(kChain, dt, {true, true, true}).scene();
  const std::string text = DescribeScene(stable);
  EXPECT_NE(text.find("translational contact modes: stable translation (time.translation = \"stable\"), step "
                      "limit: none"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("mass added: m_eff / m = "), std::string::npos) << text;
  EXPECT_EQ(text.find("WARNING: the time step exceeds the translational"), std::string::npos) << text;
  const StepBounds b = ComputeStepBounds(stable);
  EXPECT_TRUE(b.translation_stable);
  EXPECT_GT(b.expected_mass_ratio, 1.0);
  const Scene explicit_translation = LatticeEngine(kChain, dt, {.stable_rotation = true, .seed_translation = true}).scene();
  EXPECT_FALSE(ComputeStepBounds(explicit_translation).translation_stable);
  EXPECT_EQ(DescribeScene(explicit_translation).find("stable translation"), std::string::npos);
}

TEST(StableTranslation, RunSummaryReportsTheMassAddedAndTheLedgerBooksTheMassScalingWork) {
  // tiny.toml at 0.9 Rayleigh with both stable updates, 4000 steps of its compression (insertion
  // collisions included): the summary gives m_eff / m and the mass-scaling work; the time series'
  // energy_residual is the plate work minus the kinetic (physical mass), elastic and dissipated energy
  // and minus the mass-scaling work
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  std::stringstream text;
  text << in.rdbuf();
  const Scene scene = ParseSceneText(Replace(text.str(), "dt_rayleigh_fraction = 0.2",
                                             "dt_rayleigh_fraction = 0.9\nrotation = \"stable\"\n"
                                             "translation = \"stable\""),
                                     "tiny-stable-translation.toml");
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("gouge_trans_run_" + std::to_string(::getpid()));
  RunOptions o;
  o.out_dir = dir.string();
  o.force = true;
  o.progress = false;
  o.max_steps = 4000;
  o.handle_signals = false;
  const RunSummary summary = RunScene(scene, o);
  std::ifstream st(dir / "summary.txt");
  std::stringstream written;
  written << st.rdbuf();
  // the time series' last row, by column name
  std::ifstream ts(dir / "timeseries.csv");
  std::string header, line, last;
  std::getline(ts, header);
  while (std::getline(ts, line)) {
    if (!line.empty()) last = line;
  }
  std::filesystem::remove_all(dir);
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ',')) out.push_back(cell);
    return out;
  };
  const std::vector<std::string> names = split(header), values = split(last);
  ASSERT_EQ(names.size(), values.size());
  auto col = [&](const std::string& name) {
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (names[k] == name) return std::stod(values[k]);
    }
    ADD_FAILURE() << "no column " << name;
    return 0.0;
  };
  double held = col("ke_translational") + col("ke_rotational") + col("elastic_energy");
  for (const char* d : {"dissipated_sliding", "dissipated_rolling_plastic", "dissipated_rolling_viscous",
                        "dissipated_normal_viscous", "dissipated_tangential_viscous"}) {
    held += col(d);
  }
  const double unbooked = col("plate_work") - held - col("energy_residual");
  EXPECT_NEAR(unbooked, summary.mass_scaling_work, 1e-6 * std::abs(col("plate_work")))
      << "the residual books the mass-scaling work (the summary's is the last row's)";
  std::printf("largest m_eff / m %.3g, mean %.3g at the end (largest %.3g), mass-scaling work %.3g J of %.3g J plate "
              "work, largest |energy_residual_rel| %.3g\n",
              summary.mass_ratio_max, summary.mass_ratio_mean_end, summary.mass_ratio_mean_max,
              summary.mass_scaling_work, summary.plate_work_end, summary.max_abs_drift);
  RecordProperty("mass_ratio_max", std::to_string(summary.mass_ratio_max));
  RecordProperty("mass_ratio_mean_end", std::to_string(summary.mass_ratio_mean_end));
  EXPECT_GT(summary.mass_ratio_max, 2.0) << "stiffly held grains at 0.9 Rayleigh";
  EXPECT_GE(summary.mass_ratio_mean_max, summary.mass_ratio_mean_end);
  EXPECT_GE(summary.mass_ratio_mean_end, 1.0);
  EXPECT_LT(summary.mass_ratio_mean_end, summary.mass_ratio_max);
  EXPECT_NE(summary.mass_scaling_work, 0.0);
  EXPECT_TRUE(std::isfinite(summary.max_abs_drift));
  EXPECT_NE(written.str().find("stable translation (per-grain density scaling): largest m_eff / m"), std::string::npos)
      << written.str();
  // an explicit scene's summary has no such line
  RunSummary plain;
  EXPECT_EQ(FormatSummary(scene, plain).find("stable translation"), std::string::npos);
}

}  // namespace
}  // namespace gouge::dem
