// `gouge check SCENE`: validate a scene, start it as `gouge run` would (insertion, neighbour grid, first
// force pass; nothing written), print it resolved with its derived numbers and a wall-time estimate
// from a few hundred timed steps.
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <string>

#include "apps/commands.h"
#include "dem/estimate.h"
#include "dem/preflight.h"
#include "dem/run.h"
#include "dem/scene.h"

namespace gouge::apps {

void AddCheckCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print the resolved scene and derived numbers");
  static std::string scene_path;
  static bool no_estimate = false;
  static int steps = 300;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_flag("--no-estimate", no_estimate, "skip the timed steps of the wall-time estimate");
  cmd->add_option("--estimate-steps", steps, "steps timed for the estimate")->check(CLI::Range(10, 100000));
  cmd->callback([] {
    const dem::Scene scene = dem::ParseSceneFile(scene_path);
    std::printf("%s\n", dem::ResolvedSceneToml(scene).c_str());
    std::printf("%s", dem::DescribeScene(scene).c_str());
    // the run's own start: insertion, the neighbour grid and the first force pass
    const dem::PreflightResult pre = dem::PreflightScene(scene);
    std::printf("  start as a run does it: %d grains inserted, %zu pairs in the neighbour list, %.4g grid cells, "
                "engine state about %.3g MB\n",
                pre.grains, pre.pairs, pre.grid_cells, pre.memory_bytes * 1e-6);
    if (!no_estimate) {
      const double sec = dem::MeasureSecondsPerStep(scene, steps);
      double shear_steps = 0.0, compress_steps = 0.0;
      for (const auto& st : scene.stages) {
        if (st.type == dem::StageSpec::Type::kShear) {
          shear_steps += dem::ShearStageSteps(scene, st, dem::PackedHeight(scene));
        } else {
          compress_steps += std::min(st.max_time / scene.dt, 1.0e5);
        }
      }
      std::printf("  timed %d steps on a lattice of %d grains at contact: %.4g s/step, %.4g particle-steps/s\n",
                  steps, scene.count, sec, scene.count / sec);
      std::printf("  predicted wall time: shear %.4g s, compression up to %.4g s (at most 1e5 steps assumed)\n",
                  shear_steps * sec, compress_steps * sec);
    }
    std::printf("scene OK\n");
  });
}

}  // namespace gouge::apps
