// `gouge run --force` into a folder that holds an earlier run: the earlier run's files are moved into
// OUT/.replaced/ rather than removed, put back if the new run fails before it has written its first
// restart file, and removed only once it has. A complete run is never lost to a new one that cannot run.
#pragma once

#include <filesystem>

namespace gouge::dem {

class ReplacedRun {
 public:
  /// The files and folders of a run that a new run writes anew.
  static constexpr const char* kOutputs[] = {"timeseries.csv", "scene.toml", "summary.txt", "run.h5",
                                             "run.id",         "restart",    "snapshots",  "vtk"};
  static constexpr const char* kAside = ".replaced";

  /// Moves the outputs of the run in `dir` into dir/.replaced/. Throws InputError if dir/.replaced
  /// exists already (an earlier --force run stopped before its first restart: its predecessor is there).
  void MoveAside(const std::filesystem::path& dir);
  /// The new run has written a restart file: the earlier run is removed.
  void Discard();
  /// The new run failed before its first restart: its outputs are removed and the earlier run's put
  /// back, with the failed run's restart/failed.restart (if any) in the earlier run's restart/. Never
  /// throws; returns false if something could not be moved back (it is then in .replaced).
  bool Restore();
  /// True between MoveAside and Discard or Restore.
  bool pending() const { return pending_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  bool pending_ = false;
};

}  // namespace gouge::dem
