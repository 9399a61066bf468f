#include "dem/neighbor_list.h"
#include "common/key_schema.h"  // NumberText
#include "dem/scene_checks.h"  // kMaxCellsPerGrain, kMaxCellsFloor

#include <stdexcept>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace gouge::dem {

namespace {
int TeamThread() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
int TeamSize() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}
}  // namespace

// Every thread of a team runs Build (Engine's threaded step), or one thread outside any parallel
// region, where the work-sharing constructs below run with a team of one. The rows are found in
// parallel, each thread over its one contiguous block of grains (schedule(static)) into a buffer of
// its own, then copied into place: the list is the one-thread list, slot for slot.
void NeighborList::Build(const Particles& p, const PeriodicBox& box, double skin, int history_size,
                         const std::vector<int>* old_of_new) {
  const int n = p.size();
#pragma omp single
  {
    carry_ = history_size == history_size_ && static_cast<int>(offsets_.size()) == n + 1 &&
             (old_of_new == nullptr || static_cast<int>(old_of_new->size()) == n);
    skin_ = skin;
    history_size_ = history_size;
    old_offsets_.swap(offsets_);
    old_partners_.swap(partners_);
    old_history_.swap(history_);
    offsets_.assign(n + 1, 0);
    grid_ok_ = BinGrains(p.x, p.r, box);
    cells_current_ = grid_ok_;
    team_rows_.resize(static_cast<std::size_t>(TeamSize()));
  }
  if (!grid_ok_) return;  // the caller throws, outside any parallel region (Engine::RebuildLists)
  std::vector<int>& mine = team_rows_[static_cast<std::size_t>(TeamThread())];
  mine.clear();
  int first = -1;
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (first < 0) first = i;
    const auto row_begin = static_cast<std::ptrdiff_t>(mine.size());
    FindRow(p, box, i, mine);
    // sorted rows make the summation order independent of the cell layout
    std::sort(mine.begin() + row_begin, mine.end());
    offsets_[i + 1] = static_cast<int>(mine.size() - static_cast<std::size_t>(row_begin));  // length for now
  }
#pragma omp single
  {
    for (int i = 0; i < n; ++i) offsets_[i + 1] += offsets_[i];
    partners_.resize(static_cast<std::size_t>(offsets_[n]));
    // Every slot's history is written once below, carried or zeroed. Capacity grows with a margin: a
    // buffer of several MB reallocated to the exact size at each build costs its page faults every time.
    const std::size_t history_doubles = partners_.size() * static_cast<std::size_t>(history_size_);
    if (history_.capacity() < history_doubles) history_.reserve(history_doubles + history_doubles / 8);
    history_.resize(history_doubles);
  }
  if (first >= 0) std::copy(mine.begin(), mine.end(), partners_.begin() + offsets_[first]);
#pragma omp barrier
  const int* order = old_of_new != nullptr ? old_of_new->data() : nullptr;
#pragma omp for schedule(static)
  for (int i = 0; i < n; ++i) CarryRow(i, order);
#pragma omp single
  {
    x_at_build_ = p.x;
    ++builds_;
    FindFirstRows(n);
  }
}

// Grain i's cell from x (the positions of the build: p.x in Build, x_at_build_ in CloseGrainsMayHaveMet,
// which are the same numbers, so both find the same grid and cells).
bool NeighborList::BinGrains(const Eigen::Matrix3Xd& x, const std::vector<double>& r, const PeriodicBox& box) {
  const int n = static_cast<int>(x.cols());
  double r_max = 0.0, y_lo = 0.0, y_hi = 0.0;
  if (n > 0) {
    y_lo = y_hi = x(1, 0);
    for (int i = 0; i < n; ++i) {
      r_max = std::max(r_max, r[i]);
      y_lo = std::min(y_lo, x(1, i));
      y_hi = std::max(y_hi, x(1, i));
    }
  }
  Grid& g = grid_;
  g.cutoff = 2.0 * r_max + skin_;
  // the cell counts in floating point first: a grain flown far off (a run blowing up) or a damaged
  // state would overflow the int counts or ask for billions of cells; the grid may have as many cells
  // as the scene check allows (kMaxCellsPerGrain per grain and kMaxCellsFloor)
  for (int i = 0; i < n; ++i) {
    const bool inside = std::isfinite(x(1, i)) && x(0, i) >= 0.0 && x(0, i) <= box.lx && x(2, i) >= 0.0 &&
                        x(2, i) <= box.lz;
    if (!inside) {
      grid_error_ = ("grain at index " + std::to_string(i) + " is at (" + NumberText(x(0, i), 4) + ", " + NumberText(x(1, i), 4) +
                       ", " + NumberText(x(2, i), 4) + ") m, outside the periodic box of " + NumberText(box.lx, 4) + " x " +
                       NumberText(box.lz, 4) + " m or not finite: the state blew up (a smaller time.dt, a slower servo)");
      return false;
    }
  }
  const double count_x = std::floor(box.lx / g.cutoff), count_z = std::floor(box.lz / g.cutoff);
  const double count_y = std::ceil((y_hi - y_lo) / g.cutoff) + 1.0;
  const double cells = std::max(1.0, count_x) * std::max(1.0, count_y) * std::max(1.0, count_z);
  const double allowed = kMaxCellsPerGrain * n + kMaxCellsFloor;
  if (!(g.cutoff > 0.0) || !(cells <= allowed)) {
    grid_error_ = ("the neighbour grid would have " + NumberText(cells, 4) + " cells of " + NumberText(g.cutoff, 4) + " m (" +
                     NumberText(count_x, 4) + " x " + NumberText(count_y, 4) + " x " + NumberText(count_z, 4) + ") for " + std::to_string(n) +
                     " grains, more than the " + NumberText(allowed, 4) + " allowed: the grains spread over " +
                     NumberText(y_hi - y_lo, 4) + " m across the layer, so the state blew up (a smaller time.dt, a "
                     "slower servo) or the box is far larger than the grains");
    return false;
  }
  grid_error_.clear();
  g.ncx = std::max(1, static_cast<int>(count_x));
  g.ncz = std::max(1, static_cast<int>(count_z));
  if (g.ncx < 3 || g.ncz < 3) return false;
  g.ncy = std::max(1, static_cast<int>(count_y));
  g.csx = box.lx / g.ncx;
  g.csz = box.lz / g.ncz;
  g.y_lo = y_lo;
  const int ncell = g.ncx * g.ncy * g.ncz;
  // counting sort of grains into cells (each cell lists its grains in index order)
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (int i = 0; i < n; ++i) {
    const int cx = std::min(g.ncx - 1, static_cast<int>(x(0, i) / g.csx));
    const int cy = std::min(g.ncy - 1, static_cast<int>((x(1, i) - y_lo) / g.cutoff));
    const int cz = std::min(g.ncz - 1, static_cast<int>(x(2, i) / g.csz));
    cell_of_[i] = (cy * g.ncz + cz) * g.ncx + cx;
    ++cell_start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) sorted_[fill_[cell_of_[i]]++] = i;
  return true;
}

// Row i's partners j > i, appended to `row` in cell order. Two things keep the candidate scan short (it
// is most of a build's cost): a neighbour cell whose largest grain index is <= i holds no partner of
// i's row (after Engine's cell re-sort about half the stencil is such cells), and each stencil cell
// carries its periodic image shift, so the distance needs no minimum-image branches.
void NeighborList::FindRow(const Particles& p, const PeriodicBox& box, int i, std::vector<int>& row) const {
  const Grid& g = grid_;
  const int c = cell_of_[i];
  const int cx = c % g.ncx, cz = (c / g.ncx) % g.ncz, cy = c / (g.ncx * g.ncz);
  const Eigen::Vector3d xi = p.x.col(i);
  const double ri_skin = p.r[i] + skin_;
  for (int dy = -1; dy <= 1; ++dy) {
    const int yy = cy + dy;
    if (yy < 0 || yy >= g.ncy) continue;
    for (int dz = -1; dz <= 1; ++dz) {
      const int z_raw = cz + dz;
      const int zz = z_raw < 0 ? z_raw + g.ncz : (z_raw >= g.ncz ? z_raw - g.ncz : z_raw);
      const double shift_z = z_raw < 0 ? -box.lz : (z_raw >= g.ncz ? box.lz : 0.0);
      for (int dx = -1; dx <= 1; ++dx) {
        const int x_raw = cx + dx;
        const int xx = x_raw < 0 ? x_raw + g.ncx : (x_raw >= g.ncx ? x_raw - g.ncx : x_raw);
        const double shift_x = x_raw < 0 ? -box.lx : (x_raw >= g.ncx ? box.lx : 0.0);
        const int cell = (yy * g.ncz + zz) * g.ncx + xx;
        const int end = cell_start_[cell + 1];
        if (end == cell_start_[cell] || sorted_[end - 1] <= i) continue;
        const double ox = xi.x() - shift_x, oz = xi.z() - shift_z;
        for (int s = cell_start_[cell]; s < end; ++s) {
          const int j = sorted_[s];
          if (j <= i) continue;
          const double ddx = p.x(0, j) - ox;
          const double ddy = p.x(1, j) - xi.y();
          const double ddz = p.x(2, j) - oz;
          const double reach = ri_skin + p.r[j];
          if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach) row.push_back(j);
        }
      }
    }
  }
}

// Row i's history: each pair's from the old list (under its old names if the grains were re-sorted:
// old_of_new), or zero for a new pair.
void NeighborList::CarryRow(int i, const int* order) {
  const std::size_t h = static_cast<std::size_t>(history_size_);
  if (h == 0) return;
  const int oi = order != nullptr ? order[i] : i;
  int o = carry_ ? old_offsets_[oi] : 0;  // merge cursor in the old row (no re-sort: both rows sorted)
  const int o_end = carry_ ? old_offsets_[oi + 1] : 0;
  for (int s = offsets_[i]; s < offsets_[i + 1]; ++s) {
    double* dst = history_.data() + static_cast<std::size_t>(s) * h;
    int found = -1;
    bool reversed = false;  // the partner was the row: the history is in its frame, negated here
    if (carry_ && order == nullptr) {
      const int j = partners_[s];
      while (o < o_end && old_partners_[o] < j) ++o;
      if (o < o_end && old_partners_[o] == j) found = o;
    } else if (carry_) {
      // the pair under its old names sits in the row of the smaller one (a few entries: scan it)
      const int oj = order[partners_[s]];
      const int a = std::min(oi, oj), b = std::max(oi, oj);
      reversed = oj < oi;
      for (int t = old_offsets_[a]; t < old_offsets_[a + 1]; ++t) {
        if (old_partners_[t] == b) {
          found = t;
          break;
        }
      }
    }
    if (found >= 0) {
      const double* src = old_history_.data() + static_cast<std::size_t>(found) * h;
      const double sign = reversed ? -1.0 : 1.0;  // exact either way
      for (std::size_t k = 0; k < h; ++k) dst[k] = sign * src[k];
    } else {
      for (std::size_t k = 0; k < h; ++k) dst[k] = 0.0;
    }
  }
}

void NeighborList::FindFirstRows(int n) {
  first_row_.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) first_row_[k] = k;
  // rows in ascending order: the first row that lists j is the lowest (and j > row always)
  for (int i = 0; i < n; ++i) {
    for (int s = offsets_[i]; s < offsets_[i + 1]; ++s) {
      const int j = partners_[s];
      if (first_row_[j] == j) first_row_[j] = i;
    }
  }
}

namespace {
/// Interleaves the low 21 bits of x, y, z (Morton / Z-order key).
std::uint64_t Spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

void NeighborList::SpatialOrder(const Particles& p, const PeriodicBox& box, double skin, std::vector<int>& order) {
  std::vector<std::uint64_t> keys;
  SpatialOrder(p, box, skin, order, keys);
}

void NeighborList::SpatialOrder(const Particles& p, const PeriodicBox& box, double skin, std::vector<int>& order,
                                std::vector<std::uint64_t>& keys) {
  const int n = p.size();
  order.resize(static_cast<std::size_t>(n));
  if (n == 0) return;
  double r_max = 0.0, y_lo = p.x(1, 0), y_hi = p.x(1, 0);
  for (int i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.r[i]);
    y_lo = std::min(y_lo, p.x(1, i));
    y_hi = std::max(y_hi, p.x(1, i));
  }
  const double cutoff = 2.0 * r_max + skin;
  const int ncx = std::max(1, static_cast<int>(std::floor(box.lx / cutoff)));
  const int ncz = std::max(1, static_cast<int>(std::floor(box.lz / cutoff)));
  const double csx = box.lx / ncx, csz = box.lz / ncz;
  keys.resize(static_cast<std::size_t>(n));
  // The halves: the layer cut in two at the median grain along the axis whose cut is the smallest
  // surface (y: one face lx lz; x and z, periodic: two faces each), the lower half first. Two threads
  // own about one half each (their blocks are contiguous in this order), and what crosses between
  // their cores each step (ghost copies, their sums) grows with the surface between the blocks: a
  // Morton order alone cut the paper's 4 x 2.7 x 2.4 mm layer along z's top bit and the curve's steps,
  // twice the ghost copies of this cut (bench/threads.sh measures the 2-thread step).
  const double ly = y_hi - y_lo;
  const double cut_y = box.lx * box.lz, cut_x = 2.0 * ly * box.lz, cut_z = 2.0 * box.lx * ly;
  const int axis = cut_y <= std::min(cut_x, cut_z) ? 1 : (cut_x <= cut_z ? 0 : 2);
  const double lo = axis == 1 ? y_lo : 0.0;
  auto coordinate = [&](int i) { return std::max(0.0, p.x(axis, i) - lo); };
  // the median by its bits (a double >= 0 sorts as its bits do), in the keys' storage: no allocation
  for (int i = 0; i < n; ++i) {
    const double c = coordinate(i);
    std::memcpy(&keys[static_cast<std::size_t>(i)], &c, sizeof c);
  }
  std::nth_element(keys.begin(), keys.begin() + n / 2, keys.end());
  double median;
  std::memcpy(&median, &keys[static_cast<std::size_t>(n / 2)], sizeof median);
  // Within a half, the grains within two cutoffs of the cut come in bands one cutoff thick, ordered
  // towards the cut in the lower half and away from it in the upper: the team's balance moves its block
  // boundary off the median (ForceKernelImpl::BalanceBlocks), and there the boundary still runs along
  // a plane, not along the Morton curve's steps (which gave 1.5-2.2x the ghost copies).
  auto half_and_band = [&](int i) -> std::uint64_t {
    if (n < 2) return 0;
    const double c = coordinate(i);
    const double d = std::abs(c - median) / cutoff;
    const std::uint64_t band = d < 1.0 ? 0 : (d < 2.0 ? 1 : 2);
    return c >= median ? 4 | band : 2 - band;  // lower: 0 (rest), 1, 2 (at the cut); upper: 4, 5, 6
  };
  // one 64-bit word per grain: half and band (3 bits), the Morton key of its cell (30), the index (31):
  // sorting the words orders the grains by half, band, cell and, within a cell, by index
  // (deterministic). A larger grid (over 1,024 cells along an axis) falls back to tuples.
  const std::uint64_t limit = 1u << 10;
  bool packed = static_cast<std::uint64_t>(ncx) <= limit && static_cast<std::uint64_t>(ncz) <= limit;
  std::vector<std::tuple<std::uint64_t, std::uint64_t, int>> wide;
  for (int i = 0; i < n && packed; ++i) {
    const auto cy = static_cast<std::uint64_t>(std::max(0, static_cast<int>((p.x(1, i) - y_lo) / cutoff)));
    packed = cy < limit;
  }
  if (!packed) wide.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint64_t>(std::clamp(static_cast<int>(p.x(0, i) / csx), 0, ncx - 1));
    const auto cy = static_cast<std::uint64_t>(std::max(0, static_cast<int>((p.x(1, i) - y_lo) / cutoff)));
    const auto cz = static_cast<std::uint64_t>(std::clamp(static_cast<int>(p.x(2, i) / csz), 0, ncz - 1));
    const std::uint64_t part = half_and_band(i);
    const std::uint64_t key = Spread3(cx) | Spread3(cy) << 1 | Spread3(cz) << 2;
    if (packed) {
      keys[static_cast<std::size_t>(i)] = (part << 30 | key) << 31 | static_cast<std::uint64_t>(i);
    } else {
      wide[static_cast<std::size_t>(i)] = {part, key, i};
    }
  }
  if (packed) {
    std::sort(keys.begin(), keys.end());
    const std::uint64_t index_mask = (std::uint64_t{1} << 31) - 1;
    for (int k = 0; k < n; ++k) order[static_cast<std::size_t>(k)] = static_cast<int>(keys[static_cast<std::size_t>(k)] & index_mask);
  } else {
    std::sort(wide.begin(), wide.end());  // equal keys ordered by index, deterministic
    for (int k = 0; k < n; ++k) order[static_cast<std::size_t>(k)] = std::get<2>(wide[static_cast<std::size_t>(k)]);
  }
}

double NeighborList::MaxDisplacement(const Particles& p, const PeriodicBox& box, int threads) const {
  if (x_at_build_.cols() != p.size()) return 1e300;
  double max2 = 0.0;
  const int n = p.size();
#pragma omp parallel for num_threads(threads) reduction(max : max2) schedule(static) if (threads > 1)
  for (int i = 0; i < n; ++i) {
    const double dx = PeriodicBox::MinImage(p.x(0, i) - x_at_build_(0, i), box.lx);
    const double dy = p.x(1, i) - x_at_build_(1, i);
    const double dz = PeriodicBox::MinImage(p.x(2, i) - x_at_build_(2, i), box.lz);
    max2 = std::max(max2, dx * dx + dy * dy + dz * dz);
  }
  return std::sqrt(max2);
}

void NeighborList::TwoLargestDisplacements(const Particles& p, const PeriodicBox& box, int threads, double& first,
                                           double& second) const {
  first = second = 1e300;
  if (x_at_build_.cols() != p.size()) return;
  const int n = p.size();
  TwoLargest all;  // squared
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    TwoLargest mine;
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) mine.Offer(DisplacementSquared(p, box, i));
#pragma omp critical
    {
      all.Offer(mine.first);
      all.Offer(mine.second);
    }
  }
  first = std::sqrt(all.first);
  second = std::sqrt(all.second);
}

bool NeighborList::NeedsRebuild(const Particles& p, const PeriodicBox& box) const {
  return MaxDisplacement(p, box) > 0.5 * skin_;
}

// The cell-local rebuild test. Why it is safe:
// - The list holds every pair closer than r_i + r_j + skin at the build. A pair (i, j) not listed was
//   D_ij >= r_i + r_j + skin apart (centre to centre, minimum image), a gap g_ij = D_ij - r_i - r_j >=
//   skin; it touches now only if its distance fell below r_i + r_j, i.e. the two approached by more
//   than g_ij, and the approach is at most |u_i| + |u_j| (u: displacement since the build, minimum
//   image). So the list is complete while |u_i| + |u_j| < g_ij for every unlisted pair.
// - Cells: grain i's cell is the one of its position at the build, whatever it did since (so a grain
//   that left its cell is still binned where it was). The grid's cells are at least c_min =
//   min(csx, csz, cutoff) >= cutoff = 2 r_max + skin wide along every axis. Two grains whose cells are
//   k >= 1 apart along some axis (along x and z the periodic distance min(|dc|, n - |dc|), n >= 3) had
//   a gap of at least (k - 1) c_min between them along that axis at the build, hence D_ij >=
//   (k - 1) c_min and g_ij >= (k - 1) c_min - 2 r_max, which for k >= 3 is >= 2 c_min - 2 r_max =
//   2 r_max + 2 skin (with c_min = cutoff) > skin. (k = 2 gives only g_ij >= c_min - 2 r_max, which
//   is the skin when c_min = cutoff: pairs 2 cells apart must be watched like neighbours.)
// - Hence pairs 3 or more cells apart along some axis are safe while first + second (the two largest
//   displacements of all) < 2 c_min - 2 r_max. The others lie in 5 x 5 x 5 blocks of cells (fewer
//   where the periodic grid has at most 5 columns, or where the layer ends in y). A pair can fail only
//   if |u_i| + |u_j| >= g_ij >= skin, so only grains with |u_i| >= skin - first can be in it (its
//   partner moved at most first): only those are binned, each cell keeping its two largest |u|. Two
//   cells A, B of one block (or A with itself) whose largest (two largest) sum below the skin hold no
//   failing pair; those that do not are looked at grain by grain, against each unlisted pair's g_ij.
//   A failing pair of cells has one cell with a largest |u| >= skin / 2: only those scan their block.
// - Margins: reach is the skin less 1e-9 of it (Engine::NeedsRebuild); the cells' filter takes 1e-9
//   of reach off again, the far bound and each pair's gap 1e-9: they cover the round-off of the
//   displacements, of the distances and of the binning (x / csx), all ~1e-16 relative.
// - The grain-by-grain looks are capped (64 + n / 256 pairs of cells): past that the answer is rebuild.
//   The cells are visited in the order of the grains' indices, so the answer does not depend on how
//   the caller got the displacements (moved2 or DisplacementSquared) or on the thread count.
bool NeighborList::CloseGrainsMayHaveMet(const Particles& p, const PeriodicBox& box, double reach, double first,
                                         double second, const double* moved2) {
  const int n = p.size();
  if (x_at_build_.cols() != n || first >= reach) return true;  // one grain alone moved the skin
  if (!cells_current_) {
    grid_ok_ = BinGrains(x_at_build_, p.r, box);
    cells_current_ = grid_ok_;
  }
  if (!grid_ok_) return true;
  const Grid& g = grid_;
  const double c_min = std::min({g.csx, g.csz, g.cutoff});
  const double two_r_max = g.cutoff - skin_;
  if (first + second >= (1.0 - 1e-9) * (2.0 * c_min - two_r_max)) return true;
  const auto ncell = static_cast<std::size_t>(g.ncx) * static_cast<std::size_t>(g.ncy) * static_cast<std::size_t>(g.ncz);
  if (cell_first_.size() != ncell) {
    cell_first_.assign(ncell, 0.0);
    cell_second_.assign(ncell, 0.0);
  }
  // an unlisted pair was at least the skin apart (its gap, up to the round-off of the build's distance,
  // ~1e-16 relative) and fails at (1 - 1e-9) gap: every failing pair passes this filter
  const double filter = (1.0 - 1e-9) * reach;
  // grains that can be in a failing pair: |u| >= filter - first (> 0), with a margin for the sqrt
  const double least = (filter - first) * (1.0 - 1e-9);
  const double least2 = least * least;
  auto moved_squared = [&](int i) { return moved2 != nullptr ? moved2[i] : DisplacementSquared(p, box, i); };
  hot_cells_.clear();
  for (int i = 0; i < n; ++i) {
    const double d2 = moved_squared(i);
    if (d2 < least2) continue;
    const double d = std::sqrt(d2);
    const auto c = static_cast<std::size_t>(cell_of_[i]);
    if (cell_first_[c] == 0.0) hot_cells_.push_back(cell_of_[i]);
    if (d > cell_first_[c]) {
      cell_second_[c] = cell_first_[c];
      cell_first_[c] = d;
    } else if (d > cell_second_[c]) {
      cell_second_[c] = d;
    }
  }
  // the distinct columns within 2 cells of column c of a periodic row of m >= 3 columns
  auto columns = [](int c, int m, int* out) {
    if (m <= 5) {
      for (int k = 0; k < m; ++k) out[k] = k;
      return m;
    }
    for (int k = 0; k < 5; ++k) out[k] = (c + k - 2 + m) % m;
    return 5;
  };
  // A pair of cells that fails (or a cell with itself) is looked at grain by grain: it has met only if
  // some pair of its grains is not listed and has displacements summing to its gap at the build. The
  // looks are capped by a count (deterministic): past it, rebuild.
  int looks = 0;
  const int max_looks = 64 + n / 256;
  auto grains_may_have_met = [&](int a, int b) {  // a <= b
    if (++looks > max_looks) return true;
    for (int s = cell_start_[a]; s < cell_start_[a + 1]; ++s) {
      const int i = sorted_[s];
      const double di = std::sqrt(moved_squared(i));
      if (di < least) continue;
      for (int t = a == b ? s + 1 : cell_start_[b]; t < cell_start_[b + 1]; ++t) {
        const int j = sorted_[t];
        const double dj = std::sqrt(moved_squared(j));
        if (di + dj < filter) continue;
        const int lo = std::min(i, j), hi = std::max(i, j);
        if (std::binary_search(partners_.begin() + offsets_[lo], partners_.begin() + offsets_[lo + 1], hi)) continue;
        const double dx = PeriodicBox::MinImage(x_at_build_(0, j) - x_at_build_(0, i), box.lx);
        const double dy = x_at_build_(1, j) - x_at_build_(1, i);
        const double dz = PeriodicBox::MinImage(x_at_build_(2, j) - x_at_build_(2, i), box.lz);
        const double gap = std::sqrt(dx * dx + dy * dy + dz * dz) - p.r[i] - p.r[j];
        if (di + dj >= (1.0 - 1e-9) * gap) return true;
      }
    }
    return false;
  };
  // A failing pair of cells has one cell at >= filter / 2: only those cells look at their block.
  bool met = false;
  for (std::size_t h = 0; h < hot_cells_.size() && !met; ++h) {
    const int a = hot_cells_[h];
    const double da = cell_first_[static_cast<std::size_t>(a)];
    if (da + cell_second_[static_cast<std::size_t>(a)] >= filter && grains_may_have_met(a, a)) {
      met = true;
      break;
    }
    if (da < 0.5 * filter) continue;
    const int cx = a % g.ncx, cz = (a / g.ncx) % g.ncz, cy = a / (g.ncx * g.ncz);
    int xs[5], zs[5];
    const int nx = columns(cx, g.ncx, xs), nz = columns(cz, g.ncz, zs);
    for (int yy = std::max(0, cy - 2); yy <= std::min(g.ncy - 1, cy + 2) && !met; ++yy) {
      for (int kz = 0; kz < nz && !met; ++kz) {
        for (int kx = 0; kx < nx; ++kx) {
          const int b = (yy * g.ncz + zs[kz]) * g.ncx + xs[kx];
          if (b == a) continue;
          const double db = cell_first_[static_cast<std::size_t>(b)];
          // a pair of cells both at >= filter / 2 is seen from both: look at it from the lower one
          if (db >= 0.5 * filter && b < a) continue;
          if (da + db >= filter && grains_may_have_met(std::min(a, b), std::max(a, b))) {
            met = true;
            break;
          }
        }
      }
    }
  }
  for (int c : hot_cells_) cell_first_[static_cast<std::size_t>(c)] = cell_second_[static_cast<std::size_t>(c)] = 0.0;
  return met;
}

void NeighborList::Restore(std::vector<int> offsets, std::vector<int> partners, std::vector<double> history,
                           int history_size, double skin, const Eigen::Matrix3Xd& x_at_build,
                           std::int64_t builds) {
  // a damaged file must not leave indices that the force loop follows out of the arrays
  const auto n = static_cast<std::size_t>(x_at_build.cols());
  if (offsets.size() != n + 1 || offsets.front() != 0 || history_size < 0 || history_size > 64 ||
      static_cast<std::size_t>(offsets.back()) != partners.size() ||
      history.size() != partners.size() * static_cast<std::size_t>(history_size) || !(skin >= 0.0) || builds < 0) {
    throw std::invalid_argument("neighbour list of inconsistent sizes");
  }
  // every offset first: rising from 0 to partners.size(), each row's slots lie in partners
  for (std::size_t i = 0; i < n; ++i) {
    if (offsets[i + 1] < offsets[i]) throw std::invalid_argument("neighbour list offsets not increasing");
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = offsets[i]; k < offsets[i + 1]; ++k) {
      const int j = partners[static_cast<std::size_t>(k)];
      if (j <= static_cast<int>(i) || static_cast<std::size_t>(j) >= n) {
        throw std::invalid_argument("neighbour list partner index out of range");
      }
    }
  }
  offsets_ = std::move(offsets);
  partners_ = std::move(partners);
  history_ = std::move(history);
  history_size_ = history_size;
  skin_ = skin;
  x_at_build_ = x_at_build;
  builds_ = builds;
  cells_current_ = false;  // CloseGrainsMayHaveMet bins x_at_build_ again
  FindFirstRows(std::max(0, static_cast<int>(offsets_.size()) - 1));
}

}  // namespace gouge::dem
