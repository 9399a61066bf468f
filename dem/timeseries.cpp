#include "dem/timeseries.h"

#include <cstdio>
#include <stdexcept>

namespace gouge::dem {

TimeseriesWriter::TimeseriesWriter(const std::string& path, bool append)
    : out_(path, append ? std::ios::app : std::ios::trunc) {
  if (!out_) throw std::runtime_error("cannot write " + path);
  if (!append) {
    for (std::size_t k = 0; k < kTimeseriesColumns.size(); ++k) out_ << (k ? "," : "") << kTimeseriesColumns[k];
    out_ << ",neighbor_builds\n";
    out_.flush();
  }
}

void TimeseriesWriter::Write(const TimeseriesRow& r) {
  char buf[2048];
  std::snprintf(buf, sizeof(buf),
                "%lld,%.9g,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,"
                "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%lld\n",
                static_cast<long long>(r.step), r.time, r.stage, r.strain, r.stage_strain, r.height, r.top_fx,
                r.top_fy, r.top_fz, r.bottom_fx, r.bottom_fy, r.bottom_fz, r.mu, r.normal_stress, r.shear_stress,
                r.servo_error, r.ke_translational, r.ke_rotational, r.omega_z_mean, r.omega_abs_mean, r.omega_rms,
                r.coordination, r.sliding_fraction, r.rolling_fraction, r.plate_work, r.elastic_energy,
                r.dissipated_sliding, r.dissipated_rolling_plastic, r.dissipated_rolling_viscous,
                r.dissipated_normal_viscous, r.dissipated_tangential_viscous, r.energy_residual,
                r.energy_residual_rel, static_cast<long long>(r.neighbor_builds));
  out_ << buf;
  out_.flush();
}

}  // namespace gouge::dem
