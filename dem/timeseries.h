// The run's time series: one row per output step, written to timeseries.csv and flushed as it grows.
// Columns and units are listed once here (kTimeseriesColumns, kTimeseriesUnits) and in docs/reference/run-folder.md.
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace gouge::dem {

struct TimeseriesRow {
  std::int64_t step = 0;
  double time = 0;                 // s
  int stage = 0;
  double strain = 0, stage_strain = 0;
  double height = 0;               // m
  double top_fx = 0, top_fy = 0, top_fz = 0;           // N, force of the grains on the top plate, mean over the interval
  double bottom_fx = 0, bottom_fy = 0, bottom_fz = 0;  // N, same for the bottom plate
  double mu = 0;                   // |top_fx| / |top_fy|
  double normal_stress = 0;        // Pa, top_fy / area
  double shear_stress = 0;         // Pa, |top_fx| / area
  double servo_error = 0;          // (top_fy - target) / target
  double ke_translational = 0, ke_rotational = 0;  // J
  double omega_z_mean = 0;        // rad/s, mean of omega_z
  double omega_z_abs_mean = 0;    // rad/s, mean of |omega_z| (the published studies' "mean angular velocity")
  double omega_abs_mean = 0;      // rad/s, mean of |omega| (all three components)
  double omega_rms = 0;           // rad/s, sqrt of the mean of |omega|^2
  double coordination = 0;         // (2 pair contacts + plate contacts) / grains
  double pair_coordination = 0;    // 2 pair contacts / grains (LIGGGHTS' compute contact/atom, averaged)
  double sliding_fraction = 0, rolling_fraction = 0;
  double plate_work = 0;           // J, cumulative work of plates (and gravity) on the grains
  double elastic_energy = 0;       // J
  double dissipated_sliding = 0, dissipated_rolling_plastic = 0, dissipated_rolling_viscous = 0;
  double dissipated_normal_viscous = 0, dissipated_tangential_viscous = 0;  // J, cumulative
  double energy_residual = 0;      // J: plate_work - kinetic - elastic - dissipated
  double energy_residual_rel = 0;  // energy_residual / max(|plate_work|, kinetic + elastic + dissipated)
  std::int64_t neighbor_builds = 0;
  double spin_ratio = 0;           // omega_rms r50 / max(v_rms, shear rate r50) (watchdog; docs/theory/time-integration.md)
  int watchdog = 0;                // bit flags: 1 ledger drift, 2 spin ratio, 4 non-finite state
};

/// Bits of the `watchdog` column.
inline constexpr int kGuardEnergyDrift = 1;
inline constexpr int kGuardSpin = 2;
inline constexpr int kGuardNonFinite = 4;

inline constexpr std::size_t kTimeseriesColumnCount = 38;

/// Column names, in file order.
inline constexpr std::array<const char*, kTimeseriesColumnCount> kTimeseriesColumns = {
    "step", "time", "stage", "strain", "stage_strain", "height", "top_fx", "top_fy", "top_fz", "bottom_fx",
    "bottom_fy", "bottom_fz", "mu", "normal_stress", "shear_stress", "servo_error", "ke_translational",
    "ke_rotational", "omega_z_mean", "omega_z_abs_mean", "omega_abs_mean", "omega_rms", "coordination",
    "pair_coordination", "sliding_fraction", "rolling_fraction", "plate_work", "elastic_energy",
    "dissipated_sliding", "dissipated_rolling_plastic", "dissipated_rolling_viscous", "dissipated_normal_viscous",
    "dissipated_tangential_viscous", "energy_residual", "energy_residual_rel", "neighbor_builds", "spin_ratio", "watchdog"};

/// SI unit of each column ("1" for dimensionless, counts and ids).
inline constexpr std::array<const char*, kTimeseriesColumnCount> kTimeseriesUnits = {
    "1", "s", "1", "1", "1", "m", "N", "N", "N", "N", "N", "N", "1", "Pa", "Pa", "1", "J", "J", "rad/s", "rad/s",
    "rad/s", "rad/s", "1", "1", "1", "1", "J", "J", "J", "J", "J", "J", "J", "J", "1", "1", "1", "1"};

/// The row's values in column order.
std::array<double, kTimeseriesColumnCount> RowValues(const TimeseriesRow& row);

class TimeseriesWriter {
 public:
  /// Opens path; append = true continues an existing file (resume) without writing the header again.
  TimeseriesWriter(const std::string& path, bool append);
  void Write(const TimeseriesRow& row);

 private:
  std::ofstream out_;
};

}  // namespace gouge::dem
