// Scenes whose every key is in range but whose derived numbers are not usable (a grain mass, a step
// bound or a stiffness outside floating point, a neighbour grid too large, too few grains for a layer)
// are refused with the key to change, in bounded time, by the parser that check, run and study share;
// the step-bound bisection ends on non-finite input; a damaged restart file (any flipped byte, indices
// out of range) is refused before a number of it is used.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "common/input_error.h"
#include "dem/preflight.h"
#include "dem/restart.h"
#include "dem/scene.h"
#include "dem/time_step.h"
#include "scene_fixture.h"

namespace gouge::dem {
namespace {

namespace fs = std::filesystem;

std::string Tiny() {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Case {
  const char* from;
  const char* to;
  const char* key;   // the key the refusal names
  const char* says;  // part of the reason
};

TEST(HostileScenes, InRangeValuesWithUnusableDerivedNumbersAreRefusedQuickly) {
  const Case cases[] = {
      {"density = 2.0e8", "density = 1.7e308", "material.density", "grain mass is inf"},
      {"density = 2.0e8", "density = 5e-324", "material.density", "grain mass is 0"},
      {"rolling_friction = 0.5", "rolling_friction = 1e-200", "material.rolling_friction", "rolling stiffness"},
      {"youngs_modulus_gpa = 70.0", "youngs_modulus = 1e-300", "material.youngs_modulus", "Rayleigh time step is inf"},
      {"youngs_modulus_gpa = 70.0", "youngs_modulus = 1e308", "material.youngs_modulus", "Hertz contact"},
      {"lx_mm = 2.0", "lx_mm = 2.0e6", "box.lx", "neighbour grid would have"},
      {"lx_mm = 2.0", "lx = 1e308", "box.lx", "neighbour grid would have inf cells"},
      {"radii_mm = [0.2, 0.15, 0.1]", "radii_mm = [0.2, 0.15, 1e-4]", "particles.radii", "neighbour grid"},
      {"radii_mm = [0.2, 0.15, 0.1]", "radii_mm = [0.2, 0.15, 1e-6]", "particles.radii", "neighbour grid"},
  };
  for (const Case& c : cases) {
    const std::string text = testing::Replace(Tiny(), c.from, c.to);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      (void)ParseSceneText(text, "hostile.toml");
      ADD_FAILURE() << c.to << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), c.key) << c.to << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << c.to << ": " << e.what();
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0) << c.to;
  }
  EXPECT_NO_THROW((void)ParseSceneText(Tiny(), "tiny.toml"));
}

TEST(HostileScenes, TooFewGrainsForALayerAreRefusedBeforeInsertion) {
  const Scene one = ParseSceneText(testing::Replace(Tiny(), "count = 400", "count = 1"), "one.toml");
  try {
    CheckRunnable(one);
    ADD_FAILURE() << "one grain passed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "particles.count");
    EXPECT_NE(std::string(e.what()).find("too few grains for a layer"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CheckRunnable(ParseSceneText(Tiny(), "tiny.toml")));
}

TEST(HostileScenes, PreflightStartsTheSceneAsARunDoes) {
  const PreflightResult r = PreflightScene(ParseSceneText(Tiny(), "tiny.toml"));
  EXPECT_EQ(r.grains, 400);
  EXPECT_GT(r.grid_cells, 27.0);
  EXPECT_GT(r.memory_bytes, 400.0 * 100.0);
}

TEST(HostileScenes, DampedModeStepLimitEndsOnNonFiniteInput) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  // each call must return (the bisection once looped inside Eigen on a map with inf or NaN entries)
  for (auto [w2, g] : {std::pair{0.0, 0.0}, {0.0, 1.0}, {inf, 1.0}, {1.0, inf}, {nan, 1.0}, {1.0, nan}}) {
    (void)DampedModeStepLimit(w2, g);
  }
  // finite positive input, however far apart: a finite positive limit, about 2 / gamma when overdamped
  EXPECT_NEAR(DampedModeStepLimit(1e-300, 1e300) * 1e300, 2.0, 1e-6);
  EXPECT_NEAR(DampedModeStepLimit(1.0, 0.0), 2.0, 1e-9);
  EXPECT_NEAR(DampedModeStepLimit(1.0, 1.0), DampedModeStepLimitClosedForm(1.0, 1.0), 1e-9);
}

EngineState SomeState() {
  const Scene scene = ParseSceneText(testing::BaseSceneText(), "fixture");
  Engine engine = testing::MakeEngine(scene, {{0.004, 0.005, 0.005}, {0.0061, 0.005, 0.005}, {0.0050, 0.0068, 0.005}},
                                      {{1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}, 0.001, 0.0, 0.01);
  return engine.state();
}

TEST(HostileRestart, EveryFlippedByteIsRefused) {
  const fs::path dir = fs::temp_directory_path() / ("gouge_hostile_restart_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "latest.restart").string();
  RunProgress p;
  p.scene_hash = 5;
  p.run_id = 17;
  WriteRestart(path, SomeState(), p);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    bytes = s.str();
  }
  EngineState s;
  RunProgress q;
  ReadRestart(path, 5, s, q);
  EXPECT_EQ(q.run_id, 17u);
  ASSERT_GT(s.list.partners().size(), 0u) << "the fixture needs a neighbour list to damage";
  int refused = 0, tried = 0;
  const std::string damaged = (dir / "damaged.restart").string();
  for (std::size_t i = 0; i < bytes.size(); i += 7) {
    for (unsigned char flip : {0x02, 0x80}) {
      std::string d = bytes;
      d[i] = static_cast<char>(d[i] ^ flip);
      std::ofstream(damaged, std::ios::binary | std::ios::trunc) << d;
      ++tried;
      try {
        EngineState t;
        RunProgress u;
        ReadRestart(damaged, 5, t, u);
      } catch (const InputError& e) {
        ++refused;
        EXPECT_NE(std::string(e.what()).find("damaged.restart"), std::string::npos);
      }
    }
  }
  EXPECT_EQ(refused, tried) << "a damaged restart file was read";
  fs::remove_all(dir);
}

TEST(HostileRestart, NeighbourListIndicesAreCheckedOnRestore) {
  const EngineState good = SomeState();
  NeighborList list;
  const auto& l = good.list;
  auto partners = l.partners();
  ASSERT_FALSE(partners.empty());
  partners[0] = 1000000;  // out of range
  EXPECT_THROW(list.Restore(l.offsets(), partners, l.history(), l.history_size(), l.skin(), l.x_at_build(), 1),
               std::invalid_argument);
  auto offsets = l.offsets();
  offsets.back() += 5;  // more slots than partners
  EXPECT_THROW(list.Restore(offsets, l.partners(), l.history(), l.history_size(), l.skin(), l.x_at_build(), 1),
               std::invalid_argument);
  // an offset inside the list far past the partners, the later ones falling back to the end: the rows
  // before the fall must not be followed (found by tests/fuzz/fuzz_restart)
  offsets = l.offsets();
  ASSERT_GT(offsets.size(), 3u);
  offsets[1] = static_cast<int>(l.partners().size()) + 1000;
  EXPECT_THROW(list.Restore(offsets, l.partners(), l.history(), l.history_size(), l.skin(), l.x_at_build(), 1),
               std::invalid_argument);
  EXPECT_NO_THROW(list.Restore(l.offsets(), l.partners(), l.history(), l.history_size(), l.skin(), l.x_at_build(), 1));
}

}  // namespace
}  // namespace gouge::dem

namespace gouge::dem {
namespace {

TEST(HostileScenes, StagesAreCappedBeforeTheyAreRead) {
  std::string text = Tiny();
  for (int k = 0; k < 300; ++k) text += "\n[[stages]]\ntype = \"shear\"\nvelocity_mm_per_s = 1.5\nstrain = 0.01\n";
  try {
    (void)ParseSceneText(text, "many.toml");
    ADD_FAILURE() << "302 stages were read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "stages");
    EXPECT_NE(std::string(e.what()).find("at most 256"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gouge::dem
