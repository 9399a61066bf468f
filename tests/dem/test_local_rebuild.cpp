// The cell-local rebuild test (NeighborList::CloseGrainsMayHaveMet, Engine::NeedsRebuild):
//  - two fast grains far apart, whose displacements sum past the skin, cannot meet: no rebuild;
//  - two grains 1 or 2 cells apart (also across the periodic boundary) that approach head-on ask for
//    a rebuild before they touch; a restored list decides as the built one;
//  - a grain far from both plates whose displacement and the top plate's sum past the skin does not
//    ask for a rebuild; a grain outside the plates' lists that closes its gap to a plate does;
//  - a sheared layer (data/scenes/tiny.toml) never has a touching pair missing from the list, against
//    a brute-force all-pairs search after every step, nor a grain that may reach a plate missing from
//    the plates' list, and rebuilds less often than with the global test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dem/engine.h"
#include "dem/insertion.h"
#include "dem/neighbor_list.h"
#include "dem/scene.h"
#include "dem/servo.h"
#include "tests/dem/packed_fixture.h"
#include "tests/dem/pair_sets.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

// A loose random gas of grains of radius 1e-4 (cells of 2e-4 + skin), away from the two test grains.
Particles Gas(const PeriodicBox& box, double height, int n) {
  Random rng(5);
  Particles p;
  p.Resize(n);
  for (int i = 0; i < n; ++i) {
    p.x.col(i) = Eigen::Vector3d(rng.Uniform() * box.lx, 2e-3 + rng.Uniform() * height, rng.Uniform() * box.lz);
    p.SetGrain(i, 1e-4, 2500.0, 0);
  }
  return p;
}

constexpr double kSkin = 4e-5;
constexpr double kReach = (1.0 - 1e-9) * kSkin;  // as Engine::NeedsRebuild
// Cells of at least 2 r_max + skin = 2.4e-4: this box has 20 x 10 columns of 2.46e-4 x 2.52e-4 (and the
// layers in y are 2.4e-4 high).
constexpr double kCellX = 2.46e-4;
const PeriodicBox kBox{20 * kCellX, 10 * 2.52e-4};

double TwoLargestSum(const NeighborList& l, const Particles& p, double& first, double& second) {
  l.TwoLargestDisplacements(p, kBox, 1, first, second);
  return first + second;
}

TEST(LocalRebuild, FarApartFastGrainsDoNotAskForARebuild) {
  Particles p = Gas(kBox, 1e-3, 300);
  // two grains in cells 10 columns apart (x) and 5 apart (z), same height
  p.x.col(0) = Eigen::Vector3d(0.5e-3, 1e-3, 0.3e-3);
  p.x.col(1) = Eigen::Vector3d(2.9e-3, 1e-3, 1.5e-3);
  NeighborList l;
  l.Build(p, kBox, kSkin, 0);
  // each moves 0.6 skin, towards the other: the global test fails (1.2 skin), the local one not
  p.x(0, 0) += 0.6 * kSkin;
  p.x(0, 1) -= 0.6 * kSkin;
  double first = 0.0, second = 0.0;
  EXPECT_GT(TwoLargestSum(l, p, first, second), kSkin);
  EXPECT_FALSE(l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second));
  // the list is indeed complete
  const auto listed = testing::ListedPairs(l);
  for (const auto& pair : testing::PairsCloserThan(p, kBox, 0.0)) {
    EXPECT_TRUE(listed.count(pair)) << pair.first << " " << pair.second;
  }
  // a third grain in the next cell, 1.5 skin from grain 0 (not listed), moving 0.45 skin: 0.6 + 0.45 >
  // skin, so the pair of cells fails, but the two grains' gap is 1.5 skin: no rebuild
  p.x.col(0) = Eigen::Vector3d(0.5e-3, 1e-3, 0.3e-3);
  p.x.col(1) = Eigen::Vector3d(2.9e-3, 1e-3, 1.5e-3);
  p.x.col(2) = Eigen::Vector3d(0.5e-3 + 2e-4 + 1.5 * kSkin, 1e-3, 0.3e-3);
  p.x.col(3) = Eigen::Vector3d(0.5e-3 - 2e-4 - 0.5 * kSkin, 1e-3, 0.3e-3);  // listed with grain 0
  l.Build(p, kBox, kSkin, 0);
  ASSERT_FALSE(testing::ListedPairs(l).count({0, 2}));
  ASSERT_TRUE(testing::ListedPairs(l).count({0, 3}));
  p.x(0, 0) += 0.6 * kSkin;
  p.x(0, 1) -= 0.6 * kSkin;
  p.x(1, 2) += 0.45 * kSkin;
  TwoLargestSum(l, p, first, second);
  EXPECT_FALSE(l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second));
  // a listed neighbour moving 0.9 skin: no rebuild either (0.6 + 0.9 > skin, but the pair is listed)
  p.x(2, 3) += 0.9 * kSkin;
  TwoLargestSum(l, p, first, second);
  EXPECT_FALSE(l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second));
  // grain 2 at 0.95 skin: 0.6 + 0.95 > its gap of 1.5 skin: rebuild
  p.x(1, 2) += 0.5 * kSkin;
  TwoLargestSum(l, p, first, second);
  EXPECT_TRUE(l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second));
  // back at 0.85 skin it is safe again
  p.x(1, 2) -= 0.1 * kSkin;
  TwoLargestSum(l, p, first, second);
  EXPECT_FALSE(l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second));
  // a single grain that moved the skin can meet a grain that did not move
  p.x(0, 0) += 0.5 * kSkin;
  TwoLargestSum(l, p, first, second);
  EXPECT_TRUE(l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second));
}

// Grains 0 and 1 placed at x0 and x1 (same y and z), just beyond the list's reach, approach head-on in
// steps of skin / 200 each: the test must say rebuild by the step at which their displacements sum to
// their gap, and so before they touch.
void ExpectApproachIsCaught(double x0, double x1, int cells_apart) {
  Particles p = Gas(kBox, 1e-3, 200);
  p.x.col(0) = Eigen::Vector3d(x0, 1e-3, 1.2e-3);
  p.x.col(1) = Eigen::Vector3d(x1, 1e-3, 1.2e-3);
  for (int i : {0, 1}) p.Wrap(i, kBox);
  const int c0 = static_cast<int>(p.x(0, 0) / kCellX), c1 = static_cast<int>(p.x(0, 1) / kCellX);
  const int apart = std::min(std::abs(c1 - c0), 20 - std::abs(c1 - c0));
  ASSERT_EQ(apart, cells_apart) << "cells " << c0 << " and " << c1;
  NeighborList l;
  l.Build(p, kBox, kSkin, 0);
  ASSERT_FALSE(testing::ListedPairs(l).count({0, 1}));
  const double toward = PeriodicBox::MinImage(x1 - x0, kBox.lx) > 0 ? 1.0 : -1.0;
  const double gap = std::abs(PeriodicBox::MinImage(x1 - x0, kBox.lx)) - 2e-4;
  bool asked = false;
  for (int k = 1; k <= 200 && !asked; ++k) {
    p.x(0, 0) = x0 + toward * k * kSkin / 200;
    p.x(0, 1) = x1 - toward * k * kSkin / 200;
    for (int i : {0, 1}) p.Wrap(i, kBox);
    double first = 0.0, second = 0.0;
    TwoLargestSum(l, p, first, second);
    asked = l.CloseGrainsMayHaveMet(p, kBox, kReach, first, second);
    if (!asked && (testing::PairsCloserThan(p, kBox, 0.0).count({0, 1}) || 2 * k * kSkin / 200 >= gap)) {
      // touching while unlisted, or together moved the gap without a rebuild
      ADD_FAILURE() << "no rebuild asked at step " << k << " of the approach";
      return;
    }
  }
  EXPECT_TRUE(asked);
}

TEST(LocalRebuild, GrainsInOneOrAdjacentCellsThatApproachAskForARebuildInTime) {
  const double gap = 2e-4 + 1.001 * kSkin;  // centre distance just beyond the list's reach
  ExpectApproachIsCaught(5 * kCellX + 1e-6, 5 * kCellX + 1e-6 + gap, 0);          // both in cell 5
  ExpectApproachIsCaught(5 * kCellX - 0.5 * gap, 5 * kCellX + 0.5 * gap, 1);      // cells 4 and 5
  ExpectApproachIsCaught(kBox.lx - 0.5 * gap, 0.5 * gap, 1);                      // 19 and 0 (periodic)
}

TEST(LocalRebuild, GrainsTwoCellsApartAreWatched) {
  // a pair two cells apart was at least one cell width apart, which is only just beyond the list's
  // reach: it touches after an approach of a little more than the skin, so the test must watch it
  ExpectApproachIsCaught(5 * kCellX - 1e-7, 6 * kCellX + 1e-7, 2);                // cells 4 and 6
  ExpectApproachIsCaught(1e-7, kBox.lx - kCellX - 1e-7, 2);                       // 0 and 18 (periodic)
}

TEST(LocalRebuild, ARestoredListDecidesAsTheBuiltOne) {
  Particles p = Gas(kBox, 1e-3, 300);
  NeighborList l;
  l.Build(p, kBox, kSkin, 0);
  // every grain jiggles a little, a few move far: the global test fails from scale 1.1 on, the local
  // one only where two of the far movers are close or one moved the skin alone
  Random rng(9);
  for (int i = 0; i < p.size(); ++i) {
    Eigen::Vector3d u(rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5);
    p.x.col(i) += (i % 50 == 7 ? 0.45 : 0.05) * kSkin * u.normalized();
    p.Wrap(i, kBox);
  }
  NeighborList restored;
  restored.Restore(l.offsets(), l.partners(), l.history(), 0, kSkin, l.x_at_build(), l.builds());
  int yes = 0, no = 0, kept = 0;
  for (double scale = 0.5; scale < 2.6; scale += 0.05) {
    Particles q = p;
    for (int i = 0; i < q.size(); ++i) {
      for (int c : {0, 2}) {
        const double l_c = c == 0 ? kBox.lx : kBox.lz;
        q.x(c, i) = l.x_at_build()(c, i) + scale * PeriodicBox::MinImage(p.x(c, i) - l.x_at_build()(c, i), l_c);
      }
      q.x(1, i) = l.x_at_build()(1, i) + scale * (p.x(1, i) - l.x_at_build()(1, i));
      q.Wrap(i, kBox);
    }
    double first = 0.0, second = 0.0;
    TwoLargestSum(l, q, first, second);
    const bool a = l.CloseGrainsMayHaveMet(q, kBox, kReach, first, second);
    EXPECT_EQ(a, restored.CloseGrainsMayHaveMet(q, kBox, kReach, first, second)) << scale;
    (a ? yes : no) += 1;
    if (first + second >= kSkin && !a) ++kept;
  }
  EXPECT_GT(yes, 0);
  EXPECT_GT(kept, 0);  // steps where the global test would have rebuilt
}

// Two grains between the tiny scene's plates, moved by hand between steps (no contacts, no velocity: a
// step keeps them where they are put): A in the middle of the layer, B 1.2 skins above the bottom
// plate's tips (outside its near list, inside the band the plate half of the test looks at).
TEST(LocalRebuild, OnlyGrainsThatCanReachAPlateAskForARebuildWithIt) {
  const Scene scene = ParseSceneFile(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  const double skin = scene.skin, r = 1e-4;
  const double bottom_base = 0.0, top_base = scene.ly;
  const double bottom_tips = PlateSurface(scene.roughness, scene.lx, scene.tooth_width, scene.tooth_height, true)
                                 .TipHeight(bottom_base);
  Particles p;
  p.Resize(2);
  p.x.col(0) = Eigen::Vector3d(0.25 * scene.lx, 0.5 * scene.ly, 0.5 * scene.lz);
  p.x.col(1) = Eigen::Vector3d(0.75 * scene.lx, bottom_tips + r + 1.2 * skin, 0.2 * scene.lz);
  for (int i = 0; i < 2; ++i) p.SetGrain(i, r, 2500.0, 0);
  Engine e(scene, p, bottom_base, top_base);
  e.set_threads(1);
  e.set_reorder(false);
  EngineState& s = e.state();
  ASSERT_TRUE(s.near_plates.empty());
  const Eigen::Matrix3Xd x0 = s.particles.x;
  const std::int64_t built = s.list.builds();
  // the top plate 0.3 skin down, A 0.8 skin sideways: largest displacement + plate = 1.1 skins, which
  // the global form took for a rebuild; B has 1.2 - 0.3 skins left
  auto move = [&](double a, double b) {
    s.particles.x.col(0) = x0.col(0) + Eigen::Vector3d(a * skin, 0.0, 0.0);
    s.particles.x.col(1) = x0.col(1) - Eigen::Vector3d(0.0, b * skin, 0.0);
    s.top.base_y = top_base - 0.3 * skin;
    e.Step();
    return s.list.builds() - built;
  };
  EXPECT_EQ(move(0.8, 0.0), 0);
  EXPECT_EQ(move(0.8, 0.85), 0);  // B: 0.85 + 0.3 < 1.2 (and A and B are far apart: the cells keep too)
  EXPECT_EQ(move(0.8, 0.95), 1);  // B: 0.95 + 0.3 >= 1.2
}

// The tiny layer, twice as long in x (800 grains, 9 cell columns: the 5 x 5 x 5 blocks of the local test
// do not cover the whole grid), compacted once (as test_threads.cpp), then sheared at ten times the
// scene's speed.
EngineState PackedTiny(const Scene& scene) { return testing::PackedByRun(scene, "local_rebuild"); }

void ShearStep(Engine& e, Servo& servo) {
  EngineState& s = e.state();
  e.Step();
  s.top.velocity.y() = servo.Velocity(s.top.force.y(), s.servo_integral);
}

// What the list promises between rebuilds, checked pair by pair over all pairs (brute force):
//  - missing: touching pairs (closer than r_i + r_j) that are not listed (must be none);
//  - unbounded: unlisted pairs whose displacements since the build sum to their gap at the build or more,
//    or to the skin where that gap is smaller (the property the rebuild test guarantees, sharper than
//    touching: a sheared layer rarely closes a whole gap, so a wrong test would seldom miss a contact);
//  - touching and unlisted_near (unlisted pairs whose gap at the build was below 2 skin): that the
//    audit saw something;
//  - plate_unbounded: grains outside near_plates whose displacement and the top plate's since the build
//    reach their gap to the plates' tips then (the plate half's promise); plate_near: grains outside it
//    whose gap then was below 2 skin (the audit saw some).
struct Audit {
  int missing = 0, unbounded = 0, touching = 0, unlisted_near = 0, plate_unbounded = 0, plate_near = 0;
};

void AuditPlates(const Engine& e, const std::vector<double>& d, Audit& a) {
  const EngineState& s = e.state();
  const Eigen::Matrix3Xd& x0 = s.list.x_at_build();
  const double skin = e.scene().skin;
  const double bottom_tips = e.bottom_surface().TipHeight(s.bottom.base_y);
  const double top_tips = e.top_surface().TipHeight(s.top_base_at_build);
  const double plate_moved = std::abs(s.top.base_y - s.top_base_at_build);
  const std::set<int> near(s.near_plates.begin(), s.near_plates.end());
  for (int i = 0; i < s.particles.size(); ++i) {
    if (near.count(i) > 0) continue;
    const double gap = std::min(x0(1, i) - s.particles.r[i] - bottom_tips, top_tips - x0(1, i) - s.particles.r[i]);
    a.plate_near += gap < 2.0 * skin;
    a.plate_unbounded += d[i] + plate_moved >= gap;
  }
}

void AuditList(const Engine& e, Audit& a) {
  const EngineState& s = e.state();
  const double skin = e.scene().skin;
  const Particles& p = s.particles;
  const NeighborList& l = s.list;
  const Eigen::Matrix3Xd& x0 = l.x_at_build();
  const int n = p.size();
  std::vector<double> d(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) d[i] = std::sqrt(l.DisplacementSquared(p, s.box, i));
  auto distance = [&](const Eigen::Matrix3Xd& x, int i, int j) {
    const double dx = PeriodicBox::MinImage(x(0, j) - x(0, i), s.box.lx);
    const double dy = x(1, j) - x(1, i);
    const double dz = PeriodicBox::MinImage(x(2, j) - x(2, i), s.box.lz);
    return std::sqrt(dx * dx + dy * dy + dz * dz);
  };
  for (int i = 0; i < n; ++i) {
    const auto row_begin = l.partners().begin() + l.offsets()[i];
    const auto row_end = l.partners().begin() + l.offsets()[i + 1];
    for (int j = i + 1; j < n; ++j) {
      const bool listed = std::binary_search(row_begin, row_end, j);
      const double contact = p.r[i] + p.r[j];
      const bool touching = distance(p.x, i, j) < contact;
      a.touching += touching;
      if (listed) continue;
      a.missing += touching;
      const double gap = distance(x0, i, j) - contact;
      a.unlisted_near += gap < 2.0 * skin;
      a.unbounded += d[i] + d[j] >= std::max(skin, gap);
    }
  }
  AuditPlates(e, d, a);
}

TEST(LocalRebuild, ShearedLayerNeverMissesATouchingPair) {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  std::string text(std::istreambuf_iterator<char>(in), {});
  text = testing::Replace(testing::Replace(text, "lx_mm = 2.0", "lx_mm = 4.0"), "count = 400", "count = 800");
  const Scene scene = ParseSceneText(text, "tiny-long");
  const EngineState packed = PackedTiny(scene);
  const StageSpec& st = scene.stages[1];
  int builds[2] = {0, 0};
  for (int local = 0; local < 2; ++local) {
    Engine e(scene, packed);
    e.set_threads(1);
    e.set_local_rebuild_test(local == 1);
    Servo servo(scene.servo_gain, scene.servo_max_velocity, scene.servo_integral_time, scene.dt);
    servo.set_target(st.normal_stress * scene.lx * scene.lz);
    e.state().bottom.velocity = Eigen::Vector3d(10.0 * st.velocity, 0.0, 0.0);
    const std::int64_t b0 = e.state().list.builds();
    Audit audit;
    for (int k = 0; k < 1000; ++k) {
      ShearStep(e, servo);
      if (local == 0 && k % 10 != 0) continue;  // the global test is checked elsewhere: sample it
      AuditList(e, audit);
    }
    EXPECT_EQ(audit.missing, 0) << (local ? "local" : "global") << " test";
    EXPECT_EQ(audit.unbounded, 0) << (local ? "local" : "global") << " test";
    EXPECT_GT(audit.touching, 1000);
    EXPECT_GT(audit.unlisted_near, 1000);
    EXPECT_EQ(audit.plate_unbounded, 0) << (local ? "local" : "global") << " test";
    EXPECT_GT(audit.plate_near, 1000);
    builds[local] = static_cast<int>(e.state().list.builds() - b0);
    if (local == 1) {
      // the local test ran, and kept the list in some steps where the global one would have rebuilt
      EXPECT_GT(e.profile().cell_tests, e.profile().builds);
    }
  }
  std::printf("tiny-long, 1,000 steps at 10x the shear speed: %d builds with the global test, %d with the local one\n",
              builds[0], builds[1]);
  EXPECT_GT(builds[0], 5);
  EXPECT_LE(builds[1], builds[0]);
}

}  // namespace
}  // namespace gouge::dem
