// `gouge study STUDY.toml --out DIR`: a parameter study. Every run of the study file is an
// ordinary run folder under DIR/runs/, executed by study/executor.h (whole runs over the MPI ranks of
// `mpirun -np N gouge study ...`, resumable), homogenized, then aggregated on rank 0 into
// DIR/results.csv and DIR/results.h5 and plotted by scripts/plots/study.py into DIR/figures/.
// --slurm writes a job array (one task per run, `--only-run INDEX`) and a dependent aggregation job
// instead of running; --dry-run lists the runs.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "apps/commands.h"
#include "apps/shell.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "common/input_error.h"
#include "study/aggregate.h"
#include "study/executor.h"
#include "study/study_file.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;
namespace st = gouge::study;

struct Options {
  std::string study_path;
  std::string out_dir;
  bool slurm = false;
  bool dry_run = false;
  int threads = 1;
  int only_run = -1;
  bool aggregate_only = false;
  bool no_plots = false;
  bool quiet = false;
};

void WriteFile(const fs::path& path, const std::string& text, bool executable = false) {
  {
    std::ofstream out(path);
    out << text;
    if (!out) throw InputError(path.string(), "", "", "a writable path");
  }
  if (executable) fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                                  fs::perm_options::add);
}

std::string DescribePlan(const st::Study& study, const st::StudyPlan& plan) {
  std::ostringstream o;
  o << "study " << study.name << " (" << study.source << "), base scene " << study.base_path << "\n";
  if (!study.description.empty()) o << "  " << study.description << "\n";
  for (std::size_t s = 0; s < study.sets.size(); ++s) {
    const st::ParameterSet& set = study.sets[s];
    std::size_t points = 1;
    o << "  set " << set.name << ":";
    for (const auto& a : set.axes) {
      points *= a.points.size();
      o << " " << a.label << " {";
      for (std::size_t i = 0; i < a.points.size(); ++i) o << (i ? ", " : "") << a.points[i].name;
      o << "}";
    }
    o << (set.axes.empty() ? " (no axes)" : "") << " x " << set.seeds.size() << " seeds = " << points * set.seeds.size()
      << " runs\n";
  }
  std::size_t shared = plan.runs.size() - plan.jobs.size();
  o << "  " << plan.runs.size() << " runs, " << plan.jobs.size() << " to compute";
  if (shared > 0) o << " (" << shared << " share the folder of an identical scene, e.g. eta_r at mu_r = 0)";
  o << "\n";
  return o.str();
}

// The scene warnings of every run (e.g. a time step beyond the explicit rolling-dashpot bound, which
// grows with mu_r: the runs that will spin-jitter), one line each.
std::string Warnings(const st::StudyPlan& plan) {
  std::string out;
  for (const auto& job : plan.jobs) {
    std::stringstream ss(dem::DescribeScene(dem::ParseSceneText(job.scene_text, job.source)));
    for (std::string line; std::getline(ss, line);) {
      const auto at = line.find("WARNING: ");
      if (at != std::string::npos) out += "  warning: " + job.id + ": " + line.substr(at + 9) + "\n";
    }
  }
  return out;
}

std::string DryRunList(const st::StudyPlan& plan) {
  std::ostringstream o;
  o << "  index  run (folder under runs/)\n";
  for (std::size_t j = 0; j < plan.jobs.size(); ++j) {
    const dem::Scene s = dem::ParseSceneText(plan.jobs[j].scene_text, plan.jobs[j].source);
    double strain = 0.0;
    for (const auto& k : s.stages) strain += k.type == dem::StageSpec::Type::kShear ? k.strain : 0.0;
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %5zu  %s  (%d grains, mu_r %s, eta_r %s, shear strain %.3g)\n", j,
                  plan.jobs[j].id.c_str(), s.count,
                  s.effects.rolling_resistance ? std::to_string(s.material.rolling_friction).c_str() : "off",
                  s.effects.rolling_damping ? std::to_string(s.material.rolling_damping).c_str() : "off", strain);
    o << buf;
  }
  return o.str();
}

void WriteSlurm(const Options& o, const st::Study& study, const st::StudyPlan& plan) {
  const fs::path out = fs::absolute(o.out_dir);
  fs::create_directories(out / "slurm");
  const std::string gouge = SelfPath();
  const std::string file = fs::absolute(o.study_path).string();
  std::ostringstream runs;
  runs << "#!/bin/bash\n"
       << "# gouge study " << study.name << ": one array task per run (" << plan.jobs.size() << " runs).\n"
       << "# Written by `gouge study --slurm`; submit with submit.sh (this array, then aggregate.slurm).\n"
       << "#SBATCH --job-name=gouge-" << study.name << "\n"
       << "#SBATCH --array=0-" << plan.jobs.size() - 1 << "\n"
       << "#SBATCH --ntasks=1\n"
       << "#SBATCH --cpus-per-task=" << o.threads << "\n"
       << "#SBATCH --output=" << (out / "slurm" / "run_%a.log").string() << "\n"
       << "export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-" << o.threads << "}\n"
       << Quote(gouge) << " study " << Quote(file) << " --out " << Quote(out.string())
       << " --only-run \"$SLURM_ARRAY_TASK_ID\" --threads \"$OMP_NUM_THREADS\" --quiet\n";
  WriteFile(out / "slurm" / "runs.slurm", runs.str());
  std::ostringstream agg;
  agg << "#!/bin/bash\n"
      << "# gouge study " << study.name << ": aggregation after every array task ended (results.csv, results.h5, figures/).\n"
      << "#SBATCH --job-name=gouge-" << study.name << "-aggregate\n"
      << "#SBATCH --ntasks=1\n"
      << "#SBATCH --output=" << (out / "slurm" / "aggregate.log").string() << "\n"
      << Quote(gouge) << " study " << Quote(file) << " --out " << Quote(out.string()) << " --aggregate-only\n";
  WriteFile(out / "slurm" / "aggregate.slurm", agg.str());
  std::ostringstream submit;
  submit << "#!/bin/sh\n"
         << "# Submits the run array and the aggregation job that waits for it (afterany: failed tasks are\n"
         << "# reported by the aggregation; resubmitting skips finished runs and resumes interrupted ones).\n"
         << "set -e\n"
         << "cd " << Quote((out / "slurm").string()) << "\n"
         << "array=$(sbatch --parsable runs.slurm)\n"
         << "sbatch --dependency=afterany:${array%%;*} aggregate.slurm\n";
  WriteFile(out / "slurm" / "submit.sh", submit.str(), true);
  std::printf("%s", DescribePlan(study, plan).c_str());
  std::printf("slurm: wrote %s/slurm/{runs.slurm,aggregate.slurm,submit.sh}; submit with: sh %s/slurm/submit.sh\n",
              out.c_str(), out.c_str());
}

// scripts/plots/study.py DIR: the figures. Its failure is reported, not fatal (results are written).
int Plot(const std::string& out_dir) {
  const std::string script = std::string(GOUGE_SCRIPTS_DIR) + "/plots/study.py";
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd = python + " " + Quote(script) + " " + Quote(out_dir) + " > " +
                          Quote((fs::path(out_dir) / "figures.log").string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
}

// Rank 0: results from every finished run folder. Returns the number of runs aggregated.
std::size_t Aggregate(const Options& o, const st::Study& study, const st::StudyPlan& plan,
                      const std::vector<bool>& finished, std::string* notes) {
  std::vector<st::StageRecord> records;
  std::size_t used = 0;
  for (std::size_t r = 0; r < plan.runs.size(); ++r) {
    const std::size_t j = plan.runs[r].job;
    if (!finished[j]) continue;
    try {
      for (auto& rec : st::ReadRunRecords(plan.jobs[j].dir, r)) records.push_back(rec);
      ++used;
    } catch (const InputError& e) {
      *notes += "  not aggregated: " + plan.jobs[j].id + ": " + e.what() + "\n";
    }
  }
  const std::vector<st::EnsembleRecord> ens = st::MakeEnsembles(plan, records);
  st::WriteResults(study, plan, records, ens, o.out_dir);
  std::printf("%s", st::SummaryTable(study, ens).c_str());
  std::printf("ensemble: mean over seeds, +- s/sqrt(N) (s: sample std between seeds; one seed: the run's own 1-sigma error of its steady value)\n");
  return used;
}

int Run(const Options& o) {
  const st::Study study = st::ParseStudyFile(o.study_path);
  const st::StudyPlan plan = st::MakePlan(study, o.out_dir);
  if (o.only_run >= static_cast<int>(plan.jobs.size())) {
    throw InputError("command line", "--only-run", std::to_string(o.only_run),
                     "a run index 0.." + std::to_string(plan.jobs.size() - 1) + " (see --dry-run)");
  }
  if (o.dry_run) {
    std::printf("%s%s%s", DescribePlan(study, plan).c_str(), DryRunList(plan).c_str(), Warnings(plan).c_str());
    return 0;
  }
  if (o.slurm) {
    WriteSlurm(o, study, plan);
    return 0;
  }
  const int rank = st::MpiRank();
  const int size = st::MpiSize();
  if (rank == 0) {
    fs::create_directories(o.out_dir);
    fs::copy_file(o.study_path, fs::path(o.out_dir) / "study.toml", fs::copy_options::overwrite_existing);
    if (!o.quiet) {
      std::printf("%s%s  %d MPI rank%s, %d thread%s per run\n", DescribePlan(study, plan).c_str(),
                  Warnings(plan).c_str(), size, size == 1 ? "" : "s", o.threads, o.threads == 1 ? "" : "s");
      std::fflush(stdout);
    }
  }
  std::vector<st::RunJob> jobs = plan.jobs;
  if (o.only_run >= 0) jobs = {plan.jobs[static_cast<std::size_t>(o.only_run)]};
  std::vector<st::JobOutcome> outcomes;
  if (!o.aggregate_only) {
    st::ExecuteOptions eo;
    eo.progress = !o.quiet;
    eo.threads_per_run = o.threads;
    eo.title = study.name;
    outcomes = st::ExecuteJobs(jobs, eo);
  }
  if (rank != 0) return 0;

  // Which folders are finished (from this invocation, or from their markers).
  std::vector<bool> finished(plan.jobs.size(), false);
  for (std::size_t j = 0; j < plan.jobs.size(); ++j) {
    finished[j] = fs::exists(fs::path(plan.jobs[j].dir) / "study_done.json");
  }
  int failed = 0, interrupted = 0;
  double wall = 0.0;
  std::string text;
  int counts[4] = {0, 0, 0, 0};
  for (const auto& out : outcomes) {
    counts[static_cast<int>(out.state)]++;
    wall += out.wall_seconds;
    if (out.state == st::JobOutcome::State::kFailed) {
      ++failed;
      if (out.message.find("interrupted") != std::string::npos) ++interrupted;
      text += "  FAILED " + out.id + ": " + out.message + "\n";
    } else if (!out.message.empty() && out.state != st::JobOutcome::State::kSkipped) {
      text += "  note " + out.id + ": " + out.message + "\n";
    }
  }
  std::string command = "gouge study " + o.study_path + " --out " + o.out_dir;
  if (o.threads != 1) command += " --threads " + std::to_string(o.threads);
  if (o.only_run >= 0) {
    std::printf("study %s: run %d (%s): %s in %.1f s%s\n", study.name.c_str(), o.only_run, jobs[0].id.c_str(),
                st::StateName(outcomes[0].state), outcomes[0].wall_seconds,
                outcomes[0].message.empty() ? "" : ("; " + outcomes[0].message).c_str());
    return outcomes[0].state == st::JobOutcome::State::kFailed ? 1 : 0;
  }
  if (interrupted > 0) {
    std::printf("%sstudy %s: interrupted; finished runs are kept. Resume with: %s\n", text.c_str(), study.name.c_str(),
                command.c_str());
    return 130;
  }
  std::string notes;
  std::size_t used = 0;
  if (study.homogenize) {
    used = Aggregate(o, study, plan, finished, &notes);
  } else {
    notes += "  not aggregated: the study sets homogenize = false\n";
  }
  int plot_rc = -1;
  if (study.homogenize && !o.no_plots && used > 0) plot_rc = Plot(o.out_dir);
  std::printf("%s%s", text.c_str(), notes.c_str());
  if (!o.aggregate_only) {
    std::printf("study %s: %zu runs (%zu folders): %d done, %d resumed, %d skipped (finished before), %d failed; "
                "%.0f s of run wall time over %d rank%s\n",
                study.name.c_str(), plan.runs.size(), plan.jobs.size(), counts[0], counts[2], counts[1], counts[3],
                wall, size, size == 1 ? "" : "s");
  }
  if (used > 0) {
    std::printf("results: %s/results.csv, %s/results.h5 (%zu of %zu runs)\n", o.out_dir.c_str(), o.out_dir.c_str(),
                used, plan.runs.size());
  }
  if (plot_rc == 0) std::printf("figures: %s/figures/*.png\n", o.out_dir.c_str());
  else if (plot_rc > 0) std::printf("figures: scripts/plots/study.py failed (see %s/figures.log)\n", o.out_dir.c_str());
  if (failed > 0) std::printf("rerun to retry the failed runs: %s\n", command.c_str());
  return failed > 0 ? 1 : 0;
}

}  // namespace

void AddStudyCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "study", "a parameter study: every run of a study file (in parallel over MPI ranks, resumable), homogenized, "
               "aggregated into DIR/results.csv and results.h5, plotted into DIR/figures/");
  static Options o;
  cmd->add_option("study", o.study_path, "study file (TOML; data/studies/*.toml)")->required();
  cmd->add_option("--out", o.out_dir, "study folder (run folders in DIR/runs/)")->required();
  cmd->add_flag("--slurm", o.slurm, "write DIR/slurm/ (a job array of one task per run and a dependent aggregation "
                                    "job, and submit.sh) instead of running");
  cmd->add_flag("--dry-run", o.dry_run, "list the runs and exit");
  cmd->add_option("--threads", o.threads, "OpenMP threads per run (default 1: one run per MPI rank and core)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--only-run", o.only_run, "run only the run with this index (--dry-run lists them; Slurm array tasks)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--aggregate-only", o.aggregate_only, "only aggregate and plot what is finished");
  cmd->add_flag("--no-plots", o.no_plots, "do not run scripts/plots/study.py");
  cmd->add_flag("--quiet", o.quiet, "no progress lines");
  cmd->callback([] {
    if (o.slurm && o.dry_run) throw InputError("command line", "--slurm", "", "either --slurm or --dry-run");
    if (o.only_run >= 0 && o.aggregate_only) {
      throw InputError("command line", "--only-run", std::to_string(o.only_run), "either --only-run or --aggregate-only");
    }
    const int code = Run(o);
    if (code != 0) SetExitCode(code);
  });
}

}  // namespace gouge::apps
