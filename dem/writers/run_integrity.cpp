#include "dem/writers/run_integrity.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/input_error.h"
#include "common/key_schema.h"

namespace gouge::dem {

std::string CheckRunIntegrity(const std::string& dir, const Scene& scene, const TimeseriesTable& ts,
                              const std::vector<std::string>& snapshot_names, const std::vector<std::int64_t>& snapshot_steps) {
  namespace fs = std::filesystem;
  const std::string csv = (fs::path(dir) / "timeseries.csv").string();
  const auto& step = ts.Column("step");
  const auto& stage = ts.Column("stage");
  const auto& stage_strain = ts.Column("stage_strain");
  const int stages = static_cast<int>(scene.stages.size());
  auto row_error = [&](std::size_t i, const std::string& what) {
    // data rows start on line 2 (line 1 is the header)
    throw InputError(csv, "row " + std::to_string(i + 1) + " (line " + std::to_string(i + 2) + ")",
                     "step " + NumberText(step[i], 6), what);
  };
  for (std::size_t i = 0; i < ts.rows(); ++i) {
    for (const auto& name : ts.names()) {
      if (!std::isfinite(ts.Column(name)[i])) {
        row_error(i, "finite values in every column (" + name + " is " + NumberText(ts.Column(name)[i], 6) +
                         "): the run went non-finite or the file was edited; rerun the scene");
      }
    }
    const double k = stage[i];
    if (k != std::floor(k) || k < 0 || k >= stages) {
      row_error(i, "a stage index of the scene (0.." + std::to_string(stages - 1) + "), not " + NumberText(k, 6));
    }
    if (i > 0 && !(step[i] > step[i - 1])) {
      row_error(i, "steps that increase from row to row (the row before is at step " + NumberText(step[i - 1], 6) +
                       "): rows shuffled, repeated or from another run");
    }
    if (i > 0 && k < stage[i - 1]) row_error(i, "stages in order (the row before is in stage " + NumberText(stage[i - 1], 6) + ")");
  }
  // every shear stage with rows reached its strain, except none: a cut stage is not averaged
  int last_stage = -1;
  for (std::size_t i = 0; i < ts.rows(); ++i) {
    const int k = static_cast<int>(stage[i]);
    const bool stage_ends = i + 1 == ts.rows() || static_cast<int>(stage[i + 1]) != k;
    if (stage_ends && scene.stages[static_cast<std::size_t>(k)].type == StageSpec::Type::kShear) {
      const double target = scene.stages[static_cast<std::size_t>(k)].strain;
      if (stage_strain[i] < target - 1e-9 * std::max(1.0, target)) {
        row_error(i, "shear stage " + std::to_string(k) + " complete to its strain " + NumberText(target, 6) +
                         ", but its last row is at strain " + NumberText(stage_strain[i], 6) +
                         ": the run stopped in it (resume it with gouge run --resume) or timeseries.csv was cut");
      }
    }
    last_stage = k;
  }
  // snapshots: named 000000, 000001, ... with steps increasing
  for (std::size_t i = 0; i < snapshot_names.size(); ++i) {
    char expected[32];
    std::snprintf(expected, sizeof expected, "%06zu", i);
    const std::string path = (fs::path(dir) / "snapshots" / (snapshot_names[i] + ".h5")).string();
    if (snapshot_names[i] != expected) {
      throw InputError(path, "snapshot", snapshot_names[i],
                       std::string("the unbroken sequence the run wrote: ") + expected +
                           ".h5 expected here (a snapshot was deleted, renamed or copied in)");
    }
    if (i < snapshot_steps.size() && i > 0 && !(snapshot_steps[i] > snapshot_steps[i - 1])) {
      throw InputError(path, "step", std::to_string(snapshot_steps[i]),
                       "a step after the previous snapshot's (" + std::to_string(snapshot_steps[i - 1]) +
                           "): a snapshot is duplicated or out of order");
    }
  }
  return "run folder checked: timeseries.csv " + std::to_string(ts.rows()) + " rows in step order, finite, stages 0-" +
         std::to_string(std::max(last_stage, 0)) + " complete; " + std::to_string(snapshot_names.size()) +
         " snapshots in sequence";
}

}  // namespace gouge::dem
