// The batched pair loop (dem/contact/contact_batch.h) gives the one-contact loop's numbers
// bit for bit, for every registered contact law: the same sheared layer is run with the one-contact
// loop (GOUGE_KERNEL_ISA=scalar), the batches' x86-64 baseline copy (=baseline), their AVX2 copy
// (=avx2, where the CPU has AVX2), the copy the CPU picks (AVX-512 where it has AVX-512F, compiled
// without contraction into FMA), its two-pass pair scan (GOUGE_PAIR_SCAN=two-pass, the scan of thread
// blocks larger than the L2 cache) and the batches on two threads, and the states must be equal to the
// last bit (positions, velocities, spins, forces, torques, springs, dissipation, plate work).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include "dem/scene.h"
#include "dem/servo.h"
#include "packed_fixture.h"
#include "scene_fixture.h"

namespace gouge::dem {
namespace {

std::string TinyText() {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// The tiny scene with the given effects; rolling: 0 none, 1 spring, 2 spring + explicit dashpot,
/// 3 spring + stable dashpot, 4 spring + implicit dashpot.
std::string SceneText(bool damping, bool tangential, int rolling) {
  using testing::Replace;
  std::string t = TinyText();
  if (damping) {
    t = Replace(t, "normal_damping = false", "normal_damping = true");
    t = Replace(t, "\nfriction = 0.5\n", "\nfriction = 0.5\nrestitution = 0.6\n");
  }
  if (!tangential) {
    t = Replace(t, "tangential_friction = true", "tangential_friction = false");
    t = Replace(t, "\nfriction = 0.5\n", "\n");
  }
  if (rolling == 0) {
    t = Replace(t, "rolling_resistance = true", "rolling_resistance = false");
    t = Replace(t, "rolling_friction = 0.5", "");
  }
  if (rolling <= 1) {
    t = Replace(t, "rolling_damping = true", "rolling_damping = false");
    t = Replace(t, "rolling_damping = 0.5", "");
  }
  if (rolling == 3) t = Replace(t, "dt_rayleigh_fraction = 0.2", "dt_rayleigh_fraction = 0.2\nrolling_dashpot = \"stable\"");
  if (rolling == 4) t = Replace(t, "dt_rayleigh_fraction = 0.2", "dt_rayleigh_fraction = 0.2\nrolling_dashpot = \"implicit\"");
  return t;
}

/// The tiny scene (spring + explicit dashpot, history of 6), compacted.
EngineState Packed() {
  return testing::PackedByRun(ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml"), "contact_batch");
}

/// Shears as the first shear stage does, `steps` steps; a recording step every 150 (the scalar law).
/// isa, scan: GOUGE_KERNEL_ISA and GOUGE_PAIR_SCAN for the engine's kernel, or null for the default.
EngineState Shear(const Scene& scene, const EngineState& start, const char* isa, int threads, int steps,
                  const char* scan = nullptr) {
  auto set = [](const char* name, const char* value) {
    if (value != nullptr) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  };
  set("GOUGE_KERNEL_ISA", isa);
  set("GOUGE_PAIR_SCAN", scan);
  Engine e(scene, start);
  ::unsetenv("GOUGE_KERNEL_ISA");
  ::unsetenv("GOUGE_PAIR_SCAN");
  e.set_threads(threads);
  // the global rebuild test: the steps must cross rebuilds (the history carried over them), which
  // the cell-local test would space out past the window
  e.set_local_rebuild_test(false);
  const StageSpec& st = scene.stages[1];
  Servo servo(scene.servo_gain, scene.servo_max_velocity, scene.servo_integral_time, scene.dt);
  servo.set_target(st.normal_stress * scene.lx * scene.lz);
  EngineState& s = e.state();
  s.bottom.velocity = Eigen::Vector3d(st.velocity, 0.0, 0.0);
  for (int k = 1; k <= steps; ++k) {
    StepRecord rec;
    e.Step(k % 150 == 0 ? &rec : nullptr);
    s.top.velocity.y() = servo.Velocity(s.top.force.y(), s.servo_integral);
  }
  return s;
}

void ExpectSame(const EngineState& a, const EngineState& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(a.particles.x == b.particles.x);
  EXPECT_TRUE(a.particles.v == b.particles.v);
  EXPECT_TRUE(a.particles.w == b.particles.w);
  EXPECT_TRUE(a.particles.f == b.particles.f);
  EXPECT_TRUE(a.particles.t == b.particles.t);
  EXPECT_TRUE(a.list.history() == b.list.history());
  EXPECT_TRUE(a.plate_slots.history == b.plate_slots.history);
  EXPECT_EQ(a.top.base_y, b.top.base_y);
  EXPECT_EQ(a.plate_work, b.plate_work);
  EXPECT_EQ(a.dissipation.sliding, b.dissipation.sliding);
  EXPECT_EQ(a.dissipation.rolling_plastic, b.dissipation.rolling_plastic);
  EXPECT_EQ(a.dissipation.rolling_viscous, b.dissipation.rolling_viscous);
  EXPECT_EQ(a.dissipation.normal_viscous, b.dissipation.normal_viscous);
  EXPECT_EQ(a.dissipation.tangential_viscous, b.dissipation.tangential_viscous);
}

TEST(ContactBatch, EveryRegisteredLawGivesTheOneContactLoopsNumbersBitForBit) {
  // with friction and rolling the first rebuild of the shear comes after 400-600 steps (the tiny
  // layer packed with the cell-local rebuild test, sheared with the global one)
  constexpr int kSteps = 800;
  const EngineState packed = Packed();
  ASSERT_EQ(packed.list.history_size(), 6);
  int laws = 0;
  for (const bool damping : {false, true}) {
    for (const bool tangential : {false, true}) {
      for (int rolling = 0; rolling <= 4; ++rolling) {
        if (damping && !tangential && rolling > 0) continue;  // not a registered combination
        const Scene scene = ParseSceneText(SceneText(damping, tangential, rolling), "tiny-variant");
        EngineState start = packed;
        WidenHistory(start, 6, (tangential ? 3 : 0) + (rolling == 4 ? 7 : rolling > 0 ? 3 : 0));
        const std::string name = Engine(scene, start).kernel().Name();
        const EngineState scalar = Shear(scene, start, "scalar", 1, kSteps);
        ExpectSame(scalar, Shear(scene, start, "baseline", 1, kSteps), name + ", baseline batches");
        ExpectSame(scalar, Shear(scene, start, "avx2", 1, kSteps), name + ", AVX2 batches");
        ExpectSame(scalar, Shear(scene, start, nullptr, 1, kSteps), name + ", the CPU's batches");
        ExpectSame(scalar, Shear(scene, start, nullptr, 2, kSteps), name + ", batches on 2 threads");
        ExpectSame(scalar, Shear(scene, start, nullptr, 1, kSteps, "two-pass"), name + ", two-pass scan");
        ExpectSame(scalar, Shear(scene, start, nullptr, 2, kSteps, "two-pass"), name + ", two-pass scan, 2 threads");
        ExpectSame(scalar, Shear(scene, start, "baseline", 1, kSteps, "two-pass"), name + ", two-pass scan, baseline");
        // the runs did something the law notices
        EXPECT_GT(scalar.list.builds(), start.list.builds()) << name;
        EXPECT_TRUE(!tangential || scalar.dissipation.sliding > 0.0) << name;
        EXPECT_TRUE(!damping || scalar.dissipation.normal_viscous > 0.0) << name;
        EXPECT_TRUE(rolling == 0 || scalar.dissipation.rolling_plastic > 0.0) << name;
        EXPECT_TRUE(rolling <= 1 || scalar.dissipation.rolling_viscous > 0.0) << name;
        ++laws;
      }
    }
  }
  EXPECT_EQ(laws, 16);  // every row of kernel_registry.cpp without the stable rotation
}

}  // namespace
}  // namespace gouge::dem
