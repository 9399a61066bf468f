// Serial point runner (one process, the points in order). Finished points carry
// accuracy_done.json with a hash of their scene text; a changed scene runs afresh.
#include "apps/point_runner.h"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "dem/restart.h"
#include "dem/resume.h"
#include "dem/run.h"
#include "dem/scene.h"
#include "dem/scene_error.h"
#include "dem/threads.h"

namespace gouge::apps {

namespace {

namespace fs = std::filesystem;
constexpr const char* kDone = "accuracy_done.json";

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string SelfPath() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("gouge") : p.string();
}

}  // namespace

bool IsRootRank() { return true; }

std::vector<PointOutcome> RunPoints(const std::vector<PointJob>& jobs, int threads, const std::string& title) {
  dem::SetThreads(threads);
  std::vector<PointOutcome> out;
  std::size_t index = 0;
  for (const PointJob& job : jobs) {
    ++index;
    PointOutcome o;
    o.id = job.id;
    const fs::path dir(job.dir);
    const std::string hash = std::to_string(dem::HashText(job.scene_text));
    const dem::Scene scene = dem::ParseSceneText(job.scene_text, job.source);
    if (fs::exists(dir / kDone)) {
      nlohmann::json j;
      std::ifstream(dir / kDone) >> j;
      if (j.value("scene_hash", std::string()) == hash) {
        o.ok = true;
        o.skipped = true;
        std::printf("%s: point %zu/%zu %s finished before, skipped\n", title.c_str(), index, jobs.size(), job.id.c_str());
        out.push_back(o);
        continue;
      }
    }
    std::printf("%s: point %zu/%zu %s\n", title.c_str(), index, jobs.size(), job.id.c_str());
    std::fflush(stdout);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      dem::RunOptions ro;
      ro.out_dir = job.dir;
      ro.progress = true;
      ro.command_line = "gouge " + title + ": point " + job.id;
      dem::Scene run_scene = scene;
      bool resume = false;
      if (fs::exists(dir / "restart") && fs::exists(dir / "scene.toml")) {
        try {
          dem::ChooseRestart(job.dir);
          const dem::Scene on_disk = dem::ReadResumeScene(job.dir);
          dem::Scene a = on_disk, b = scene;
          a.source = b.source = "";  // the resolved TOML names its source in a comment
          resume = dem::ResolvedSceneToml(a) == dem::ResolvedSceneToml(b);
          if (resume) run_scene = on_disk;
        } catch (const SceneError&) {
          resume = false;
        }
      }
      ro.resume = resume;
      ro.force = !resume;
      const dem::RunSummary s = dem::RunScene(run_scene, ro);
      if (s.stopped) {
        o.message = "interrupted; run the sweep again to resume";
        out.push_back(o);
        break;
      }
      const std::string cmd = Quote(SelfPath()) + " homogenize " + Quote(job.dir) + " --quiet > " +
                              Quote((dir / "homogenize.log").string()) + " 2>&1";
      const int status = std::system(cmd.c_str());
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      if (code != 0 && code != 1) {
        o.message = "gouge homogenize exited with " + std::to_string(code) + "; see " + (dir / "homogenize.log").string();
      } else {
        o.ok = true;
        if (code == 1) o.message = "homogenize: a consistency check failed";
      }
    } catch (const std::exception& e) {
      o.message = e.what();
    }
    o.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.ok) {
      std::ofstream(dir / kDone) << nlohmann::json{{"id", job.id}, {"scene_hash", hash}, {"message", o.message}}.dump(2);
    }
    out.push_back(o);
  }
  return out;
}

}  // namespace gouge::apps
