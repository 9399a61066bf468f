// Running a list of DEM runs (a study's, or a bench sweep's) to completion: skip finished runs, resume
// interrupted ones, spread whole runs over the MPI ranks, homogenize each finished run.
//
// A run folder is FINISHED when it holds study_done.json (written last, atomically, after the run and
// its homogenization; it carries a hash of the job's scene text, so a changed scene is refused rather
// than silently reused). run_complete.json marks a run whose DEM part ended (homogenization may still
// be missing). Anything else in the folder is an interrupted run: it continues from its newest restart
// file (dem/resume.h), or starts afresh when it has none yet.
//
// Distribution: the unfinished jobs, in job order, are dealt round-robin to the ranks of MPI_COMM_WORLD
// (job p of the pending list to rank p mod size). Runs of one study cost about the same, so a static
// deal is within one run of a dynamic queue, and it needs no server rank and no one-sided MPI (whose
// passive-target progress OpenMPI does not guarantee while the target rank computes). Works with one
// rank and without mpirun (MPI is initialised here if nobody did, finalised at exit).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "study/overrides.h"

namespace gouge::study {

/// One run.
struct RunJob {
  std::string id;          ///< unique, filesystem-safe, e.g. "mu_r=0.5_eta_r=0_seed=2"
  std::string dir;         ///< run folder
  std::string scene_text;  ///< full scene TOML (base scene + overrides), parsed by dem::ParseSceneText
  std::string source;      ///< name for error messages ("study.toml: run mu_r=0.5...")
  bool homogenize = true;  ///< run `gouge homogenize DIR` on the finished run folder
};

struct ExecuteOptions {
  bool progress = true;      ///< study-wide progress lines on rank 0 (stderr)
  int threads_per_run = 1;   ///< OpenMP threads of each run
  std::string title;         ///< names the study in progress lines
  double progress_seconds = 15.0;  ///< wall time between progress lines
  /// The gouge executable that homogenizes (spawned as `gouge homogenize DIR --quiet`); empty: this
  /// process's own executable (/proc/self/exe), which is right inside `gouge`.
  std::string gouge_binary;
};

struct JobOutcome {
  std::string id;
  std::string dir;
  /// kDone: run (and homogenization) done now; kSkipped: was finished before; kResumed: done now,
  /// continued from a restart or from its finished DEM part; kFailed: see message (the study goes on).
  enum class State { kDone, kSkipped, kResumed, kFailed } state = State::kFailed;
  double wall_seconds = 0.0;  ///< this invocation's wall time for the job (0 for skipped)
  std::string message;        ///< why it failed, or notes (homogenize check failures, resumed step)
  int homogenize_exit = -1;   ///< exit code of gouge homogenize (0 ok, 1 a check failed), -1: not run
};

/// Runs every job that is not finished yet, resumes interrupted ones, distributes whole runs over the
/// ranks of MPI_COMM_WORLD, prints study-wide progress (done/running/left, ETA) on rank 0, and returns
/// the outcome of every job, in job order, on every rank. Throws InputError before running anything if
/// two jobs share an id or a folder, a scene text does not parse, or a finished folder holds another
/// scene. A run stopped by SIGINT/SIGTERM is kFailed ("interrupted") and the rank takes no more jobs.
std::vector<JobOutcome> ExecuteJobs(const std::vector<RunJob>& jobs, const ExecuteOptions& options);

/// "done", "skipped", "resumed", "failed".
const char* StateName(JobOutcome::State s);

/// Rank and size of MPI_COMM_WORLD (initialising MPI if needed).
int MpiRank();
int MpiSize();

}  // namespace gouge::study
