// Profile output of `gouge homogenize`: the /profiles group of run.h5 (one dataset per field, mean
// and standard error over the steady window, per stage) and the CSV of the window fields
// (micro-rotation, displacement, macro and relative rotation, curvature increments).
#pragma once

#include <string>

#include "homogenize/cosserat_fields.h"
#include "homogenize/profiles.h"

namespace gouge::homogenize {

/// What a stage's profile group records about how it was made (written as attributes).
struct ProfileGroupInfo {
  int stage = 0;
  double strain_begin = 0.0, strain_end = 0.0;  ///< steady window (cumulative strain)
  int snapshots = 0;                            ///< profiles averaged
  int block_length = 0;                         ///< profiles per block for the SE
  std::string kernel;                           ///< kernel keyword
  double width = 0.0;                           ///< kernel standard deviation w, m
};

/// Replaces /profiles/stage_K in the HDF5 file at run_h5 (created if absent): datasets y (m),
/// near_plate, one per field of Profile (components x points, force-first tensors as 9 rows, `unit`
/// attribute) and <field>_se, and, if `window` is given, window/<field> for its fields. Throws
/// gouge::InputError naming the file if it cannot be opened for writing.
void WriteProfilesH5(const std::string& run_h5, const ProfileGroupInfo& info, const ProfileStatistics& stats,
                     const WindowProfile* window);

/// Visits every per-point field of a window profile as (name, unit, data).
void ForEachWindowField(const WindowProfile& w,
                        const std::function<void(std::string_view, std::string_view, const Eigen::ArrayXXd&)>& f);

/// Writes the window fields as CSV (temporary name, then rename): y, then one column per component,
/// a second line with units.
void WriteWindowProfileCsv(const std::string& path, const WindowProfile& w);

}  // namespace gouge::homogenize
