// `gouge bench throughput SCENE`: compacts the layer (not timed), then times N steps of the first shear
// stage and prints `particle-steps/s: VALUE` last (the figure bench/ compares with LIGGGHTS).
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "apps/commands.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "dem/scene_error.h"

namespace gouge::apps {

void AddBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "benchmarks");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("throughput", "time N steps of the first shear stage after compaction");
  static std::string scene_path, out_dir;
  static long long steps = 20000;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("--steps", steps, "shear steps to time")->check(CLI::Range(1LL, 1000000000LL));
  cmd->add_option("--out", out_dir, "run folder (default: a temporary folder, removed afterwards)");
  cmd->callback([] {
    const dem::Scene scene = dem::ParseSceneFile(scene_path);
    int first_shear = -1;
    for (std::size_t k = 0; k < scene.stages.size() && first_shear < 0; ++k) {
      if (scene.stages[k].type == dem::StageSpec::Type::kShear) first_shear = static_cast<int>(k);
    }
    if (first_shear < 0) throw gouge::SceneError(scene_path, "stages", "", "needs a shear stage to time");
    const bool temporary = out_dir.empty();
    const std::string dir = temporary ? (std::filesystem::temp_directory_path() /
                                         ("gouge-bench-" + std::to_string(::getpid()))).string()
                                      : out_dir;
    dem::RunOptions options;
    options.out_dir = dir;
    options.force = true;
    options.progress = false;
    options.last_stage = first_shear;
    options.max_shear_stage_steps = steps;
    const dem::RunSummary summary = dem::RunScene(scene, options);
    const auto& st = summary.stages.back();
    std::printf("scene %s: %d grains, kernel %s, compaction %lld steps (not timed)\n", scene.name.c_str(),
                scene.count, summary.kernel.c_str(), static_cast<long long>(summary.stages.front().steps));
    std::printf("timed %lld shear steps in %.3f s; mean coordination %.3f contacts per grain\n",
                static_cast<long long>(st.steps), st.wall_seconds, st.coordination_mean);
    if (temporary) std::filesystem::remove_all(dir);
    std::printf("particle-steps/s: %.4g\n", st.steps * static_cast<double>(scene.count) / st.wall_seconds);
  });
}

}  // namespace gouge::apps
