// run.h5: the time series (one chunked dataset per column, unit as an attribute, appended as the run
// goes) and the snapshots homogenize/ needs. Each snapshot is its own file, snapshots/NNNNNN.h5,
// written under a temporary name and renamed, and linked into run.h5 as /snapshots/NNNNNN (an HDF5
// external link, which h5py and the HDF5 tools follow): a run killed while writing loses at most the
// snapshot being written, never the ones before it.
#pragma once

#include <hdf5.h>

#include <string>
#include <vector>

#include "dem/snapshot.h"
#include "dem/timeseries.h"

namespace gouge::dem {

class RunH5Writer {
 public:
  /// Creates (or, with append, reopens) run_dir/run.h5; stores the resolved scene, the code version
  /// and the command line as attributes of the root group.
  RunH5Writer(const std::string& run_dir, const std::string& scene_toml, const std::string& command_line,
              bool append);
  ~RunH5Writer();
  RunH5Writer(const RunH5Writer&) = delete;
  RunH5Writer& operator=(const RunH5Writer&) = delete;

  void AppendTimeseries(const TimeseriesRow& row);
  /// Writes snapshots/NNNNNN.h5 atomically and links it as /snapshots/NNNNNN; returns NNNNNN.
  int WriteSnapshot(const Snapshot& snapshot);
  /// Flushes run.h5 to disk.
  void Flush();
  int snapshots() const { return snapshots_; }

 private:
  std::string dir_;
  hid_t file_ = -1;
  std::vector<hid_t> columns_;
  hsize_t rows_ = 0;
  int snapshots_ = 0;
};

/// Names (NNNNNN) of the snapshots of a run folder, in order.
std::vector<std::string> ListSnapshots(const std::string& run_dir);
/// Reads snapshots/NAME.h5 of a run folder. Throws SceneError naming the file if it is unreadable.
Snapshot ReadSnapshot(const std::string& run_dir, const std::string& name);

}  // namespace gouge::dem
