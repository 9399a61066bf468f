// run.h5: the time series (one dataset per column, unit as an attribute) and the snapshots homogenize/
// needs. Each snapshot is its own file, snapshots/NNNNNN.h5, written under a temporary name and
// renamed, and linked into run.h5 as /snapshots/NNNNNN (an HDF5 external link, which h5py and the
// HDF5 tools follow). run.h5 itself is small and is rewritten whole (run.h5.tmp, then rename) at each
// flush, because an HDF5 file killed while open for writing may be unreadable: a run killed at any
// moment leaves the run.h5 of its last flush, and the run driver flushes before every restart file.
#pragma once

#include <hdf5.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/snapshot.h"
#include "dem/timeseries.h"

namespace gouge::dem {

class RunH5Writer {
 public:
  /// Creates (or, with append, reopens) run_dir/run.h5; stores the resolved scene, the code version,
  /// the command line and the run's identity (run_id, the hash of the scene) as attributes of the root
  /// group, and the identity with its place in the sequence in every snapshot. With append, a run.h5
  /// or snapshot of another run (run_id differs, when both are recorded) is refused with InputError.
  RunH5Writer(const std::string& run_dir, const std::string& scene_toml, const std::string& command_line,
              bool append, std::uint64_t run_id = 0);
  ~RunH5Writer();
  RunH5Writer(const RunH5Writer&) = delete;
  RunH5Writer& operator=(const RunH5Writer&) = delete;

  /// Adds a row (kept in memory; on disk at the next flush, at the latest kFlushSeconds later).
  void AppendTimeseries(const TimeseriesRow& row);
  /// Resume: forgets the time-series rows and deletes the snapshots later than `step`.
  void TruncateAfterStep(std::int64_t step);
  /// Writes snapshots/NNNNNN.h5 atomically and links it as /snapshots/NNNNNN; returns NNNNNN.
  int WriteSnapshot(const Snapshot& snapshot);
  /// Rewrites run.h5 atomically with every row and snapshot so far.
  void Flush();
  int snapshots() const { return static_cast<int>(snapshot_names_.size()); }
  std::size_t rows() const { return rows_.size(); }

  static constexpr double kFlushSeconds = 5.0;

 private:
  std::string dir_;
  std::string scene_toml_, command_line_, version_;
  std::uint64_t run_id_ = 0, scene_hash_ = 0;
  std::vector<std::array<double, kTimeseriesColumnCount>> rows_;
  std::vector<std::string> snapshot_names_;
  double last_flush_ = 0.0;  // steady-clock seconds
};

/// Names (NNNNNN) of the snapshots of a run folder, in order.
std::vector<std::string> ListSnapshots(const std::string& run_dir);
/// Reads snapshots/NAME.h5 of a run folder. Throws InputError naming the file if it is unreadable, a
/// dataset or attribute is missing or fails its checksum, or its contents do not fit together (arrays of
/// different lengths, a contact naming a grain outside the snapshot, a non-finite or non-positive
/// size): what homogenize/ indexes by is then safe to follow.
Snapshot ReadSnapshot(const std::string& run_dir, const std::string& name);

/// Throws InputError naming the snapshot file (its name NNNNNN in the run folder) unless it is the run
/// folder's own: its run_id is the folder's run.id and its scene hash that of the folder's scene.toml
/// (each when recorded), and its index is its place in the sequence.
void CheckSnapshotIdentity(const std::string& run_dir, const std::string& name, const Snapshot& snapshot,
                           std::uint64_t run_id, std::uint64_t scene_hash);

}  // namespace gouge::dem
