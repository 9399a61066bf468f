// Running the points of `gouge bench accuracy`: each an ordinary run folder, resumable (a finished
// point is not run again, an interrupted one continues from its newest restart file), homogenized
// when its DEM part is done, the runs spread over the MPI ranks when started under mpirun.
#pragma once

#include <string>
#include <vector>

namespace gouge::apps {

/// One point: a full scene text run into dir.
struct PointJob {
  std::string id;          ///< unique, filesystem-safe ("dt=0.4")
  std::string dir;         ///< run folder
  std::string scene_text;  ///< full scene TOML
  std::string source;      ///< names the point in error messages
};

struct PointOutcome {
  std::string id;
  bool ok = false;          ///< run and homogenize finished (now or before)
  bool skipped = false;     ///< finished before this invocation
  double wall_seconds = 0;  ///< this invocation's wall time for the point (0 when skipped)
  std::string message;      ///< why it failed, or notes
};

/// Runs every unfinished job (OpenMP threads per run), then `gouge homogenize DIR`; returns the
/// outcome of every job, in job order, on every rank.
std::vector<PointOutcome> RunPoints(const std::vector<PointJob>& jobs, int threads, const std::string& title);

/// True on the rank that aggregates and writes (rank 0; true without MPI).
bool IsRootRank();

}  // namespace gouge::apps
