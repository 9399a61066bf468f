// `gouge check SCENE`: validate a scene, start it as `gouge run` would (insertion, neighbour grid, first
// force pass; nothing written), print it resolved with its derived numbers and a wall-time estimate
// from a few hundred timed steps.
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <string>

#include "apps/commands.h"
#include "common/input_error.h"
#include "common/steady_value.h"
#include "dem/estimate.h"
#include "dem/preflight.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "dem/writers/timeseries_reader.h"

namespace gouge::apps {

namespace {
// Per shear stage of a finished run of the scene: mu's steady value (the run summary's and gouge
// homogenize's), and the stage strain, steps and wall time that mu +- precision (1 sigma) needs at
// the stage's measured correlation strain and spread. seconds_per_step <= 0: no wall time.
void PrintPlan(const dem::Scene& scene, const std::string& run_dir, double precision, double first_strain,
               double seconds_per_step) {
  const dem::TimeseriesTable ts = dem::ReadTimeseries(run_dir + "/timeseries.csv");
  const auto& stage = ts.Column("stage");
  std::printf("precision plan from %s (mu +- %.3g, 1 sigma of the stage mean):\n", run_dir.c_str(), precision);
  for (std::size_t k = 0; k < scene.stages.size(); ++k) {
    const dem::StageSpec& st = scene.stages[k];
    if (st.type != dem::StageSpec::Type::kShear) continue;
    std::vector<double> g, mu, h, flagged;
    for (std::size_t i = 0; i < ts.rows(); ++i) {
      if (std::lround(stage[i]) != static_cast<long>(k)) continue;
      if (!g.empty() && first_strain > 0.0 && ts.Column("strain")[i] - g.front() > first_strain + 1e-12) break;
      g.push_back(ts.Column("strain")[i]);
      mu.push_back(PlateFrictionRatio(ts.Column("top_fx")[i], ts.Column("bottom_fx")[i], ts.Column("top_fy")[i],
                                      ts.Column("bottom_fy")[i]));
      h.push_back(ts.Column("height")[i]);
      if (ts.Has("watchdog") && ts.Column("watchdog")[i] != 0.0) flagged.push_back(g.back());
    }
    if (g.size() < 2) {
      std::printf("  stage %zu: no rows in the run\n", k);
      continue;
    }
    const SteadyValue v = RefuseFlaggedWindow(StageSteadyValue(g, mu, h, scene.timeseries_strain), flagged);
    std::printf("  stage %zu: mu_ss %s\n", k, v.Text().c_str());
    const double window = WindowStrainForPrecision(v.spread, v.correlation_strain, precision);
    if (!std::isfinite(window)) {
      std::printf("    no plan: the correlation strain of mu is not resolved in this stage; run it longer\n");
      continue;
    }
    double hmean = 0.0;
    for (double x : h) hmean += x / static_cast<double>(h.size());
    const double need = v.transient_strain + window;
    dem::StageSpec longer = st;
    longer.strain = need;
    const double steps = dem::ShearStageSteps(scene, longer, hmean);
    char wall[96] = "";
    if (seconds_per_step > 0.0) std::snprintf(wall, sizeof wall, ", about %.3g s of wall time at the timed speed", steps * seconds_per_step);
    std::printf("    mu +- %.3g: a steady window of strain %.3g (%.0f correlation strains of %.3g at spread %.3g) after a "
                "transient of %.3g%s: stage strain %.3g, %.3g steps%s\n",
                precision, window, window / v.correlation_strain, v.correlation_strain, v.spread, v.transient_strain,
                v.needed_is_lower_bound ? " or more" : "", need, steps, wall);
  }
}
}  // namespace

void AddCheckCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print the resolved scene and derived numbers");
  static std::string scene_path;
  static bool no_estimate = false;
  static int steps = 300;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_flag("--no-estimate", no_estimate, "skip the timed steps of the wall-time estimate");
  cmd->add_option("--estimate-steps", steps, "steps timed for the estimate")->check(CLI::Range(10, 100000));
  static std::string plan_dir;
  static double precision = 0.01, first_strain = 0.0;
  cmd->add_option("--plan", plan_dir,
                  "a finished run of this scene: per shear stage mu's steady value, correlation strain and "
                  "spread, and the stage strain and wall time mu +- --precision needs");
  cmd->add_option("--precision", precision, "the precision of mu the plan asks for (1 sigma)")
      ->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--plan-first-strain", first_strain,
                  "read only the first STRAIN of each shear stage of the --plan run (what a stage that long gives)")
      ->check(CLI::Range(0.0, 1000.0));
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
      if (!plan_dir.empty()) PrintPlan(scene, plan_dir, precision, first_strain, sec);
    } else if (!plan_dir.empty()) {
      PrintPlan(scene, plan_dir, precision, first_strain, 0.0);
    }
    std::printf("scene OK\n");
  });
}

}  // namespace gouge::apps
