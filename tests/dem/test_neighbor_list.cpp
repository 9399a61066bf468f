// The cell-list Verlet list against a brute-force O(N^2) list (as Cabana's tstNeighborList), and the
// history carried over a rebuild and across the periodic boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>
#include <set>
#include <string>
#include <utility>

#include "dem/insertion.h"
#include "dem/neighbor_list.h"
#include "tests/dem/pair_sets.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

Particles RandomGrains(int n, const PeriodicBox& box, double height, std::uint64_t seed) {
  Random rng(seed);
  Particles p;
  p.Resize(n);
  for (int i = 0; i < n; ++i) {
    p.x.col(i) = Eigen::Vector3d(rng.Uniform() * box.lx, rng.Uniform() * height, rng.Uniform() * box.lz);
    p.SetGrain(i, 1e-4 * (1.0 + rng.Uniform()), 2500.0, 0);
  }
  return p;
}

TEST(NeighborList, MatchesBruteForceIncludingPeriodicImages) {
  const PeriodicBox box{3e-3, 2.4e-3};
  const Particles p = RandomGrains(800, box, 2e-3, 11);
  NeighborList l;
  l.Build(p, box, 3e-5, 0);
  const auto expected = testing::PairsCloserThan(p, box, 3e-5);
  EXPECT_EQ(testing::ListedPairs(l), expected);
  // periodic pairs exist in this set, so the minimum image was exercised
  int wrapped = 0;
  for (auto [i, j] : expected) wrapped += std::abs(p.x(0, j) - p.x(0, i)) > 0.5 * box.lx ? 1 : 0;
  EXPECT_GT(wrapped, 0);
}

TEST(NeighborList, AGridTooLargeOrAStateBlownUpIsRefusedBeforeAllocation) {
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(50, box, 2e-3, 3);
  NeighborList l;
  l.Build(p, box, 3e-5, 0);
  ASSERT_TRUE(l.grid_ok());
  EXPECT_TRUE(l.grid_error().empty());
  // one grain flown 1e300 m across the layer: 2e303 cells of 2 r_max + skin across it (7 x 5 in the
  // box), past every int and size_t count
  p.x(1, 7) = 1e300;
  l.Build(p, box, 3e-5, 0);
  EXPECT_FALSE(l.grid_ok());
  EXPECT_NE(l.grid_error().find("the neighbour grid would have 8.219e+304 cells of 0.0004258 m (7 x 2.348e+303 x 5)"),
            std::string::npos)
      << l.grid_error();
  EXPECT_NE(l.grid_error().find("for 50 grains, more than the 1.003e+06 allowed"), std::string::npos) << l.grid_error();
  // a box far wider than the grains asks for as many cells without any grain moving
  p.x(1, 7) = 1e-3;
  l.Build(p, PeriodicBox{3e3, 2.4e3}, 3e-5, 0);
  EXPECT_FALSE(l.grid_ok());
  EXPECT_NE(l.grid_error().find("the neighbour grid would have"), std::string::npos) << l.grid_error();
  // a grain whose position is not finite, or outside the box (neither Wrap nor the engine leaves one)
  p.x(1, 7) = std::nan("");
  l.Build(p, box, 3e-5, 0);
  EXPECT_FALSE(l.grid_ok());
  EXPECT_NE(l.grid_error().find("grain at index 7 is at"), std::string::npos) << l.grid_error();
  p.x(1, 7) = 1e-3;
  p.x(0, 7) = -1.0;
  l.Build(p, box, 3e-5, 0);
  EXPECT_NE(l.grid_error().find("outside the periodic box of 0.003 x 0.0024 m"), std::string::npos) << l.grid_error();
  // and the grid comes back once the state is sound again
  p.x(0, 7) = 1e-3;
  l.Build(p, box, 3e-5, 0);
  EXPECT_TRUE(l.grid_ok());
  EXPECT_TRUE(l.grid_error().empty());
}

TEST(NeighborList, WrapLeavesACoordinateItCannotWrap) {
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(2, box, 2e-3, 3);
  p.x(0, 0) = INFINITY;  // the loops of Wrap would never end on it
  p.x(2, 1) = 1e300;
  p.Wrap(0, box);
  p.Wrap(1, box);
  EXPECT_EQ(p.x(0, 0), INFINITY);
  EXPECT_EQ(p.x(2, 1), 1e300);
  p.x(0, 1) = box.lx + 1e-4;
  p.x(2, 1) = -1e-4;
  p.Wrap(1, box);
  EXPECT_NEAR(p.x(0, 1), 1e-4, 1e-15);
  EXPECT_NEAR(p.x(2, 1), box.lz - 1e-4, 1e-15);
}

TEST(NeighborList, HistoryFollowsThePairAcrossRebuildsAndTheBoundary) {
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(400, box, 2e-3, 5);
  NeighborList l;
  const int hs = 6;
  l.Build(p, box, 3e-5, hs);
  // tag every pair's history with its identity
  auto tag = [](int i, int j, int k) { return i * 1000.0 + j + 0.001 * k; };
  for (int i = 0; i < p.size(); ++i) {
    for (int s = l.offsets()[i]; s < l.offsets()[i + 1]; ++s) {
      for (int k = 0; k < hs; ++k) l.history()[s * hs + k] = tag(i, l.partners()[s], k);
    }
  }
  // translate every grain rigidly by half the box along x: all pairs survive, many cross x = lx
  for (int i = 0; i < p.size(); ++i) {
    p.x(0, i) += 0.5 * box.lx + 1e-6;
    p.Wrap(i, box);
  }
  l.Build(p, box, 3e-5, hs);
  int checked = 0;
  for (int i = 0; i < p.size(); ++i) {
    for (int s = l.offsets()[i]; s < l.offsets()[i + 1]; ++s) {
      for (int k = 0; k < hs; ++k) ASSERT_EQ(l.history()[s * hs + k], tag(i, l.partners()[s], k));
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_EQ(l.builds(), 2);
}

TEST(NeighborList, SpatialOrderIsAPermutationThatGroupsNeighbours) {
  const PeriodicBox box{3e-3, 2.4e-3};
  const Particles p = RandomGrains(600, box, 2e-3, 17);
  std::vector<int> order;
  NeighborList::SpatialOrder(p, box, 3e-5, order);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < p.size(); ++k) ASSERT_EQ(sorted[k], k);
  std::vector<int> again;
  NeighborList::SpatialOrder(p, box, 3e-5, again);
  EXPECT_EQ(order, again);
  // after the re-sort, list partners sit closer in memory than in the random insertion order
  Particles q = p;
  Particles scratch;
  q.Permute(order, scratch);
  NeighborList a, b;
  a.Build(p, box, 3e-5, 0);
  b.Build(q, box, 3e-5, 0);
  auto mean_gap = [](const NeighborList& l) {
    double sum = 0.0;
    for (int i = 0; i + 1 < static_cast<int>(l.offsets().size()); ++i) {
      for (int s = l.offsets()[i]; s < l.offsets()[i + 1]; ++s) sum += l.partners()[s] - i;
    }
    return sum / static_cast<double>(l.partners().size());
  };
  EXPECT_EQ(a.partners().size(), b.partners().size());
  EXPECT_LT(mean_gap(b), 0.5 * mean_gap(a));
  for (int k = 0; k < q.size(); ++k) ASSERT_EQ(q.id[k], order[k]);  // ids travel with the grains
}

// The order cuts the layer in two halves at the median grain, across the axis of the smallest cut
// (the threaded step's two blocks then share only that surface), and orders the grains near the cut in
// bands of one cutoff towards it (lower half) and away from it (upper half).
TEST(NeighborList, SpatialOrderCutsTheLayerInHalvesAcrossItsSmallestSection) {
  const double skin = 3e-5;
  struct Case {
    PeriodicBox box;
    double height;
    int axis;
  };
  // the paper's layer (y cut: one face of 4 x 2.4 mm against two of 4 x 2.7 or 2.4 x 2.7), and a wide
  // one (x cut: two faces of 2.7 x 4.8 mm against one of 16 x 4.8 or two of 16 x 2.7)
  for (const Case& c : {Case{{4e-3, 2.4e-3}, 2.7e-3, 1}, Case{{16e-3, 4.8e-3}, 2.7e-3, 0}}) {
    const Particles p = RandomGrains(3000, c.box, c.height, 29);
    std::vector<int> order;
    NeighborList::SpatialOrder(p, c.box, skin, order);
    const int n = p.size(), half = n / 2;
    const double cutoff = 2.0 * *std::max_element(p.r.begin(), p.r.end()) + skin;
    std::vector<double> at(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) at[k] = p.x(c.axis, order[k]);
    std::vector<double> sorted = at;
    std::nth_element(sorted.begin(), sorted.begin() + half, sorted.end());
    const double median = sorted[half];
    double lower_max = -1.0, upper_min = 1e9;
    for (int k = 0; k < half; ++k) lower_max = std::max(lower_max, at[k]);
    for (int k = half; k < n; ++k) upper_min = std::min(upper_min, at[k]);
    EXPECT_LT(lower_max, median) << "axis " << c.axis;
    EXPECT_EQ(upper_min, median) << "axis " << c.axis;
    // bands: the distance to the cut, in cutoffs (0, 1, 2 = farther), never grows along the lower half
    // and never falls along the upper half
    auto band = [&](int k) { return std::min(2, static_cast<int>(std::abs(at[k] - median) / cutoff)); };
    for (int k = 1; k < half; ++k) ASSERT_LE(band(k), band(k - 1)) << "axis " << c.axis << ", k " << k;
    for (int k = half + 1; k < n; ++k) ASSERT_GE(band(k), band(k - 1)) << "axis " << c.axis << ", k " << k;
    EXPECT_EQ(band(half - 1), 0);
    EXPECT_EQ(band(half), 0);
  }
}

TEST(NeighborList, BuildAfterAReSortFindsEveryPairsHistoryUnderItsOldNames) {
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(400, box, 2e-3, 23);
  NeighborList l;
  const int hs = 3;
  l.Build(p, box, 3e-5, hs);
  // tag every pair's history with the ids of its grains, signed by which of the two is the row: the
  // history is in the row grain's frame (the springs of i on its partner), so a pair whose partner
  // comes first after the re-sort must carry it negated
  auto tag = [](std::int64_t i, std::int64_t j, int k) {
    const double sign = i < j ? 1.0 : -1.0;
    return sign * (static_cast<double>(std::min(i, j)) * 1000.0 + static_cast<double>(std::max(i, j)) + 0.001 * k);
  };
  for (int i = 0; i < p.size(); ++i) {
    for (int s = l.offsets()[i]; s < l.offsets()[i + 1]; ++s) {
      for (int k = 0; k < hs; ++k) l.history()[s * hs + k] = tag(p.id[i], p.id[l.partners()[s]], k);
    }
  }
  const std::size_t pairs = l.partners().size();
  std::vector<int> order;
  NeighborList::SpatialOrder(p, box, 3e-5, order);
  Particles scratch;
  p.Permute(order, scratch);
  l.Build(p, box, 3e-5, hs, &order);
  auto check = [&](const NeighborList& list) {
    int checked = 0;
    for (int i = 0; i < p.size(); ++i) {
      for (int s = list.offsets()[i]; s < list.offsets()[i + 1]; ++s) {
        const int j = list.partners()[s];
        EXPECT_GT(j, i);
        if (s > list.offsets()[i]) {
          EXPECT_GT(j, list.partners()[s - 1]);  // rows stay sorted
        }
        for (int k = 0; k < hs; ++k) EXPECT_EQ(list.history()[s * hs + k], tag(p.id[i], p.id[j], k));
        ++checked;
      }
    }
    return checked;
  };
  EXPECT_EQ(l.partners().size(), pairs);
  EXPECT_EQ(check(l), static_cast<int>(pairs));
  int reversed = 0;  // pairs whose row is now the grain that was the partner
  for (int i = 0; i < p.size(); ++i) {
    for (int s = l.offsets()[i]; s < l.offsets()[i + 1]; ++s) reversed += p.id[i] > p.id[l.partners()[s]] ? 1 : 0;
  }
  EXPECT_GT(reversed, static_cast<int>(pairs) / 10);
  EXPECT_EQ(testing::ListedPairs(l), testing::PairsCloserThan(p, box, 3e-5));
  // a rebuild without a re-sort carries it over unchanged
  l.Build(p, box, 3e-5, hs);
  EXPECT_EQ(check(l), static_cast<int>(pairs));
  // first rows in the new names: the lowest row listing each grain, or the grain itself
  for (int k = 0; k < p.size(); ++k) {
    int lowest = k;
    for (int i = 0; i < k && lowest == k; ++i) {
      for (int sl = l.offsets()[i]; sl < l.offsets()[i + 1]; ++sl) {
        if (l.partners()[sl] == k) lowest = i;
      }
    }
    EXPECT_EQ(l.first_row()[k], lowest) << "grain " << k;
  }
}

TEST(NeighborList, BuildByATeamOfThreadsGivesTheOneThreadListSlotForSlot) {
  // Engine's threaded step calls Build from every thread of its region: rows found in parallel must
  // give the list, history and first rows of the one-thread build exactly, re-sort included
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(900, box, 2e-3, 31);
  const int hs = 3;
  NeighborList one, team;
  one.Build(p, box, 3e-5, hs);
  team.Build(p, box, 3e-5, hs);
  for (std::size_t k = 0; k < one.history().size(); ++k) one.history()[k] = team.history()[k] = 1.0 + static_cast<double>(k);
  Random rng(5);
  for (int i = 0; i < p.size(); ++i) {
    p.x(0, i) = std::fmod(p.x(0, i) + 2e-5 * rng.Uniform() + box.lx, box.lx);
    p.x(1, i) += 2e-5 * (rng.Uniform() - 0.5);
  }
  std::vector<int> order;
  NeighborList::SpatialOrder(p, box, 3e-5, order);
  Particles scratch;
  p.Permute(order, scratch);
  one.Build(p, box, 3e-5, hs, &order);
  for (int threads : {2, 3}) {
    NeighborList t = team;
#pragma omp parallel num_threads(threads)
    t.Build(p, box, 3e-5, hs, &order);
    EXPECT_TRUE(t.grid_ok());
    EXPECT_EQ(t.offsets(), one.offsets()) << threads << " threads";
    EXPECT_EQ(t.partners(), one.partners()) << threads << " threads";
    EXPECT_EQ(t.history(), one.history()) << threads << " threads";
    EXPECT_EQ(t.first_row(), one.first_row()) << threads << " threads";
  }
  EXPECT_EQ(testing::ListedPairs(one), testing::PairsCloserThan(p, box, 3e-5));
}

TEST(NeighborList, ListStaysCompleteWhileTheTwoLargestDisplacementsSumBelowTheSkin) {
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(800, box, 2e-3, 31);
  const double skin = 4e-5;
  NeighborList l;
  l.Build(p, box, skin, 0);
  // every grain moves a random distance, two of them (a pair that approaches head-on) almost half
  // the skin each: first + second stays just below the skin
  Random rng(7);
  for (int i = 0; i < p.size(); ++i) {
    Eigen::Vector3d u(rng.Uniform() - 0.5, rng.Uniform() - 0.5, rng.Uniform() - 0.5);
    p.x.col(i) += 0.2 * skin * u.normalized() * rng.Uniform();
  }
  // a pair near the edge of the list brought into contact by the two largest moves: 0.99 skin apart
  p.x.col(0) = Eigen::Vector3d(1e-3, 1e-3, 1e-3);
  p.x.col(1) = p.x.col(0) + Eigen::Vector3d(p.r[0] + p.r[1] + 0.99 * skin, 0.0, 0.0);
  l.Build(p, box, skin, 0);
  p.x(0, 0) += 0.4995 * skin;
  p.x(0, 1) -= 0.4995 * skin;
  double first = 0.0, second = 0.0;
  l.TwoLargestDisplacements(p, box, 1, first, second);
  EXPECT_NEAR(first, 0.4995 * skin, 1e-15);
  EXPECT_NEAR(second, 0.4995 * skin, 1e-15);
  EXPECT_LT(first + second, skin);
  double t_first = 0.0, t_second = 0.0;
  l.TwoLargestDisplacements(p, box, 3, t_first, t_second);
  EXPECT_EQ(first, t_first);
  EXPECT_EQ(second, t_second);
  EXPECT_LT(first, l.MaxDisplacement(p, box) + 1e-18);
  // every touching pair is in the list
  const auto listed = testing::ListedPairs(l);
  EXPECT_TRUE(testing::PairsCloserThan(p, box, 0.0).count({0, 1}));  // the pair at the edge now touches
  int touching = 0;
  for (auto [i, j] : testing::PairsCloserThan(p, box, 0.0)) {
    EXPECT_TRUE(listed.count({i, j})) << i << " " << j;
    ++touching;
  }
  EXPECT_GT(touching, 0);
}

TEST(NeighborList, RebuildIsRequestedAfterHalfTheSkin) {
  const PeriodicBox box{3e-3, 2.4e-3};
  Particles p = RandomGrains(50, box, 2e-3, 3);
  NeighborList l;
  l.Build(p, box, 4e-5, 0);
  p.x(1, 7) += 1.9e-5;
  EXPECT_FALSE(l.NeedsRebuild(p, box));
  p.x(1, 7) += 0.2e-5;
  EXPECT_TRUE(l.NeedsRebuild(p, box));
}

}  // namespace
}  // namespace gouge::dem
