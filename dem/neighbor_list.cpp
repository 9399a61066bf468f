#include "dem/neighbor_list.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

namespace gouge::dem {

void NeighborList::Build(const Particles& p, const PeriodicBox& box, double skin, int history_size) {
  const int n = p.size();
  skin_ = skin;
  const bool carry = history_size == history_size_ && static_cast<int>(offsets_.size()) == n + 1;
  history_size_ = history_size;
  old_offsets_.swap(offsets_);
  old_partners_.swap(partners_);
  old_history_.swap(history_);
  offsets_.assign(n + 1, 0);
  partners_.clear();
  history_.clear();

  double r_max = 0.0, y_lo = 0.0, y_hi = 0.0;
  if (n > 0) {
    y_lo = y_hi = p.x(1, 0);
    for (int i = 0; i < n; ++i) {
      r_max = std::max(r_max, p.r[i]);
      y_lo = std::min(y_lo, p.x(1, i));
      y_hi = std::max(y_hi, p.x(1, i));
    }
  }
  const double cutoff = 2.0 * r_max + skin;
  const int ncx = std::max(1, static_cast<int>(std::floor(box.lx / cutoff)));
  const int ncz = std::max(1, static_cast<int>(std::floor(box.lz / cutoff)));
  if (ncx < 3 || ncz < 3) throw std::logic_error("NeighborList: periodic box smaller than 3 cells");
  const int ncy = std::max(1, static_cast<int>(std::ceil((y_hi - y_lo) / cutoff)) + 1);
  const double csx = box.lx / ncx, csz = box.lz / ncz;
  const int ncell = ncx * ncy * ncz;

  // counting sort of grains into cells
  cell_of_.resize(n);
  cell_start_.assign(ncell + 1, 0);
  for (int i = 0; i < n; ++i) {
    const int cx = std::min(ncx - 1, static_cast<int>(p.x(0, i) / csx));
    const int cy = std::min(ncy - 1, static_cast<int>((p.x(1, i) - y_lo) / cutoff));
    const int cz = std::min(ncz - 1, static_cast<int>(p.x(2, i) / csz));
    cell_of_[i] = (cy * ncz + cz) * ncx + cx;
    ++cell_start_[cell_of_[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (int i = 0; i < n; ++i) sorted_[fill_[cell_of_[i]]++] = i;

  for (int i = 0; i < n; ++i) {
    const int c = cell_of_[i];
    const int cx = c % ncx, cz = (c / ncx) % ncz, cy = c / (ncx * ncz);
    const Eigen::Vector3d xi = p.x.col(i);
    const int row_begin = static_cast<int>(partners_.size());
    for (int dy = -1; dy <= 1; ++dy) {
      const int yy = cy + dy;
      if (yy < 0 || yy >= ncy) continue;
      for (int dz = -1; dz <= 1; ++dz) {
        const int zz = (cz + dz + ncz) % ncz;
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = (cx + dx + ncx) % ncx;
          const int cell = (yy * ncz + zz) * ncx + xx;
          for (int s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
            const int j = sorted_[s];
            if (j <= i) continue;
            const double ddx = PeriodicBox::MinImage(p.x(0, j) - xi.x(), box.lx);
            const double ddy = p.x(1, j) - xi.y();
            const double ddz = PeriodicBox::MinImage(p.x(2, j) - xi.z(), box.lz);
            const double reach = p.r[i] + p.r[j] + skin;
            if (ddx * ddx + ddy * ddy + ddz * ddz < reach * reach) partners_.push_back(j);
          }
        }
      }
    }
    // sorted rows make the summation order independent of the cell layout
    std::sort(partners_.begin() + row_begin, partners_.end());
    offsets_[i + 1] = static_cast<int>(partners_.size());
  }

  history_.assign(partners_.size() * history_size_, 0.0);
  if (carry && history_size_ > 0) {
    for (int i = 0; i < n; ++i) {
      int o = old_offsets_[i];
      const int o_end = old_offsets_[i + 1];
      for (int s = offsets_[i]; s < offsets_[i + 1]; ++s) {
        const int j = partners_[s];
        while (o < o_end && old_partners_[o] < j) ++o;  // both rows are sorted
        if (o < o_end && old_partners_[o] == j) {
          std::copy_n(old_history_.begin() + static_cast<long>(o) * history_size_, history_size_,
                      history_.begin() + static_cast<long>(s) * history_size_);
        }
      }
    }
  }
  x_at_build_ = p.x;
  ++builds_;
  BuildReverse(n);
}

void NeighborList::BuildReverse(int n) {
  rev_offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
  const int n_slots = static_cast<int>(partners_.size());
  for (int s = 0; s < n_slots; ++s) ++rev_offsets_[partners_[s] + 1];
  for (int k = 0; k < n; ++k) rev_offsets_[k + 1] += rev_offsets_[k];
  rev_slots_.resize(partners_.size());
  fill_.assign(rev_offsets_.begin(), rev_offsets_.end() - 1);
  for (int s = 0; s < n_slots; ++s) rev_slots_[fill_[partners_[s]]++] = s;  // ascending slot = ascending row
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
  const int n = p.size();
  order.resize(static_cast<std::size_t>(n));
  if (n == 0) return;
  double r_max = 0.0, y_lo = p.x(1, 0);
  for (int i = 0; i < n; ++i) {
    r_max = std::max(r_max, p.r[i]);
    y_lo = std::min(y_lo, p.x(1, i));
  }
  const double cutoff = 2.0 * r_max + skin;
  const int ncx = std::max(1, static_cast<int>(std::floor(box.lx / cutoff)));
  const int ncz = std::max(1, static_cast<int>(std::floor(box.lz / cutoff)));
  const double csx = box.lx / ncx, csz = box.lz / ncz;
  // key per grain, then a stable sort of the indices by key (ties in index order)
  std::vector<std::pair<std::uint64_t, int>> keyed(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint64_t>(std::clamp(static_cast<int>(p.x(0, i) / csx), 0, ncx - 1));
    const auto cy = static_cast<std::uint64_t>(std::max(0, static_cast<int>((p.x(1, i) - y_lo) / cutoff)));
    const auto cz = static_cast<std::uint64_t>(std::clamp(static_cast<int>(p.x(2, i) / csz), 0, ncz - 1));
    keyed[static_cast<std::size_t>(i)] = {Spread3(cx) | Spread3(cy) << 1 | Spread3(cz) << 2, i};
  }
  std::sort(keyed.begin(), keyed.end());  // pairs: equal keys ordered by index, deterministic
  for (int k = 0; k < n; ++k) order[static_cast<std::size_t>(k)] = keyed[static_cast<std::size_t>(k)].second;
}

void NeighborList::Relabel(const std::vector<int>& new_of_old) {
  const int n = static_cast<int>(offsets_.size()) - 1;
  if (n <= 0 || static_cast<int>(new_of_old.size()) != n) return;
  const int n_slots = static_cast<int>(partners_.size());
  const int h = history_size_;
  // rows in the new names: pair (a, b) goes to row min(a', b') with partner max(a', b')
  std::vector<int>& new_offsets = relabel_offsets_;  // members: no allocation per rebuild
  new_offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  relabel_row_.resize(static_cast<std::size_t>(n_slots));
  for (int a = 0; a < n; ++a) {
    for (int s = offsets_[a]; s < offsets_[a + 1]; ++s) {
      const int ia = new_of_old[a], ib = new_of_old[partners_[s]];
      relabel_row_[s] = std::min(ia, ib);
      ++new_offsets[relabel_row_[s] + 1];
    }
  }
  for (int k = 0; k < n; ++k) new_offsets[k + 1] += new_offsets[k];
  std::vector<int>& new_partners = relabel_partners_;
  std::vector<double>& new_history = relabel_history_;
  new_partners.resize(static_cast<std::size_t>(n_slots));
  new_history.resize(static_cast<std::size_t>(n_slots) * h);
  fill_.assign(new_offsets.begin(), new_offsets.end() - 1);
  for (int a = 0; a < n; ++a) {
    for (int s = offsets_[a]; s < offsets_[a + 1]; ++s) {
      const int row = relabel_row_[s];
      const int t = fill_[row]++;
      new_partners[t] = std::max(new_of_old[a], new_of_old[partners_[s]]);
      std::copy_n(history_.begin() + static_cast<long>(s) * h, h, new_history.begin() + static_cast<long>(t) * h);
    }
  }
  // rows sorted by partner (insertion sort: rows hold a few entries), history moved along
  std::vector<double>& tmp = relabel_tmp_;
  tmp.resize(static_cast<std::size_t>(h));
  for (int row = 0; row < n; ++row) {
    for (int s = new_offsets[row] + 1; s < new_offsets[row + 1]; ++s) {
      const int key = new_partners[s];
      std::copy_n(new_history.begin() + static_cast<long>(s) * h, h, tmp.begin());
      int t = s;
      while (t > new_offsets[row] && new_partners[t - 1] > key) {
        new_partners[t] = new_partners[t - 1];
        std::copy_n(new_history.begin() + static_cast<long>(t - 1) * h, h, new_history.begin() + static_cast<long>(t) * h);
        --t;
      }
      new_partners[t] = key;
      std::copy_n(tmp.begin(), h, new_history.begin() + static_cast<long>(t) * h);
    }
  }
  offsets_.swap(new_offsets);
  partners_.swap(new_partners);
  history_.swap(new_history);
  if (x_at_build_.cols() == n) {
    relabel_x_.resize(3, n);
    for (int a = 0; a < n; ++a) relabel_x_.col(new_of_old[a]) = x_at_build_.col(a);
    x_at_build_.swap(relabel_x_);
  }
  BuildReverse(n);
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

void NeighborList::Restore(std::vector<int> offsets, std::vector<int> partners, std::vector<double> history,
                           int history_size, double skin, const Eigen::Matrix3Xd& x_at_build,
                           std::int64_t builds) {
  offsets_ = std::move(offsets);
  partners_ = std::move(partners);
  history_ = std::move(history);
  history_size_ = history_size;
  skin_ = skin;
  x_at_build_ = x_at_build;
  builds_ = builds;
  BuildReverse(std::max(0, static_cast<int>(offsets_.size()) - 1));
}

}  // namespace gouge::dem
