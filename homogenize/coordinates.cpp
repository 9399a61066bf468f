#include "homogenize/coordinates.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gouge::homogenize {

std::pair<double, double> PlateContactHeights(const dem::Snapshot& s) {
  // docs/theory/homogenization.md#coarse-graining: y_b, y_t are the force-weighted mean heights of the plate contact points. The contact
  // point height is y_p + L_y (the segment ends there), which is what the line integrals use.
  double wb = 0.0, yb = 0.0, wt = 0.0, yt = 0.0;
  const auto& c = s.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.partner[k] == dem::PartnerKind::kParticle) continue;
    const double y_c = s.particles.x(1, c.p[k]) + c.branch(1, k);
    const double f = c.force.col(k).norm();
    if (c.partner[k] == dem::PartnerKind::kBottomPlate) {
      wb += f;
      yb += f * y_c;
    } else {
      wt += f;
      yt += f * y_c;
    }
  }
  return {wb > 0.0 ? yb / wb : s.y_bottom, wt > 0.0 ? yt / wt : s.y_top};
}

ProfileGrid MakeProfileGrid(double y_bottom, double y_top, double width, double cutoff,
                            double spacing) {
  ProfileGrid g;
  g.y_bottom = y_bottom;
  g.y_top = y_top;
  g.spacing = spacing > 0.0 ? spacing : 0.25 * width;
  const double lo = y_bottom - cutoff, hi = y_top + cutoff;
  const auto n = static_cast<Eigen::Index>(std::floor((hi - lo) / g.spacing + 1e-9)) + 1;
  g.y = Eigen::ArrayXd::LinSpaced(n, lo, lo + static_cast<double>(n - 1) * g.spacing);
  g.near_plate.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    g.near_plate(i) = g.y(i) < y_bottom + 2.0 * width || g.y(i) > y_top - 2.0 * width;
  }
  return g;
}

ProfileGrid MakeCoveringGrid(double y_bottom, double y_top, double y_lowest, double y_highest, double width,
                             double cutoff, double spacing) {
  ProfileGrid g = MakeProfileGrid(std::min(y_bottom, y_lowest), std::max(y_top, y_highest), width, cutoff, spacing);
  g.y_bottom = y_bottom;
  g.y_top = y_top;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    g.near_plate(i) = g.y(i) < y_bottom + 2.0 * width || g.y(i) > y_top - 2.0 * width;
  }
  return g;
}

std::pair<double, double> GrainExtent(const dem::Snapshot& s) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    const double y = s.particles.x(1, static_cast<Eigen::Index>(p)), r = s.particles.radius[p];
    lo = std::min(lo, y - r);
    hi = std::max(hi, y + r);
  }
  if (!(lo <= hi)) return {s.y_bottom, s.y_top};
  return {lo, hi};
}

}  // namespace gouge::homogenize
