// The points of `gouge bench accuracy` run through the study executor (study/executor.h): whole runs
// over the MPI ranks, finished folders skipped, interrupted ones resumed, each homogenized.
#include "apps/point_runner.h"

#include "study/executor.h"

namespace gouge::apps {

bool IsRootRank() { return study::MpiRank() == 0; }

std::vector<PointOutcome> RunPoints(const std::vector<PointJob>& jobs, int threads, const std::string& title) {
  std::vector<study::RunJob> runs;
  for (const PointJob& j : jobs) {
    study::RunJob r;
    r.id = j.id;
    r.dir = j.dir;
    r.scene_text = j.scene_text;
    r.source = j.source;
    r.homogenize = true;
    runs.push_back(r);
  }
  study::ExecuteOptions o;
  o.progress = true;
  o.threads_per_run = threads;
  o.title = title;
  std::vector<PointOutcome> out;
  for (const study::JobOutcome& r : study::ExecuteJobs(runs, o)) {
    PointOutcome p;
    p.id = r.id;
    p.ok = r.state != study::JobOutcome::State::kFailed;
    p.skipped = r.state == study::JobOutcome::State::kSkipped;
    p.wall_seconds = r.wall_seconds;
    p.message = r.message;
    out.push_back(p);
  }
  return out;
}

}  // namespace gouge::apps
