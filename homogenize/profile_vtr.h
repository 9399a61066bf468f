// vtk/profiles_stage_K.vtr: a stage's steady coarse-grained profiles for ParaView, as a 1 x N x 1
// rectilinear grid along y with every field of Profile (and its standard error, `<field>_se`) as point
// data; vtk/profiles.pvd lists the stages, each at the end of its steady window in cumulative strain.
#pragma once

#include <string>

#include "homogenize/profile_output.h"

namespace gouge::homogenize {

/// Writes run_dir/vtk/profiles_stage_<info.stage>.vtr (binary, zlib, temporary name then rename) and
/// adds or replaces its entry in run_dir/vtk/profiles.pvd.
void WriteProfileVtr(const std::string& run_dir, const ProfileGroupInfo& info, const ProfileStatistics& stats);

}  // namespace gouge::homogenize
