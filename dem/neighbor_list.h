// Half Verlet list in CSR form (offsets + partner indices) built from a cell list, periodic minimum
// image in x and z. Contact history lives in a flat array aligned with the partner slots
// (history_[slot * history_size + k], as LAMMPS pair_granular does) and is carried to the new slots on
// every rebuild by searching the old row of the same grain: no hash lookup per pair per step.
// Each grain's first row (the lowest row that lists it, or its own) tells the threaded force loop which
// thread adds to a grain first, so that every grain sums its contacts in the one-thread order
// (force_kernel_impl.h, TeamPasses).
// Rebuild test: the list is complete while no two grains that could have come
// within contact range have together moved the skin since the build. Engine::NeedsRebuild asks the
// cheap global form first (the two largest displacements anywhere) and only when that fails the
// cell-local form (CloseGrainsMayHaveMet: the displacements binned by each grain's cell at the build),
// because with 40,000 grains the two fastest rattlers of the whole layer are almost always far apart.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "dem/particles.h"

namespace gouge::dem {

/// Keeps the two largest of the values offered: the result does not depend on the order of the
/// offers, so threads that merge their own two give the one-thread answer exactly.
struct TwoLargest {
  double first = 0.0, second = 0.0;  ///< first >= second
  void Offer(double v) {
    if (v > second) {
      if (v > first) {
        second = first;
        first = v;
      } else {
        second = v;
      }
    }
  }
};

class NeighborList {
 public:
  /// Builds the list for pairs closer than r_i + r_j + skin, moving existing history to the new slots.
  /// Called by one thread outside any parallel region, or by every thread of a team (Engine's threaded
  /// step: the rows are then found in parallel; same list). A box narrower than 3 cells of
  /// 2 r_max + skin (the scene check rejects it) leaves grid_ok() false and the list empty.
  /// old_of_new: if the grains were re-sorted since the last build (Particles::Permute with this
  /// order), old_of_new[k] is the index grain k had then; the history of each pair is found under its
  /// old names, so re-sorting and rebuilding is one pass (no relabelled copy of the old list).
  /// A pair's history is in its row grain's frame (the tangential spring xi is i's displacement
  /// relative to the partner, the rolling spring the moment on i): every entry changes sign when the
  /// other grain becomes the row, i.e. when the re-sort put the partner first, and is carried so.
  void Build(const Particles& p, const PeriodicBox& box, double skin, int history_size,
             const std::vector<int>* old_of_new = nullptr);
  /// True once some grain moved more than half the skin since the last build.
  bool NeedsRebuild(const Particles& p, const PeriodicBox& box) const;
  /// Largest displacement of a grain since the last build, m (threads: OpenMP threads to use).
  double MaxDisplacement(const Particles& p, const PeriodicBox& box, int threads = 1) const;
  /// The two largest displacements since the last build (first >= second), m. Two grains can have
  /// approached by at most first + second, so the list is complete while first + second < skin.
  void TwoLargestDisplacements(const Particles& p, const PeriodicBox& box, int threads, double& first,
                               double& second) const;
  /// The cell-local rebuild test, for when the global one failed (first + second >= reach, the two
  /// largest displacements since the build, m): true if two grains that may be missing from the list
  /// can have come into contact, i.e. two grains whose cells at the build are at most 2 cells apart
  /// (periodic in x and z) have displacements summing to >= reach (the skin less a round-off margin),
  /// or first + second reaches the approach that grains 3 or more cells apart need (the proof is at
  /// the definition). Depends only on the positions, the positions at the build, the radii, the box and
  /// the skin, so a resumed run and every thread count decide alike. One thread at a time (it uses the
  /// list's scratch); after Restore it bins x_at_build() again, to the cells the build had.
  /// moved2: the squared displacements DisplacementSquared gives, if the caller has them (else null).
  bool CloseGrainsMayHaveMet(const Particles& p, const PeriodicBox& box, double reach, double first, double second,
                             const double* moved2 = nullptr);
  /// Squared displacement of grain i since the last build, m^2; the list must have been built for p
  /// (x_at_build().cols() == p.size()).
  double DisplacementSquared(const Particles& p, const PeriodicBox& box, int i) const {
    const double dx = PeriodicBox::MinImage(p.x(0, i) - x_at_build_(0, i), box.lx);
    const double dy = p.x(1, i) - x_at_build_(1, i);
    const double dz = PeriodicBox::MinImage(p.x(2, i) - x_at_build_(2, i), box.lz);
    return dx * dx + dy * dy + dz * dz;
  }

  const std::vector<int>& offsets() const { return offsets_; }
  const std::vector<int>& partners() const { return partners_; }
  std::vector<double>& history() { return history_; }
  const std::vector<double>& history() const { return history_; }
  /// first_row()[k]: the lowest row whose contacts reach grain k: the first row listing k as a partner,
  /// or k itself (partners are always greater than their row, so it is <= k).
  const std::vector<int>& first_row() const { return first_row_; }
  int history_size() const { return history_size_; }
  std::int64_t builds() const { return builds_; }
  double skin() const { return skin_; }

  /// Spatial order of the grains: order[k] is the grain that should sit at index k. The layer is cut in
  /// two halves at the median grain along the axis whose cut has the smallest surface (the team's two
  /// blocks, which then share only that surface); within each half, the grains within two cutoffs of
  /// the cut come in bands one cutoff thick (towards the cut in the lower half, away from it in the
  /// upper), and within each band or the rest of a half they are sorted by the Morton (Z-order) index
  /// of their cell in the list's cell grid (cells of 2 r_max + skin), ties kept in index order. Depends
  /// only on the positions, radii and box, so every run, thread count and resumed run computes the
  /// same order.
  static void SpatialOrder(const Particles& p, const PeriodicBox& box, double skin, std::vector<int>& order);
  /// Same, with the caller's scratch for the sort keys (no allocation once it has grown).
  static void SpatialOrder(const Particles& p, const PeriodicBox& box, double skin, std::vector<int>& order,
                           std::vector<std::uint64_t>& keys);
  /// Restores a list exactly (restart files). Throws std::invalid_argument, leaving the list as it was,
  /// unless the offsets rise from 0 to partners.size() over x_at_build.cols() rows, every partner of a
  /// row is a later grain, and the history has history_size entries per partner.
  void Restore(std::vector<int> offsets, std::vector<int> partners, std::vector<double> history,
               int history_size, double skin, const Eigen::Matrix3Xd& x_at_build, std::int64_t builds);
  const Eigen::Matrix3Xd& x_at_build() const { return x_at_build_; }
  /// False after a Build whose box was narrower than 3 cells of 2 r_max + skin, or whose grid could not
  /// be made (grid_error() says why).
  bool grid_ok() const { return grid_ok_; }
  /// Why the last Build made no grid although the box is wide enough, or empty: a grain outside the
  /// box or not finite, or more cells than the scene check allows (kMaxCellsPerGrain per grain and
  /// kMaxCellsFloor), as when a grain flew far off. The caller throws RunFailure with it, outside any
  /// parallel region (Engine::ThrowIfNoGrid).
  const std::string& grid_error() const { return grid_error_; }

 private:
  std::vector<int> offsets_{0};
  std::vector<int> partners_;
  std::vector<double> history_;
  int history_size_ = 0;
  double skin_ = 0.0;
  Eigen::Matrix3Xd x_at_build_;
  std::int64_t builds_ = 0;
  std::vector<int> first_row_;
  void FindFirstRows(int n);
  // parts of Build
  bool BinGrains(const Eigen::Matrix3Xd& x, const std::vector<double>& r, const PeriodicBox& box);
  void FindRow(const Particles& p, const PeriodicBox& box, int i, std::vector<int>& row) const;
  void CarryRow(int i, const int* old_of_new);
  struct Grid {
    double cutoff = 0.0, csx = 0.0, csz = 0.0, y_lo = 0.0;
    int ncx = 1, ncy = 1, ncz = 1;
  };
  Grid grid_;
  bool grid_ok_ = true, carry_ = false;
  std::string grid_error_;
  // cell_of_ holds each grain's cell at the last build (x_at_build_), for CloseGrainsMayHaveMet; false
  // after Restore until that test bins x_at_build_ again
  bool cells_current_ = false;
  std::vector<double> cell_first_, cell_second_;  // the two largest displacements per cell (0: none offered)
  std::vector<int> hot_cells_;                    // cells with an entry in cell_first_
  std::vector<std::vector<int>> team_rows_;  // each thread's rows during a build
  // scratch kept between builds to avoid reallocation
  std::vector<int> cell_start_, cell_of_, sorted_, fill_;
  std::vector<int> old_offsets_, old_partners_;
  std::vector<double> old_history_;
};

}  // namespace gouge::dem
