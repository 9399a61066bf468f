// The two rigid plates: sawtooth surfaces (ridges along z, periodic in x; equilateral teeth by
// default) or flat planes. The bottom plate is driven along x, the top plate is servo-controlled in y.
// Contact detection is analytic: a sphere touches a facet where its centre projects inside the facet,
// and a ridge tip where its centre lies in the tip's normal wedge, so no contact is counted twice.
#pragma once

#include <Eigen/Core>

#include <cmath>

#include "dem/scene.h"

namespace gouge::dem {

class PlateSurface {
 public:
  /// facing_up: true for the bottom plate (teeth point up into the gap), false for the top plate.
  PlateSurface(Roughness roughness, double lx, double tooth_width, double tooth_height, bool facing_up);

  /// Calls f(feature, n, distance) for every surface feature closer than `reach` to the sphere centre
  /// (cx, cy) when the plate's valley level is at `base_y` and its profile is shifted by `x_offset`.
  /// n is the unit vector from the centre to the closest surface point.
  template <class F>
  void ForEachNear(double cx, double cy, double base_y, double x_offset, double reach, F&& f) const;

  /// Height of the mean surface (half-way up the teeth), m.
  double MeanHeight(double base_y) const { return base_y + sign_ * 0.5 * height_; }
  /// Height of the tooth tips, m.
  double TipHeight(double base_y) const { return base_y + sign_ * height_; }
  /// Number of distinct features (facets and tips, or 1 for a flat plate).
  int FeatureCount() const { return flat_ ? 1 : 3 * teeth_; }
  int teeth() const { return teeth_; }
  double height() const { return height_; }
  double width() const { return width_; }
  bool flat() const { return flat_; }
  bool facing_up() const { return sign_ > 0.0; }

 private:
  double VertexY(long k, double base_y) const { return base_y + ((k & 1) ? sign_ * height_ : 0.0); }
  static long Mod(long a, long b) { return ((a % b) + b) % b; }

  bool flat_;
  double width_, height_, half_;
  double sign_;  // +1 bottom (surface points up), -1 top
  int teeth_;
  double facet_len_;
};

/// A plate's kinematic state.
struct PlateState {
  double base_y = 0.0;    ///< valley level of the profile, m
  double x_offset = 0.0;  ///< displacement of the profile along x, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Vector3d force = Eigen::Vector3d::Zero();     ///< force the grains exert on the plate this step, N
};

template <class F>
void PlateSurface::ForEachNear(double cx, double cy, double base_y, double x_offset, double reach,
                               F&& f) const {
  if (flat_) {
    const double dist = sign_ * (cy - base_y);
    if (dist > 0.0 && dist < reach) f(0, Eigen::Vector3d(0.0, -sign_, 0.0), dist);
    return;
  }
  const double u = cx - x_offset;
  const long s_lo = static_cast<long>(std::floor((u - reach) / half_));
  const long s_hi = static_cast<long>(std::floor((u + reach) / half_));
  const long n_facets = 2L * teeth_;
  for (long s = s_lo; s <= s_hi; ++s) {
    // facet s runs from vertex s to vertex s+1; even s ascend (valley -> tip) for the bottom plate
    const double ax = s * half_, ay = VertexY(s, base_y);
    const double bx = (s + 1) * half_, by = VertexY(s + 1, base_y);
    const double dx = bx - ax, dy = by - ay;
    const double t = ((u - ax) * dx + (cy - ay) * dy) / (facet_len_ * facet_len_);
    if (t >= 0.0 && t <= 1.0) {
      // outward normal: rotate the facet direction so that it points into the gap
      double nx = -dy / facet_len_, ny = dx / facet_len_;
      if (ny * sign_ < 0.0) { nx = -nx; ny = -ny; }
      const double dist = (u - ax) * nx + (cy - ay) * ny;
      if (dist > 0.0 && dist < reach) f(static_cast<int>(Mod(s, n_facets)), Eigen::Vector3d(-nx, -ny, 0.0), dist);
    }
    // tip at vertex s+1 if it is one (odd index): the centre must lie beyond both adjacent facets' ends
    const long k = s + 1;
    if ((k & 1) && t > 1.0) {
      const double cx2 = (k + 1) * half_, cy2 = VertexY(k + 1, base_y);
      const double t_right = ((u - bx) * (cx2 - bx) + (cy - by) * (cy2 - by)) / (facet_len_ * facet_len_);
      if (t_right < 0.0) {
        const double ex = bx - u, ey = by - cy;
        const double dist = std::sqrt(ex * ex + ey * ey);
        if (dist > 0.0 && dist < reach) {
          f(static_cast<int>(n_facets + Mod((k - 1) / 2, teeth_)), Eigen::Vector3d(ex / dist, ey / dist, 0.0), dist);
        }
      }
    }
  }
}

}  // namespace gouge::dem
