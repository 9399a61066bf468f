// `gouge pipeline [SCENE] --out DIR`: the whole chain from grains to continuum in one command. The DEM
// run (in this process), `gouge homogenize` on it, `gouge compare` (the Cosserat layer fed with the
// homogenized parameters, and the two side by side), then scripts/plots/pipeline.py, which writes
// DIR/report.md (Markdown, plots embedded by relative path) and prints the one-screen summary.
// SCENE omitted: the built-in default, data/scenes/quick.toml of the source tree (GOUGE_DATA_DIR).
// Wiring only; each phase is timed and its wall time goes into the report (DIR/pipeline.json).
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/shell.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "common/input_error.h"
#include "dem/threads.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Phase {
  std::string name;
  double seconds = 0.0;
};

void Announce(int k, int n, const std::string& what) {
  std::printf("gouge pipeline [%d/%d] %s\n", k, n, what.c_str());
  std::fflush(stdout);
}

int ExitCodeOf(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

// Runs `gouge compare` and splits its wall time at the lines it prints when a step starts
// ("gouge compare: cosserat", "gouge compare: side by side"), so that the Cosserat solve and the
// comparison are timed separately. Its output goes to DIR/compare.log and, indented, to stdout.
int RunCompare(const std::string& command, const fs::path& log_path, std::vector<Phase>* phases) {
  std::FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot start: " + command);
  std::ofstream log(log_path);
  auto t = Clock::now();
  std::string current = "Cosserat layer + comparison";  // until the marker lines say otherwise
  char buf[4096];
  auto close_phase = [&](const std::string& next) {
    phases->push_back({current, Since(t)});
    t = Clock::now();
    current = next;
  };
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) {
    const std::string line(buf);
    log << line;
    if (line.rfind("gouge compare: cosserat", 0) == 0) current = "Cosserat layer";
    else if (line.rfind("gouge compare: side by side", 0) == 0) close_phase("comparison");
    if (line.rfind("gouge compare: ", 0) == 0 || line.find("WARNING") != std::string::npos) {
      std::printf("    %s", line.c_str());
      std::fflush(stdout);
    }
  }
  const int code = ExitCodeOf(::pclose(pipe));
  close_phase("");
  return code;
}

}  // namespace

void AddPipelineCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "pipeline", "the whole chain on one scene: DEM run, homogenize, Cosserat layer, comparison, report.md");
  static std::string scene_path, out_dir;
  static bool force = false;
  static int threads = 0;
  cmd->add_option("scene", scene_path,
                  "scene file (TOML); default: the built-in quick scene (data/scenes/quick.toml of the source tree)");
  cmd->add_option("--out", out_dir, "run folder to write (the report is DIR/report.md)")->required();
  cmd->add_flag("--force", force, "overwrite an existing run folder");
  cmd->add_option("--threads", threads, "OpenMP threads of the DEM run (default: OMP_NUM_THREADS or 1)")
      ->check(CLI::Range(1, 1024));
  cmd->callback([] {
    if (threads > 0) dem::SetThreads(threads);
    const std::string path = scene_path.empty() ? std::string(GOUGE_DATA_DIR) + "/scenes/quick.toml" : scene_path;
    if (!fs::exists(path)) throw InputError("command line", "scene", path, "an existing scene file (TOML)");
    const dem::Scene scene = dem::ParseSceneFile(path);
    int last_shear = -1;
    for (std::size_t k = 0; k < scene.stages.size(); ++k) {
      if (scene.stages[k].type == dem::StageSpec::Type::kShear) last_shear = static_cast<int>(k);
    }
    if (last_shear < 0) throw InputError(path, "stages", "", "at least one shear stage (the pipeline compares one)");
    if (!scene.output_hdf5 || scene.snapshot_strain <= 0.0) {
      throw InputError(path, "output.snapshot_strain", scene.output_hdf5 ? "0" : "output.hdf5 = false",
                       "HDF5 snapshots in the shear stages (output.hdf5 = true, output.snapshot_strain > 0): "
                       "homogenize needs them");
    }
    const fs::path dir(out_dir);
    if (fs::exists(dir) && !force) {
      throw InputError("command line", "--out", out_dir, "a folder that does not exist yet (or --force)");
    }
    const auto t_all = Clock::now();
    const int n = 4;
    std::vector<Phase> phases;
    const std::string self = SelfPath();

    // 1. DEM, in this process
    Announce(1, n, "DEM run of " + path + " into " + out_dir);
    std::printf("%s", dem::DescribeScene(scene).c_str());
    std::fflush(stdout);
    auto t = Clock::now();
    dem::RunOptions options;
    options.out_dir = out_dir;
    options.force = force;
    options.progress = true;
    options.command_line = "gouge pipeline " + path + " --out " + out_dir;
    const dem::RunSummary run = dem::RunScene(scene, options);
    phases.push_back({"DEM run", Since(t)});
    std::printf("%s", dem::FormatSummary(scene, run).c_str());
    if (run.stopped) {
      std::fprintf(stderr, "gouge pipeline: the DEM run was interrupted at step %lld; continue it with gouge run "
                           "--resume %s, then gouge compare %s\n",
                   static_cast<long long>(run.steps), out_dir.c_str(), out_dir.c_str());
      SetExitCode(run.stop_signal != 0 ? 128 + run.stop_signal : 1);
      return;
    }

    // 2. homogenize every shear stage (exit 1: a consistency check failed, outputs written)
    Announce(2, n, "homogenize (profiles, steady state, band, checks, params.json)");
    t = Clock::now();
    const std::string homogenize_cmd = Quote(self) + " homogenize " + Quote(out_dir) + " > " +
                                       Quote((dir / "homogenize.log").string()) + " 2>&1";
    const int h = ExitCodeOf(std::system(homogenize_cmd.c_str()));
    phases.push_back({"homogenize", Since(t)});
    if (h != 0 && h != 1) {
      throw std::runtime_error("gouge homogenize failed (exit code " + std::to_string(h) + "); see " +
                               (dir / "homogenize.log").string());
    }
    if (h == 1) std::printf("    WARNING: a homogenize consistency check failed (see the report)\n");

    // 3. the Cosserat layer with those parameters and the side-by-side comparison (gouge compare)
    Announce(3, n, "Cosserat layer and comparison (gouge compare, stage " + std::to_string(last_shear) + ")");
    const std::string compare_cmd = Quote(self) + " compare " + Quote(out_dir) + " --stage " + std::to_string(last_shear);
    const int c = RunCompare(compare_cmd, dir / "compare.log", &phases);
    if (c != 0) {
      throw std::runtime_error("gouge compare failed (exit code " + std::to_string(c) + "); see " +
                               (dir / "compare.log").string());
    }

    // 4. report.md and the summary
    Announce(4, n, "report");
    t = Clock::now();
    nlohmann::json info;
    info["scene"] = path;
    info["scene_name"] = scene.name;
    info["grains"] = scene.count;
    info["stage"] = last_shear;
    info["command"] = options.command_line;
    info["homogenize_exit"] = h;
    info["dem_steps"] = run.steps;
    info["particle_steps_per_second"] = run.particle_steps_per_second;
    info["threads"] = dem::DefaultThreads();
    info["phases"] = nlohmann::json::array();
    for (const Phase& p : phases) info["phases"].push_back({{"name", p.name}, {"seconds", p.seconds}});
    // the report phase's own time and the total are added by the script from these
    info["seconds_before_report"] = Since(t_all);
    {
      std::ofstream j(dir / "pipeline.json");
      j << info.dump(2) << "\n";
      if (!j) throw InputError((dir / "pipeline.json").string(), "", "", "a writable path");
    }
    const std::string report = "/usr/bin/python3 " + Quote(std::string(GOUGE_SCRIPTS_DIR) + "/plots/pipeline.py") + " " +
                               Quote(out_dir);
    const int r = ExitCodeOf(std::system(report.c_str()));
    if (r != 0) throw std::runtime_error("the report script failed (exit code " + std::to_string(r) + "): " + report);
  });
}

}  // namespace gouge::apps
