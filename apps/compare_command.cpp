// `gouge compare RUN_DIR [--stage K]`: the DEM run and the Cosserat layer fed with its homogenized
// parameters, side by side. Wiring only: it runs `gouge homogenize` (unless params.json is there),
// then `gouge cosserat` on the same layer (height at the start of the stage, the stage's normal
// stress, plate speed and strain), then scripts/plots/compare.py, which writes RUN_DIR/compare/
// (friction.csv, profiles.csv, report.md, friction.png, profiles.png).
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/shell.h"
#include "dem/scene.h"
#include "common/input_error.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;

// Runs one step; `tolerated` is an exit code that still produced the outputs, passed on as `warning`
// (homogenize: 1 = a consistency check failed, reported in its summary; cosserat: 3 = the solve
// stopped early, its results up to the last converged step written).
void RunStep(const std::string& what, const std::string& command, int tolerated = 0, const std::string& warning = "") {
  std::printf("gouge compare: %s\n", what.c_str());
  std::fflush(stdout);
  const int status = std::system(command.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code == 0) return;
  if (tolerated != 0 && code == tolerated) {
    std::printf("gouge compare: WARNING: %s %s (exit code %d)\n", what.c_str(), warning.c_str(), code);
    return;
  }
  throw std::runtime_error(what + " failed (exit code " + std::to_string(code) + "): " + command);
}

// Height at the start of stage k: the first time-series row of that stage.
double StageStartHeight(const fs::path& csv, int k) {
  std::ifstream in(csv);
  if (!in) throw InputError(csv.string(), "", "", "cannot be read");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream h(line);
  for (std::string c; std::getline(h, c, ',');) header.push_back(c);
  int col_stage = -1, col_height = -1;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "stage") col_stage = static_cast<int>(i);
    if (header[i] == "height") col_height = static_cast<int>(i);
  }
  if (col_stage < 0 || col_height < 0) throw InputError(csv.string(), "header", "", "needs stage and height columns");
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream r(line);
    for (std::string c; std::getline(r, c, ',');) cells.push_back(c);
    if (static_cast<int>(cells.size()) > std::max(col_stage, col_height) && std::stoi(cells[col_stage]) == k) {
      return std::stod(cells[col_height]);
    }
  }
  throw InputError(csv.string(), "stage", std::to_string(k), "no time-series row of that stage: the run did not reach it");
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "DEM run and Cosserat layer side by side (runs homogenize and cosserat)");
  static std::string run_dir;
  static int stage = -1, cells = 0;
  static bool rehomogenize = false;
  cmd->add_option("run", run_dir, "run folder of `gouge run`")->required();
  cmd->add_option("--stage", stage, "shear stage to compare (default: the last shear stage)");
  cmd->add_option("--cells", cells, "Cosserat elements (default H0 / (R/4))")->check(CLI::Range(4, 100000));
  cmd->add_flag("--rehomogenize", rehomogenize, "run `gouge homogenize` even if params.json exists");
  cmd->allow_extras();
  cmd->footer("Other arguments go to the Cosserat solve's PETSc, e.g. -cosserat_snes_monitor.");
  cmd->callback([cmd] {
    const fs::path dir(run_dir);
    if (!fs::is_directory(dir)) throw InputError("command line", "run", run_dir, "not a run folder");
    const fs::path scene_path = dir / "scene.toml";
    if (!fs::exists(scene_path)) throw InputError(scene_path.string(), "", "", "missing: not a run folder of `gouge run`");
    const dem::Scene scene = dem::ParseSceneFile(scene_path.string());
    if (stage < 0) {
      for (std::size_t k = 0; k < scene.stages.size(); ++k) {
        if (scene.stages[k].type == dem::StageSpec::Type::kShear) stage = static_cast<int>(k);
      }
    }
    if (stage < 0 || stage >= static_cast<int>(scene.stages.size()) ||
        scene.stages[stage].type != dem::StageSpec::Type::kShear) {
      throw InputError("command line", "--stage", std::to_string(stage),
                       "allowed: the index of a shear stage of " + scene_path.string());
    }
    const dem::StageSpec& st = scene.stages[stage];
    const std::string self = SelfPath();
    const fs::path params = dir / "params.json";
    if (rehomogenize || !fs::exists(params)) {
      RunStep("homogenize", Quote(self) + " homogenize " + Quote(run_dir) + " --stage " + std::to_string(stage), 1,
              "reported failed checks; see its summary");
    }
    const double h0 = StageStartHeight(dir / "timeseries.csv", stage);
    const fs::path cos_dir = dir / "cosserat";
    fs::create_directories(dir / "compare");
    const fs::path toml = dir / "compare" / "cosserat.toml";
    {
      std::ofstream t(toml);
      t.precision(12);
      t << "# the DEM layer of " << run_dir << ", stage " << stage << " (written by gouge compare)\n"
        << "[material]\nheight = " << h0 << "          # m, DEM layer height at the start of the stage\n"
        << "normal_stress = " << st.normal_stress << "   # Pa\n\n"
        << "[loading]\nstrain_max = " << st.strain << "\nvelocity = " << st.velocity << "   # m/s\n"
        << "profiles_at = [" << std::max(0.5 * st.strain, st.strain - 0.02) << ", " << st.strain << "]\n";
    }
    std::string cosserat = Quote(self) + " cosserat " + Quote(params.string()) + " --out " + Quote(cos_dir.string()) +
                           " --config " + Quote(toml.string()) + " --force";
    if (cells > 0) cosserat += " --cells " + std::to_string(cells);
    for (const std::string& e : cmd->remaining()) cosserat += " " + Quote(e);  // PETSc options
    RunStep("cosserat", cosserat, 3,
            "stopped before the end of the stage; the comparison uses the layer where it stopped (cosserat/outcome.json)");
    char v[64];
    std::snprintf(v, sizeof v, "%.12g", st.velocity);
    RunStep("side by side",
            "/usr/bin/python3 " + Quote(std::string(GOUGE_SCRIPTS_DIR) + "/plots/compare.py") + " " + Quote(run_dir) + " " +
                std::to_string(stage) + " " + v);
    std::printf("gouge compare: written %s\n", (dir / "compare").string().c_str());
  });
}

}  // namespace gouge::apps
