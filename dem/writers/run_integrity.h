// The integrity of a run folder before anything averages over it (`gouge homogenize`): the time series
// rows are in step order, finite, each stage's rows follow the previous stage's, every shear stage with
// rows reached its strain, and the snapshots are the unbroken sequence the run wrote (000000, 000001,
// ... in step order, none missing, none twice). A folder that fails is refused with what was found,
// so that no mean is taken over a gapped, shuffled or cut series.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/scene.h"
#include "dem/writers/timeseries_reader.h"

namespace gouge::dem {

/// Throws InputError naming the file, the row or snapshot, and what is wrong. Returns one line that
/// says what was checked ("timeseries.csv: 210 rows, stages 0-1 complete; 31 snapshots in sequence").
/// snapshot_names: as ListSnapshots gives them; snapshot_steps: the step of each, in the same order.
std::string CheckRunIntegrity(const std::string& dir, const Scene& scene, const TimeseriesTable& ts,
                              const std::vector<std::string>& snapshot_names, const std::vector<std::int64_t>& snapshot_steps);

}  // namespace gouge::dem
