// Two-grain collisions against closed forms: Hertz contact duration, elastic rebound, restitution,
// momentum conservation; a loaded tangential spring carried across rebuilds and the periodic boundary.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/effective.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::MakeEngine;
using testing::Replace;

constexpr double kR = 1e-3;  // m, as in the fixture scene

struct Collision {
  double duration = 0.0;
  double v_out_1 = 0.0, v_out_2 = 0.0;  // x-velocities after the collision
  double momentum_error = 0.0;          // relative
};

Collision Collide(const Scene& s, double v) {
  const double gap = 2e-6;
  Engine e = MakeEngine(s, {Eigen::Vector3d(5e-3 - kR - gap, 5e-3, 5e-3), Eigen::Vector3d(5e-3 + kR + gap, 5e-3, 5e-3)},
                        {Eigen::Vector3d(v, 0, 0), Eigen::Vector3d(-v, 0, 0)}, kR, 0.0, 0.05);
  const auto& p = e.state().particles;
  const double p0 = p.m[0] * p.v(0, 0) + p.m[1] * p.v(0, 1);
  const double scale = p.m[0] * v;
  Collision c;
  bool touched = false;
  double max_momentum_error = 0.0;
  for (int k = 0; k < 2000000; ++k) {
    e.Step();
    const double dist = std::abs(PeriodicBox::MinImage(p.x(0, 1) - p.x(0, 0), s.lx));
    if (dist < 2 * kR) {
      touched = true;
      c.duration += s.dt;
    } else if (touched) {
      break;
    }
    max_momentum_error = std::max(max_momentum_error, std::abs(p.m[0] * p.v(0, 0) + p.m[1] * p.v(0, 1) - p0) / scale);
  }
  c.v_out_1 = p.v(0, 0);
  c.v_out_2 = p.v(0, 1);
  c.momentum_error = max_momentum_error;
  return c;
}

double HertzDuration(const Scene& s, double v_rel) {
  const double y_star = EffectiveYoungs(s.material.youngs_modulus, s.material.poisson_ratio);
  const double m = s.material.density * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double m_eff = 0.5 * m, r_eff = 0.5 * kR;
  const double delta_max = std::pow(15.0 * m_eff * v_rel * v_rel / (16.0 * y_star * std::sqrt(r_eff)), 0.4);
  return 2.9432751843 * delta_max / v_rel;  // 2 * integral_0^1 dx / sqrt(1 - x^(5/2))
}

TEST(Collision, HertzDurationElasticReboundAndMomentum) {
  const Scene s = ParseSceneText(Replace(BaseSceneText(), "dt = 1.0e-8", "dt = 5.0e-9"), "t.toml");
  const double v = 0.1;
  const Collision c = Collide(s, v);
  const double t_c = HertzDuration(s, 2 * v);
  EXPECT_NEAR(c.duration, t_c, 0.01 * t_c) << "steps in contact: " << c.duration / s.dt;
  EXPECT_NEAR(c.v_out_1, -v, 1e-4 * v);  // e = 1: exit speed equals entry speed
  EXPECT_NEAR(c.v_out_2, v, 1e-4 * v);
  EXPECT_LT(c.momentum_error, 1e-12);
}

TEST(Collision, HertzDurationScalesWithSpeedToTheMinusOneFifth) {
  const Scene s = ParseSceneText(Replace(BaseSceneText(), "dt = 1.0e-8", "dt = 5.0e-9"), "t.toml");
  const double t1 = Collide(s, 0.05).duration, t2 = Collide(s, 0.4).duration;
  EXPECT_NEAR(t1 / t2, std::pow(8.0, 0.2), 0.02 * std::pow(8.0, 0.2));
}

TEST(Collision, RestitutionMatchesE) {
  for (double e : {0.9, 0.7, 0.5}) {
    std::string text = Replace(BaseSceneText(), "normal_damping = false", "normal_damping = true");
    text = Replace(text, "friction = 0.5", "friction = 0.5\nrestitution = " + std::to_string(e));
    text = Replace(text, "dt = 1.0e-8", "dt = 5.0e-9");
    const Scene s = ParseSceneText(text, "t.toml");
    const double v = 0.1;
    const Collision c = Collide(s, v);
    const double measured = (c.v_out_2 - c.v_out_1) / (2 * v);
    // the Hertz viscoelastic law of LIGGGHTS gives e to within about 2 % at moderate damping
    EXPECT_NEAR(measured, e, 0.02 * e) << "e = " << e;
    EXPECT_LT(c.momentum_error, 1e-12);
  }
}

TEST(Collision, LoadedTangentialSpringSurvivesRebuildsAndThePeriodicBoundary) {
  // A touching pair with a preloaded tangential spring, once at rest and once translating fast along
  // x across the periodic boundary (with many list rebuilds on the way). Galilean invariance: the
  // spring must evolve identically in both runs, which it can only if the history follows the pair.
  // The upper grain (listed second) leads by a hundredth of a radius, so it crosses the boundary first,
  // into the first cell along x: the re-sort then puts it first, and the pair's history must change
  // frame with its row (NeighborList::Build). (z = 6 mm: clear of the cells' faces at 5 and 7.5 mm,
  // where the spring's push along z would decide the order instead.)
  std::string text = Replace(BaseSceneText(), "dt = 1.0e-8", "dt = 1.0e-9");
  text = Replace(text, "roughness = \"flat\"", "roughness = \"flat\"\n\n[neighbor]\nskin = 1.0e-5");
  const Scene s = ParseSceneText(text, "t.toml");
  const double overlap = 1e-8, x0 = s.lx - 2e-5, lead = 1e-2 * kR;
  const double rise = std::sqrt((2 * kR - overlap) * (2 * kR - overlap) - lead * lead);
  auto run = [&](const Eigen::Vector3d& u, int* crossings, std::int64_t* builds, int* reversals) {
    Engine e = MakeEngine(s, {Eigen::Vector3d(x0, 5e-3, 6e-3), Eigen::Vector3d(x0 + lead, 5e-3 + rise, 6e-3)},
                          {u, u}, kR, 0.0, 0.05);
    // the global rebuild test, which rebuilds as the pair crosses the box: the cell-local one sees a
    // lone listed pair that nothing can meet and rebuilds only once a grain moved the skin
    e.set_local_rebuild_test(false);
    auto& st = e.state();
    EXPECT_EQ(st.list.partners().size(), 1u);
    // xi along x and z, below the Coulomb cap, in the frame of the grain listed first
    const double sign = st.particles.id[0] == 0 ? 1.0 : -1.0;
    st.list.history()[0] = sign * 1e-9;
    st.list.history()[2] = sign * 0.5e-9;
    StepRecord rec;
    *reversals = 0;
    for (int k = 0; k < 2000; ++k) {
      const std::int64_t first = st.particles.id[0];
      e.Step(k == 1999 ? &rec : nullptr);
      *reversals += st.particles.id[0] != first ? 1 : 0;
    }
    EXPECT_EQ(rec.particle_contacts, 1);
    EXPECT_EQ(rec.sliding, 0);
    *crossings = st.particles.image_x[st.particles.id[0] == 0 ? 0 : 1];
    *builds = st.list.builds();
    const double back = st.particles.id[0] == 0 ? 1.0 : -1.0;  // to grain 0's frame
    return Eigen::Vector3d(back * st.list.history()[0], back * st.list.history()[1], back * st.list.history()[2]);
  };
  int crossings_rest = 0, crossings_moving = 0, reversals_rest = 0, reversals_moving = 0;
  std::int64_t builds_rest = 0, builds_moving = 0;
  const Eigen::Vector3d at_rest = run(Eigen::Vector3d::Zero(), &crossings_rest, &builds_rest, &reversals_rest);
  const Eigen::Vector3d moving =
      run(Eigen::Vector3d(20.0, 0.0, 0.0), &crossings_moving, &builds_moving, &reversals_moving);
  EXPECT_EQ(crossings_rest, 0);
  EXPECT_EQ(crossings_moving, 1);
  EXPECT_GT(builds_moving, builds_rest + 5);
  EXPECT_EQ(reversals_rest, 0);
  EXPECT_GE(reversals_moving, 1);
  EXPECT_GT(at_rest.norm(), 0.5e-9);  // the spring is still loaded
  EXPECT_NEAR((moving - at_rest).norm(), 0.0, 1e-6 * at_rest.norm());
}

}  // namespace
}  // namespace gouge::dem
