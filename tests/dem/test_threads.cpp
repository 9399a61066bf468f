// The speed promises that are about results, not time:
//  - the threaded force loop gives the one-thread trajectory bit for bit (and the same dissipation
//    ledger and plate work), on a compacted layer sheared with the servo, recording steps included;
//  - a scene without rolling resistance gives the trajectory of the rolling kernel forced on with
//    mu_r = 0 ("only the effects a scene calls for": the none part is the zero of the real one).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>

#include "dem/scene.h"
#include "dem/servo.h"
#include "packed_fixture.h"
#include "scene_fixture.h"

namespace gouge::dem {
namespace {

/// The tiny scene (400 grains), compacted once per scene text.
EngineState Packed(const Scene& scene, const std::string& tag) { return testing::PackedByRun(scene, "threads_" + tag); }

/// Shears `e` for `steps` steps as the first shear stage does; every `record_every` steps a recording
/// step. plain_runs: the steps between them as runs of StepPlain (the run loop's and the bench's way),
/// else one Step() each.
void Shear(Engine& e, int steps, int record_every, bool plain_runs = false) {
  const Scene& scene = e.scene();
  const StageSpec& st = scene.stages[1];
  Servo servo(scene.servo_gain, scene.servo_max_velocity, scene.servo_integral_time, scene.dt);
  servo.set_target(st.normal_stress * scene.lx * scene.lz);
  EngineState& s = e.state();
  s.bottom.velocity = Eigen::Vector3d(st.velocity, 0.0, 0.0);
  auto servo_step = [&] { s.top.velocity.y() = servo.Velocity(s.top.force.y(), s.servo_integral); };
  for (int k = 0; k < steps;) {
    if (plain_runs && k % record_every != 0) {
      e.StepPlain([&] {
        servo_step();
        return ++k < steps && k % record_every != 0;
      });
      continue;
    }
    StepRecord rec;
    e.Step(k % record_every == 0 ? &rec : nullptr);
    servo_step();
    ++k;
  }
}

std::string TinyText() {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// One thread and three threads from the same packed state: the same trajectory, bit for bit.
void ExpectThreadedIsBitIdentical(const Scene& scene, const EngineState& packed) {
  ASSERT_GT(packed.list.partners().size(), 0u);
  Engine one(scene, packed), three(scene, packed);
  one.set_threads(1);
  three.set_threads(3);  // more threads than cores, uneven blocks: still the same sums
  Shear(one, 3000, 250);
  Shear(three, 3000, 250, true);
  const auto& a = one.state();
  const auto& b = three.state();
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.servo_integral, b.servo_integral);
  EXPECT_GT(a.list.builds(), packed.list.builds());  // the run crossed neighbour rebuilds
  EXPECT_TRUE(a.particles.x == b.particles.x);
  EXPECT_TRUE(a.particles.v == b.particles.v);
  EXPECT_TRUE(a.particles.w == b.particles.w);
  EXPECT_TRUE(a.particles.f == b.particles.f);
  EXPECT_TRUE(a.particles.t == b.particles.t);
  EXPECT_TRUE(a.list.history() == b.list.history());
  EXPECT_TRUE(a.plate_slots.history == b.plate_slots.history);
  EXPECT_TRUE(a.inv_inertia_eff == b.inv_inertia_eff);
  EXPECT_TRUE(a.inv_mass_eff == b.inv_mass_eff);
  EXPECT_EQ(a.top.base_y, b.top.base_y);
  EXPECT_EQ(a.plate_work, b.plate_work);
  EXPECT_EQ(a.dissipation.sliding, b.dissipation.sliding);
  EXPECT_EQ(a.dissipation.rolling_plastic, b.dissipation.rolling_plastic);
  EXPECT_EQ(a.dissipation.rolling_viscous, b.dissipation.rolling_viscous);
  EXPECT_GT(a.dissipation.sliding, 0.0);
}

// StepPlain runs as many steps as next() asks for, one at least, on one thread or a team; an exception
// from next() comes out of it after the step it closed, and the engine steps on from there as if the
// steps had been taken one by one.
TEST(Threads, PlainStepsStopWhereNextSaysAndCarryItsException) {
  const Scene scene = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  const EngineState packed = Packed(scene, "dashpot");
  Engine reference(scene, packed);
  reference.set_threads(1);
  for (int k = 0; k < 60; ++k) reference.Step();
  for (int threads : {1, 2}) {
    Engine e(scene, packed);
    e.set_threads(threads);
    int calls = 0;
    e.StepPlain([&] { return ++calls < 25; });
    EXPECT_EQ(calls, 25);
    EXPECT_EQ(e.state().step, packed.step + 25);
    e.StepPlain([] { return false; });  // one step, even if next() wants none after it
    EXPECT_EQ(e.state().step, packed.step + 26);
    calls = 0;
    EXPECT_THROW(e.StepPlain([&]() -> bool {
      if (++calls == 4) throw std::runtime_error("from next()");
      return true;
    }),
                 std::runtime_error);
    EXPECT_EQ(e.state().step, packed.step + 30);
    for (int k = 0; k < 30; ++k) e.Step();
    EXPECT_TRUE(e.state().particles.x == reference.state().particles.x) << threads << " thread(s)";
    EXPECT_TRUE(e.state().particles.w == reference.state().particles.w) << threads << " thread(s)";
    EXPECT_EQ(e.state().top.force, reference.state().top.force) << threads << " thread(s)";
  }
}

// How many grains have an effective inertia (1 / I_eff or 1 / m_eff, from the restart) above the plain
// one; none may have less.
int Augmented(const std::vector<double>& inv_eff, const std::vector<double>& inv_plain) {
  EXPECT_EQ(inv_eff.size(), inv_plain.size());
  int augmented = 0;
  for (std::size_t i = 0; i < std::min(inv_eff.size(), inv_plain.size()); ++i) {
    EXPECT_LE(inv_eff[i], inv_plain[i]);
    augmented += inv_eff[i] < inv_plain[i] ? 1 : 0;
  }
  return augmented;
}

TEST(Threads, ThreadedRunIsBitIdenticalToOneThread) {
  const Scene scene = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  ExpectThreadedIsBitIdentical(scene, Packed(scene, "dashpot"));
}

TEST(Threads, ThreadedRunIsBitIdenticalToOneThreadWithTheStableRotation) {
  // time.rotation = "stable": the per-grain stiffness sums S_i (and so 1 / I_eff) are summed in the
  // one-thread order too; at 0.6 Rayleigh, above the explicit spin limit, so that S_i matters
  const std::string text = testing::Replace(TinyText(), "dt_rayleigh_fraction = 0.2",
                                            "dt_rayleigh_fraction = 0.6\nrotation = \"stable\"\n"
                                            "rolling_dashpot = \"stable\"");
  const Scene scene = ParseSceneText(text, "tiny-stable-rotation");
  ASSERT_EQ(scene.rotation_scheme, RotationScheme::kStable);
  const EngineState packed = Packed(scene, "rotation");
  ExpectThreadedIsBitIdentical(scene, packed);
  // the restart carried 1 / I_eff of the last force evaluation; grains in contact have a larger I_eff
  EXPECT_GT(Augmented(packed.inv_inertia_eff, packed.particles.inv_inertia), 100);
}

TEST(Threads, ThreadedRunIsBitIdenticalToOneThreadWithTheImplicitDashpot) {
  // time.rolling_dashpot = "implicit": the spin solve runs on one thread after the team's passes, over
  // the records in list order; at 0.6 Rayleigh, above the explicit dashpot limit
  const std::string text = testing::Replace(TinyText(), "dt_rayleigh_fraction = 0.2",
                                            "dt_rayleigh_fraction = 0.6\nrolling_dashpot = \"implicit\"");
  const Scene scene = ParseSceneText(text, "tiny-implicit-dashpot");
  ASSERT_EQ(scene.rolling_dashpot_scheme, RollingDashpotScheme::kImplicit);
  ExpectThreadedIsBitIdentical(scene, Packed(scene, "implicit"));
}

TEST(Threads, ThreadedRunIsBitIdenticalToOneThreadWithTheStableTranslation) {
  // time.translation = "stable": the per-grain translational stiffness sums are summed in the
  // one-thread order too; at 0.9 Rayleigh, above the translational estimate
  const std::string text = testing::Replace(TinyText(), "dt_rayleigh_fraction = 0.2",
                                            "dt_rayleigh_fraction = 0.9\nrotation = \"stable\"\n"
                                            "translation = \"stable\"");
  const Scene scene = ParseSceneText(text, "tiny-stable-translation");
  ASSERT_EQ(scene.translation_scheme, TranslationScheme::kStable);
  const EngineState packed = Packed(scene, "translation");
  ExpectThreadedIsBitIdentical(scene, packed);
  EXPECT_GT(Augmented(packed.inv_mass_eff, packed.particles.inv_m), 100);
}

TEST(Threads, ResortedGrainsKeepTheirIdsAndSnapshotsListThemInIdOrder) {
  const Scene scene = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  const EngineState packed = Packed(scene, "resort");
  Engine e(scene, packed);
  ASSERT_TRUE(e.reorder());
  Shear(e, 1500, 1000000);
  const EngineState& s = e.state();
  ASSERT_GT(s.list.builds(), packed.list.builds());
  // the engine keeps the grains in cell order, not in id order
  int moved = 0;
  for (int i = 0; i < s.particles.size(); ++i) moved += s.particles.id[i] != i ? 1 : 0;
  EXPECT_GT(moved, 0);
  // partners of a row are near in memory: mean index gap well below a random order's n/3
  double gap = 0.0;
  for (int i = 0; i < s.particles.size(); ++i) {
    for (int k = s.list.offsets()[i]; k < s.list.offsets()[i + 1]; ++k) gap += s.list.partners()[k] - i;
  }
  gap /= static_cast<double>(s.list.partners().size());
  EXPECT_LT(gap, s.particles.size() / 6.0);
  ContactSnapshot contacts;
  StepRecord rec;
  rec.contacts = &contacts;
  e.Step(&rec);
  const Snapshot snap = e.MakeSnapshot(1, 0.0, std::move(contacts));
  const EngineState& t = e.state();
  ASSERT_EQ(snap.particles.size(), static_cast<std::size_t>(t.particles.size()));
  for (int k = 0; k < t.particles.size(); ++k) ASSERT_EQ(snap.particles.id[k], k);
  for (int i = 0; i < t.particles.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(t.particles.id[i]);
    ASSERT_TRUE(snap.particles.x.col(k) == t.particles.x.col(i));
    ASSERT_EQ(snap.particles.radius[k], t.particles.r[i]);
  }
  // contacts name grains in the snapshot's order: the branch vector joins p to q
  int pairs = 0;
  for (std::size_t c = 0; c < snap.contacts.p.size(); ++c) {
    if (snap.contacts.q[c] < 0) continue;
    const Eigen::Vector3d xp = snap.particles.x.col(snap.contacts.p[c]), xq = snap.particles.x.col(snap.contacts.q[c]);
    const Eigen::Vector3d d(PeriodicBox::MinImage(xq.x() - xp.x(), t.box.lx), xq.y() - xp.y(),
                            PeriodicBox::MinImage(xq.z() - xp.z(), t.box.lz));
    EXPECT_LT((d - snap.contacts.branch.col(static_cast<Eigen::Index>(c))).norm(), 1e-12);
    ++pairs;
  }
  EXPECT_GT(pairs, 100);
}

TEST(Threads, NoRollingEqualsRollingKernelWithZeroMuR) {
  std::string text = TinyText();
  text = testing::Replace(text, "rolling_resistance = true", "rolling_resistance = false");
  text = testing::Replace(text, "rolling_damping = true", "rolling_damping = false");
  text = testing::Replace(text, "rolling_friction = 0.5", "");
  text = testing::Replace(text, "rolling_damping = 0.5", "");
  const Scene scene = ParseSceneText(text, "tiny-norolling");
  ASSERT_FALSE(scene.effects.rolling_resistance);
  ASSERT_EQ(scene.material.rolling_friction, 0.0);
  const EngineState packed = Packed(scene, "norolling");
  Engine plain(scene, packed);
  EngineState wide = packed;
  const int h = packed.list.history_size();
  WidenHistory(wide, h, 6);
  Engine forced(scene, std::move(wide), MakeForcedRollingKernel);
  ASSERT_EQ(plain.kernel().Name(), "hertz+mindlin");
  ASSERT_EQ(forced.kernel().HistorySize(), 6);
  Shear(plain, 3000, 250);
  Shear(forced, 3000, 250);
  const auto& a = plain.state().particles;
  const auto& b = forced.state().particles;
  // to round-off (in practice bit for bit: the rolling terms are exact zeros)
  const double scale_x = a.x.cwiseAbs().maxCoeff(), scale_v = a.v.cwiseAbs().maxCoeff(),
               scale_w = a.w.cwiseAbs().maxCoeff();
  EXPECT_LE((a.x - b.x).cwiseAbs().maxCoeff(), 1e-12 * scale_x);
  EXPECT_LE((a.v - b.v).cwiseAbs().maxCoeff(), 1e-9 * scale_v);
  EXPECT_LE((a.w - b.w).cwiseAbs().maxCoeff(), 1e-9 * scale_w);
  EXPECT_GT(scale_w, 0.0);
  // the rolling springs stayed at zero
  const auto& hist = forced.state().list.history();
  for (std::size_t c = 0; c + 6 <= hist.size(); c += 6) {
    for (int k = 3; k < 6; ++k) ASSERT_EQ(hist[c + k], 0.0);
  }
  EXPECT_EQ(forced.state().dissipation.rolling_plastic, 0.0);
}

}  // namespace
}  // namespace gouge::dem
