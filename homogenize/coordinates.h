// Coordinate policy of CoarseGrain (after MercuryCG Coordinates/Y.h): the layer
// profile resolves y and averages over the periodic x and z (docs/theory/homogenization.md#coarse-graining).
#pragma once

#include <Eigen/Core>

#include "dem/snapshot.h"

namespace gouge::homogenize {

/// Resolve y, average over x and z: every contribution is divided by the cross-section area A.
struct YCoordinates {
  /// Index of the resolved Cartesian direction.
  static constexpr int kResolved = 1;
  /// Resolved coordinate of a point, m.
  static double Resolved(const Eigen::Vector3d& x) { return x(kResolved); }
  /// Averaging measure A = Lx Lz of the periodic cross-section, m^2.
  static double Area(const dem::Snapshot& s) { return s.area(); }
};

/// Points at which a profile is evaluated, and what the plates make of them (docs/theory/homogenization.md#coarse-graining).
struct ProfileGrid {
  Eigen::ArrayXd y;                ///< evaluation points, increasing, m
  Eigen::Array<bool, Eigen::Dynamic, 1> near_plate;  ///< within 2w of a plate: density underestimated
  double y_bottom = 0.0;           ///< force-weighted mean height of bottom-plate contact points, m
  double y_top = 0.0;              ///< force-weighted mean height of top-plate contact points, m
  double spacing = 0.0;            ///< grid spacing, m (w/4 by default)
  Eigen::Index size() const { return y.size(); }
};

/// Force-weighted (|f|) mean heights of the plate contact points; falls back to the snapshot's plate
/// surface heights when a plate has no contact. Returns {y_b, y_t}, m.
std::pair<double, double> PlateContactHeights(const dem::Snapshot& s);

/// Grid of spacing w/4 (or `spacing` if > 0) from y_b - c to y_t + c (docs/theory/homogenization.md#coarse-graining); points within
/// 2w of y_b or y_t, or outside [y_b, y_t], are flagged near_plate.
ProfileGrid MakeProfileGrid(double y_bottom, double y_top, double width, double cutoff,
                            double spacing = 0.0);

/// Same, widened so that it also spans [y_lowest - c, y_highest + c]: grains in the valleys of rough
/// plates sit below the force-weighted mean contact height y_b (by up to the tooth height), and a
/// grid that starts at y_b - c would cut their kernels off (C4 then fails by the missing mass).
/// y_bottom, y_top and the near_plate flags are those of MakeProfileGrid.
ProfileGrid MakeCoveringGrid(double y_bottom, double y_top, double y_lowest, double y_highest, double width,
                             double cutoff, double spacing = 0.0);

/// Lowest and highest extent of the grains (y_p -+ r_p) and plate contact points of a snapshot, m.
std::pair<double, double> GrainExtent(const dem::Snapshot& s);

}  // namespace gouge::homogenize
