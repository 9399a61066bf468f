// Continuing an interrupted run: which restart file to continue from, and the run folder cut back to
// that point (time-series rows past it removed), so that the resumed run's outputs have no gap and no
// duplicate.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/restart.h"
#include "dem/scene.h"
#include "dem/timeseries.h"

namespace gouge::dem {

/// Reads and checks run_dir/scene.toml for `gouge run --resume run_dir`. Throws InputError naming the
/// folder or file if it is not a run folder.
Scene ReadResumeScene(const std::string& run_dir);

/// The restart of run_dir/restart to continue from: the latest in steps (stage_K.restart or
/// latest.restart; a stage-end file wins a tie). Throws InputError if there is none.
std::string ChooseRestart(const std::string& run_dir);

/// Cuts timeseries.csv back to its complete rows with step <= last_step (rewritten atomically) and
/// returns their values. Throws InputError if the file is missing or its header is not gouge's.
std::vector<std::array<double, kTimeseriesColumnCount>> TruncateTimeseriesCsv(const std::string& path,
                                                                             std::int64_t last_step);

}  // namespace gouge::dem
