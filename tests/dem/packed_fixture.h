// A scene compacted as `gouge run` compacts it (stage 0 only, into a temporary folder that is removed
// afterwards), read back from its restart file: the packed state several DEM tests shear from.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "dem/engine.h"
#include "dem/restart.h"
#include "dem/run.h"
#include "dem/scene.h"

namespace gouge::dem::testing {

/// `tag` keeps the temporary folders of one test binary's scenes apart (the pid those of parallel tests).
inline EngineState PackedByRun(const Scene& scene, const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("gouge_test_packed_" + tag + "_" + std::to_string(::getpid()));
  RunOptions o;
  o.out_dir = dir.string();
  o.force = true;
  o.progress = false;
  o.last_stage = 0;
  RunScene(scene, o);
  EngineState s;
  RunProgress progress;
  ReadRestart((dir / "restart" / "stage_0.restart").string(), HashText(ResolvedSceneToml(scene)), s, progress);
  fs::remove_all(dir);
  return s;
}

}  // namespace gouge::dem::testing
