// Pair sets for the neighbour-list tests: what brute force finds and what a list holds, both as
// (i, j) with i < j.
#pragma once

#include <set>
#include <utility>

#include "dem/neighbor_list.h"
#include "dem/particles.h"

namespace gouge::dem::testing {

/// Pairs whose centres are closer than r_i + r_j + extra (minimum image in x and z), by brute force.
inline std::set<std::pair<int, int>> PairsCloserThan(const Particles& p, const PeriodicBox& box, double extra) {
  std::set<std::pair<int, int>> out;
  for (int i = 0; i < p.size(); ++i) {
    for (int j = i + 1; j < p.size(); ++j) {
      const double dx = PeriodicBox::MinImage(p.x(0, j) - p.x(0, i), box.lx);
      const double dy = p.x(1, j) - p.x(1, i);
      const double dz = PeriodicBox::MinImage(p.x(2, j) - p.x(2, i), box.lz);
      const double reach = p.r[i] + p.r[j] + extra;
      if (dx * dx + dy * dy + dz * dz < reach * reach) out.insert({i, j});
    }
  }
  return out;
}

/// The pairs a neighbour list holds.
inline std::set<std::pair<int, int>> ListedPairs(const NeighborList& l) {
  std::set<std::pair<int, int>> out;
  for (int i = 0; i + 1 < static_cast<int>(l.offsets().size()); ++i) {
    for (int s = l.offsets()[i]; s < l.offsets()[i + 1]; ++s) out.insert({i, l.partners()[s]});
  }
  return out;
}

}  // namespace gouge::dem::testing
