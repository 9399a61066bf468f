// Sawtooth plate geometry: facet contacts along the facet normal, tip contacts from the ridge edge,
// two facets in a valley, and a pattern that is seamless across the periodic boundary.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dem/plates.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

struct Hit {
  int feature;
  Eigen::Vector3d n;
  double dist;
};

std::vector<Hit> Hits(const PlateSurface& s, double x, double y, double base, double offset, double r) {
  std::vector<Hit> out;
  s.ForEachNear(x, y, base, offset, r, [&](int f, const Eigen::Vector3d& n, double d) { out.push_back({f, n, d}); });
  return out;
}

constexpr double kLx = 4e-3, kW = 4e-3 / 7;
const double kH = kW * std::sqrt(3.0) / 2;

TEST(Plates, SphereOnAFacetIsPushedAlongTheFacetNormal) {
  PlateSurface bottom(Roughness::kSawtooth, kLx, kW, kH, true);
  // the ascending facet of the first tooth runs from (0, 0) to (w/2, h); its outward normal
  const Eigen::Vector2d t(kW / 2, kH), nrm = Eigen::Vector2d(-kH, kW / 2).normalized();
  const double r = 1e-4, gap = 0.9e-4;
  const Eigen::Vector2d foot = 0.5 * t, c = foot + gap * nrm;
  const auto hits = Hits(bottom, c.x(), c.y(), 0.0, 0.0, r);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].dist, gap, 1e-15);
  EXPECT_NEAR(hits[0].n.x(), -nrm.x(), 1e-12);  // from the centre towards the plate
  EXPECT_NEAR(hits[0].n.y(), -nrm.y(), 1e-12);
  EXPECT_EQ(hits[0].n.z(), 0.0);
}

TEST(Plates, SphereOverARidgeTouchesTheEdge) {
  PlateSurface bottom(Roughness::kSawtooth, kLx, kW, kH, true);
  const double r = 1e-4;
  // straight above the first tip at (w/2, h), closer than r: inside the tip's normal wedge
  const auto hits = Hits(bottom, kW / 2 + 1e-6, kH + 0.8e-4, 0.0, 0.0, r);
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_GE(hits[0].feature, 14);  // tips are numbered after the 2 x 7 facets
  EXPECT_NEAR(hits[0].dist, std::hypot(1e-6, 0.8e-4), 1e-15);
  EXPECT_NEAR(hits[0].n.y(), -0.8e-4 / std::hypot(1e-6, 0.8e-4), 1e-12);
}

TEST(Plates, SphereInAValleyTouchesBothFacets) {
  PlateSurface bottom(Roughness::kSawtooth, kLx, kW, kH, true);
  const double r = 1e-4;
  const auto hits = Hits(bottom, kW, 0.9e-4 / std::sin(M_PI / 6), 0.0, 0.0, r);  // valley at x = w
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].dist, hits[1].dist, 1e-15);
  EXPECT_NEAR(hits[0].n.x(), -hits[1].n.x(), 1e-12);
}

TEST(Plates, PatternIsSeamlessAcrossThePeriodicBoundary) {
  PlateSurface bottom(Roughness::kSawtooth, kLx, kW, kH, true);
  const double r = 1e-4;
  for (double y : {0.3e-4, 0.7e-4, kH + 0.5e-4}) {
    for (double x : {-0.5e-4, 0.0, 0.4e-4}) {
      auto a = Hits(bottom, x, y, 0.0, 0.0, r);
      auto b = Hits(bottom, x + kLx, y, 0.0, 0.0, r);  // the same point one period on
      auto c = Hits(bottom, x + 3e-4, y, 0.0, 3e-4, r);  // the plate moved by 0.3 mm, so did the grain
      ASSERT_EQ(a.size(), b.size());
      ASSERT_EQ(a.size(), c.size());
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].feature, b[k].feature);
        EXPECT_NEAR(a[k].dist, b[k].dist, 1e-14);
        EXPECT_NEAR(a[k].dist, c[k].dist, 1e-14);
        EXPECT_NEAR((a[k].n - b[k].n).norm(), 0.0, 1e-9);
      }
    }
  }
}

TEST(Plates, TopPlateMirrorsTheBottomPlate) {
  PlateSurface bottom(Roughness::kSawtooth, kLx, kW, kH, true);
  PlateSurface top(Roughness::kSawtooth, kLx, kW, kH, false);
  const double base = 3e-3, r = 1e-4;
  const Eigen::Vector2d c = 0.3 * Eigen::Vector2d(kW / 2, kH) + 0.9e-4 * Eigen::Vector2d(-kH, kW / 2).normalized();
  const auto a = Hits(bottom, c.x(), c.y(), 0.0, 0.0, r);
  const auto b = Hits(top, c.x(), base - c.y(), base, 0.0, r);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  EXPECT_NEAR(a[0].dist, b[0].dist, 1e-15);
  EXPECT_NEAR(a[0].n.y(), -b[0].n.y(), 1e-12);
  EXPECT_NEAR(top.MeanHeight(base), base - kH / 2, 1e-18);
  EXPECT_NEAR(bottom.TipHeight(0.0), kH, 1e-18);
}

TEST(Plates, EngineForceOnAGrainOnAFacetIsHertzAlongTheNormal) {
  const std::string text = testing::Replace(
      testing::Replace(testing::BaseSceneText(), "roughness = \"flat\"", "roughness = \"sawtooth\""),
      "lx = 0.01", "lx = 0.01\n");
  Scene s = ParseSceneText(text, "t.toml");
  const double w = s.tooth_width, h = s.tooth_height, r = 1e-3;
  const Eigen::Vector2d t(w / 2, h), nrm = Eigen::Vector2d(-h, w / 2).normalized();
  const double overlap = 2e-7;
  const Eigen::Vector2d c = 0.8 * t + (r - overlap) * nrm;  // high on the facet, clear of the valley and the tip
  Engine e = testing::MakeEngine(s, {Eigen::Vector3d(c.x(), c.y(), 0.005)}, {Eigen::Vector3d::Zero()}, r, 0.0, 0.05);
  const Eigen::Vector3d f = e.state().particles.f.col(0);
  const double y_star = 70e9 / (2 * 0.91);
  const double expected = 4.0 / 3.0 * y_star * std::sqrt(r) * std::pow(overlap, 1.5);
  EXPECT_NEAR(f.norm(), expected, 1e-9 * expected);
  EXPECT_NEAR(f.x() / f.norm(), nrm.x(), 1e-9);
  EXPECT_NEAR(f.y() / f.norm(), nrm.y(), 1e-9);
  EXPECT_NEAR(e.state().bottom.force.norm(), expected, 1e-9 * expected);  // reaction on the plate
}

}  // namespace
}  // namespace gouge::dem
