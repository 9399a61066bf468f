// `gouge run SCENE --out DIR`: the DEM shear cell from a scene file; `gouge run --resume DIR`
// continues an interrupted run from its newest restart file.
#include <csignal>
#include <cstdio>
#include <string>

#include "apps/commands.h"
#include "dem/resume.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/threads.h"

namespace gouge::apps {

void AddRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "run a scene: insert, compress, shear; write the run folder");
  static std::string scene_path, out_dir, resume_dir;
  static bool force = false, quiet = false;
  static long long max_steps = 0;
  static int threads = 0;
  cmd->add_option("scene", scene_path, "scene file (TOML)");
  cmd->add_option("--out", out_dir, "run folder to write");
  cmd->add_option("--resume", resume_dir,
                  "continue the run in this folder from its newest restart (restart/*.restart)");
  cmd->add_flag("--force", force, "overwrite an existing run folder");
  cmd->add_flag("--quiet", quiet, "no progress lines");
  cmd->add_option("--max-steps", max_steps,
                  "stop after this many steps in total, writing restart/latest.restart (testing)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", threads, "OpenMP threads (default: OMP_NUM_THREADS or 1); same trajectory for any count")
      ->check(CLI::Range(1, 1024));
  cmd->callback([] {
    if (threads > 0) dem::SetThreads(threads);
    const bool resume = !resume_dir.empty();
    if (resume && (!scene_path.empty() || !out_dir.empty() || force)) {
      throw InputError("command line", "--resume", resume_dir,
                       "give either --resume DIR (the scene is DIR/scene.toml) or SCENE --out DIR, not both");
    }
    if (!resume && (scene_path.empty() || out_dir.empty())) {
      throw InputError("command line", scene_path.empty() ? "scene" : "--out", "(missing)",
                       "gouge run SCENE --out DIR, or gouge run --resume DIR");
    }
    const dem::Scene scene = resume ? dem::ReadResumeScene(resume_dir) : dem::ParseSceneFile(scene_path);
    if (!resume) {
      std::printf("%s", dem::DescribeScene(scene).c_str());
      std::fflush(stdout);
    }
    dem::RunOptions options;
    options.out_dir = resume ? resume_dir : out_dir;
    options.resume = resume;
    options.force = force;
    options.progress = !quiet;
    options.max_steps = max_steps;
    options.command_line = resume ? "gouge run --resume " + resume_dir : "gouge run " + scene_path + " --out " + out_dir;
    const dem::RunSummary summary = dem::RunScene(scene, options);
    std::printf("%s", dem::FormatSummary(scene, summary).c_str());
    std::printf("run folder: %s\n", options.out_dir.c_str());
    if (summary.stopped && !summary.guard_stop.empty()) {
      std::fprintf(stderr,
                   "gouge: stopped by the watchdog (guards.stop_on_guard = true) at %s. State saved in %s; after "
                   "changing the scene, start a new run (or continue this one unchanged with gouge run --resume %s)\n",
                   summary.guard_stop.c_str(), summary.stop_restart.c_str(), options.out_dir.c_str());
      SetExitCode(3);
    } else if (summary.stopped) {
      const char* why = summary.stop_signal == SIGINT    ? "interrupted by SIGINT"
                        : summary.stop_signal == SIGTERM ? "interrupted by SIGTERM"
                                                         : "stopped at --max-steps";
      std::fprintf(stderr,
                   "gouge: %s at step %lld; time series flushed, state saved in %s; continue with: "
                   "gouge run --resume %s\n",
                   why, static_cast<long long>(summary.steps), summary.stop_restart.c_str(), options.out_dir.c_str());
      // the shell convention for a run ended by a signal, so that scripts see it did not finish
      if (summary.stop_signal != 0) SetExitCode(128 + summary.stop_signal);
    }
  });
}

}  // namespace gouge::apps
