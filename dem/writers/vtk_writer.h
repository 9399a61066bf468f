// vtk/ of a run folder: particles_NNNNNN.vtu, contacts_NNNNNN.vtp and plates_NNNNNN.vtp on snapshot
// steps, and particles.pvd, contacts.pvd, plates.pvd listing them with their physical time so that
// ParaView plays the run as an animation. Each file is written under a temporary name and renamed, and
// the .pvd files are rewritten (atomically) after the three files of a snapshot exist, so a run killed
// at any moment leaves collections that list only complete files.
#pragma once

#include <string>
#include <vector>

#include "dem/snapshot.h"
#include "dem/writers/vtk_datasets.h"

namespace gouge::dem {

/// One entry of a .pvd collection.
struct PvdEntry {
  double time = 0.0;  ///< s
  std::string file;   ///< relative to the .pvd
};

/// Reads a .pvd collection written by gouge (or any with one DataSet element per line). Throws
/// InputError naming the file if it cannot be read.
std::vector<PvdEntry> ReadPvd(const std::string& path);
/// Writes a .pvd collection atomically.
void WritePvd(const std::string& path, const std::vector<PvdEntry>& entries);

class VtkRunWriter {
 public:
  /// The three kinds of files, as prefixes of the file names and the .pvd names.
  static constexpr const char* kKinds[3] = {"particles", "contacts", "plates"};

  /// Creates run_dir/vtk. With resume, keeps the snapshots of times <= keep_until_time (s) and
  /// deletes every later or incomplete file.
  /// The files' arrays are laid out as `mode` says (scene key output.vtk_data_mode).
  VtkRunWriter(const std::string& run_dir, std::vector<double> class_radii, bool resume = false,
               double keep_until_time = 0.0, VtkDataMode mode = VtkDataMode::kBinary);

  /// Writes the three files of one snapshot and updates the collections; returns its number.
  int Write(const Snapshot& snapshot, const PlateView& bottom, const PlateView& top);
  int snapshots() const { return static_cast<int>(times_.size()); }

 private:
  std::string FileName(int kind, int index) const;
  void WriteCollections() const;

  std::string dir_;
  std::vector<double> class_radii_;
  VtkDataMode mode_;
  std::vector<double> times_;
};

}  // namespace gouge::dem
