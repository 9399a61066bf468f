#include "dem/timeseries.h"

#include <cstdio>
#include <stdexcept>
#include <string_view>

namespace gouge::dem {

namespace {

// The integer columns, found by name so that a new column cannot shift them.
constexpr std::size_t ColumnIndex(std::string_view name) {
  for (std::size_t k = 0; k < kTimeseriesColumnCount; ++k)
    if (name == kTimeseriesColumns[k]) return k;
  return kTimeseriesColumnCount;
}
constexpr std::size_t kStepColumn = ColumnIndex("step"), kStageColumn = ColumnIndex("stage");
constexpr std::size_t kBuildsColumn = ColumnIndex("neighbor_builds"), kWatchdogColumn = ColumnIndex("watchdog");
static_assert(kBuildsColumn < kTimeseriesColumnCount && kWatchdogColumn < kTimeseriesColumnCount);

}  // namespace

std::array<double, kTimeseriesColumnCount> RowValues(const TimeseriesRow& r) {
  return {static_cast<double>(r.step), r.time, static_cast<double>(r.stage), r.strain, r.stage_strain, r.height,
          r.top_fx, r.top_fy, r.top_fz, r.bottom_fx, r.bottom_fy, r.bottom_fz, r.mu, r.normal_stress,
          r.shear_stress, r.servo_error, r.ke_translational, r.ke_rotational, r.omega_z_mean, r.omega_z_abs_mean,
          r.omega_abs_mean, r.omega_rms, r.coordination, r.pair_coordination, r.sliding_fraction, r.rolling_fraction, r.plate_work, r.elastic_energy,
          r.dissipated_sliding, r.dissipated_rolling_plastic, r.dissipated_rolling_viscous,
          r.dissipated_normal_viscous, r.dissipated_tangential_viscous, r.energy_residual, r.energy_residual_rel,
          static_cast<double>(r.neighbor_builds), r.spin_ratio, static_cast<double>(r.watchdog)};
}

TimeseriesWriter::TimeseriesWriter(const std::string& path, bool append)
    : out_(path, append ? std::ios::app : std::ios::trunc) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  if (!append) {
    for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) out_ << (k ? "," : "") << kTimeseriesColumns[k];
    out_ << "\n";
    out_.flush();
  }
}

void TimeseriesWriter::Write(const TimeseriesRow& r) {
  const auto values = RowValues(r);
  char buf[40];
  for (std::size_t k = 0; k < values.size(); ++k) {
    // integer columns (step, stage, builds, watchdog) exactly, the rest with 9 significant digits
    const bool integral = k == kStepColumn || k == kStageColumn || k == kBuildsColumn || k == kWatchdogColumn;
    if (integral) std::snprintf(buf, sizeof buf, "%s%lld", k ? "," : "", static_cast<long long>(values[k]));
    else std::snprintf(buf, sizeof buf, "%s%.9g", k ? "," : "", values[k]);
    out_ << buf;
  }
  out_ << "\n";
  out_.flush();
}

}  // namespace gouge::dem
