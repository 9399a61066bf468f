// `gouge run SCENE --out DIR`: the DEM shear cell from a scene file.
#include <cstdio>
#include <string>

#include "apps/commands.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "dem/threads.h"

namespace gouge::apps {

void AddRunCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "run a scene: insert, compress, shear; write the run folder");
  static std::string scene_path, out_dir;
  static bool force = false, quiet = false;
  static long long max_steps = 0;
  static int threads = 0;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("--out", out_dir, "run folder to write")->required();
  cmd->add_flag("--force", force, "overwrite an existing run folder");
  cmd->add_flag("--quiet", quiet, "no progress lines");
  cmd->add_option("--max-steps", max_steps, "stop after this many steps (testing)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", threads, "OpenMP threads (default: OMP_NUM_THREADS or 1); same trajectory for any count")
      ->check(CLI::Range(1, 1024));
  cmd->callback([] {
    if (threads > 0) dem::SetThreads(threads);
    const dem::Scene scene = dem::ParseSceneFile(scene_path);
    std::printf("%s", dem::DescribeScene(scene).c_str());
    std::fflush(stdout);
    dem::RunOptions options;
    options.out_dir = out_dir;
    options.force = force;
    options.progress = !quiet;
    options.max_steps = max_steps;
    options.command_line = "gouge run " + scene_path + " --out " + out_dir;
    const dem::RunSummary summary = dem::RunScene(scene, options);
    std::printf("%s", dem::FormatSummary(scene, summary).c_str());
    std::printf("run folder: %s\n", out_dir.c_str());
  });
}

}  // namespace gouge::apps
