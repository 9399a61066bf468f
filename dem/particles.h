// Grain storage, structure of arrays: one column per grain for vectors, one entry per grain for scalars,
// so that the per-grain loops stream through memory. Positions are kept wrapped into the periodic box in x and z; image counters
// give the unwrapped positions.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace gouge::dem {

/// The periodic cell: x in [0, lx), z in [0, lz); y is bounded by the plates.
struct PeriodicBox {
  double lx = 0.0;  ///< m
  double lz = 0.0;  ///< m
  /// Minimum-image difference along a periodic direction of length l.
  static double MinImage(double d, double l) {
    if (d > 0.5 * l) return d - l;
    if (d < -0.5 * l) return d + l;
    return d;
  }
};

struct Particles {
  Eigen::Matrix3Xd x;      ///< position (wrapped in x, z), m
  Eigen::Matrix3Xd v;      ///< velocity, m/s
  Eigen::Matrix3Xd w;      ///< angular velocity, rad/s
  Eigen::Matrix3Xd f;      ///< force, N
  Eigen::Matrix3Xd t;      ///< torque, N m
  Eigen::Matrix3Xd theta;  ///< accumulated rotation vector, rad
  std::vector<int> image_x, image_z;  ///< periodic images crossed
  std::vector<double> r, m, inv_m, inertia, inv_inertia;
  std::vector<std::int64_t> id;
  std::vector<int> size_class;

  int size() const { return static_cast<int>(r.size()); }
  void Resize(int n);
  /// Sets radius, mass and inertia (solid sphere, 2/5 m r^2) of grain i.
  void SetGrain(int i, double radius, double density, int size_class_index);
  /// Position without periodic wrapping.
  Eigen::Vector3d Unwrapped(int i, const PeriodicBox& box) const {
    return x.col(i) + Eigen::Vector3d(image_x[i] * box.lx, 0.0, image_z[i] * box.lz);
  }
  /// Reorders the grains: the grain at index order[k] moves to index k (every per-grain array,
  /// ids included, so that outputs can restore the original order by id).
  /// `scratch` receives the old arrays (kept by the caller so that repeated re-sorts do not allocate).
  void Permute(const std::vector<int>& order, Particles& scratch);
  /// Wraps grain i back into the box, counting images.
  void Wrap(int i, const PeriodicBox& box);
};

}  // namespace gouge::dem
