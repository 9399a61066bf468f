// The coarse-graining loop: CoarseGrain<Coordinates, Kernel, Fields> (after
// MercuryCG CG.h / CG.hcc). Geometry lives here: which grid points a particle or a contact segment
// reaches, and the kernel line integrals along the segment in closed form (docs/theory/homogenization.md#fields).
// Physics (what is multiplied by those weights) lives in the Fields policy (cosserat_fields.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "dem/snapshot.h"
#include "homogenize/cg_kernel.h"
#include "homogenize/coordinates.h"
#include "homogenize/cosserat_fields.h"

namespace gouge::homogenize {

/// Below this |L_y|/w a segment is treated as a point: psi -> phi, psi1 -> phi/2 (docs/theory/homogenization.md#fields).
inline constexpr double kPointSegment = 1e-9;

/// Closed-form line integrals of the kernel along a segment from the particle (u = y - y_p) to its
/// end (u_end = y - y_q or y - y_c, which is u - L_y up to rounding). u_end is passed separately so
/// that the end value phi(u_end) is bit-identical to the one the partner's own pass uses: a kernel
/// with a jump at its cutoff (Gaussian, Heaviside) would otherwise break C2 at grid points that sit
/// exactly one cutoff from a flat plate.
template <CgKernel Kernel>
SegmentWeight SegmentIntegrals(const Kernel& k, double u, double u_end, double l_y) {
  SegmentWeight s;
  const double phi_end = k.phi(u_end);
  if (std::abs(l_y) < kPointSegment * k.width()) {
    s.psi = k.phi(u);
    s.psi1 = 0.5 * s.psi;
  } else {
    const double d_phi = k.Phi(u) - k.Phi(u_end);
    const double d_psi = k.Psi(u) - k.Psi(u_end);
    s.psi = d_phi / l_y;
    // psi1 = int_0^1 s phi(u - s L) ds = [u (Phi(u) - Phi(u-L)) - (Psi(u) - Psi(u-L))] / L^2.
    s.psi1 = (u * d_phi - d_psi) / (l_y * l_y);
  }
  s.dlpsi = k.phi(u) - phi_end;
  s.dlpsi1 = s.psi - phi_end;
  return s;
}

/// Sum of contact forces F_p and torques T_p = sum [(x_c - x_p) x f + m] on every particle, from the
/// contact list alone (used for the right-hand sides of C2 and C3 and for C1's Love-Weber remainder).
inline void ParticleForcesAndTorques(const dem::Snapshot& s, Eigen::Matrix3Xd& force,
                                     Eigen::Matrix3Xd& torque) {
  const auto n = static_cast<Eigen::Index>(s.particles.size());
  force.setZero(3, n);
  torque.setZero(3, n);
  const auto& c = s.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const int p = c.p[k];
    const Eigen::Vector3d f = c.force.col(k), m = c.moment.col(k);
    const Eigen::Vector3d arm_p = c.point.col(k) - s.particles.x.col(p);
    force.col(p) += f;
    torque.col(p) += arm_p.cross(f) + m;
    if (c.partner[k] == dem::PartnerKind::kParticle) {
      const int q = c.q[k];
      // x_c - x_q = (x_c - x_p) - L with L the minimum-image segment; m^q = -m^p (docs/theory/homogenization.md#fields).
      const Eigen::Vector3d arm_q = arm_p - c.branch.col(k);
      force.col(q) -= f;
      torque.col(q) += arm_q.cross(-f) - m;
    }
  }
}

/// The coarse-graining pass over one snapshot.
template <class Coordinates, CgKernel Kernel, class Fields = CosseratFields>
class CoarseGrain {
 public:
  /// kernel: the coarse-graining function; grid: evaluation points (increasing).
  CoarseGrain(Kernel kernel, ProfileGrid grid) : kernel_(kernel), grid_(std::move(grid)) {}

  const Kernel& kernel() const { return kernel_; }
  const ProfileGrid& grid() const { return grid_; }

  /// Raw sums of the fields policy for one snapshot.
  Fields Accumulate(const dem::Snapshot& s) const {
    Fields f;
    f.Resize(grid_.size());
    const double inv_area = 1.0 / Coordinates::Area(s);
    const double grad_scale = Kernel::kHasGradient ? 1.0 / kernel_.GradientMoment() : 0.0;
    Eigen::Matrix3Xd force, torque;
    ParticleForcesAndTorques(s, force, torque);

    const auto& ps = s.particles;
    for (std::size_t p = 0; p < ps.size(); ++p) {
      const double y_p = Coordinates::Resolved(ps.x.col(p));
      ParticleRecord rec;
      rec.mass = ps.mass[p];
      rec.volume = 4.0 / 3.0 * std::numbers::pi * std::pow(ps.radius[p], 3);
      rec.inertia = ps.inertia[p];
      rec.v = ps.v.col(p);
      rec.w = ps.w.col(p);
      rec.force = force.col(p);
      rec.torque = torque.col(p);
      const auto [g0, g1] = Range(y_p, y_p);
      for (Eigen::Index g = g0; g < g1; ++g) {
        const double u = grid_.y(g) - y_p;
        f.AddParticle(g, {kernel_.phi(u) * inv_area, kernel_.dphi(u) * inv_area * grad_scale}, rec);
      }
      for (Eigen::Index g = g0; g < grid_.size(); ++g) {
        f.AddMassBelow(g, (kernel_.Phi(grid_.y(g) - y_p) + 0.5) * inv_area, rec.mass);
      }
    }

    const auto& cs = s.contacts;
    for (std::size_t k = 0; k < cs.size(); ++k) {
      const int p = cs.p[k];
      const Eigen::Vector3d x_p = ps.x.col(p);
      ContactRecord rec;
      rec.f = cs.force.col(k);
      rec.m = cs.moment.col(k);
      rec.l = cs.branch.col(k);
      const bool plate = cs.partner[k] != dem::PartnerKind::kParticle;
      const double l2 = rec.l.squaredNorm();
      // docs/theory/homogenization.md#fields: alpha = (x_c - x_p).L/|L|^2, exactly 1 for plates (L = x_c - x_p).
      rec.alpha = plate ? 1.0 : (l2 > 0.0 ? (cs.point.col(k) - x_p).dot(rec.l) / l2 : 0.5);
      const double y_p = Coordinates::Resolved(x_p);
      const double l_y = rec.l(Coordinates::kResolved);
      // The segment ends at the partner's centre or at the contact point on the plate.
      const double y_end = plate ? y_p + l_y : Coordinates::Resolved(ps.x.col(cs.q[k]));
      const auto [g0, g1] = Range(std::min(y_p, y_end), std::max(y_p, y_end));
      for (Eigen::Index g = g0; g < g1; ++g) {
        SegmentWeight wt = SegmentIntegrals(kernel_, grid_.y(g) - y_p, grid_.y(g) - y_end, l_y);
        wt.psi *= inv_area;
        wt.psi1 *= inv_area;
        wt.dlpsi *= inv_area;
        wt.dlpsi1 *= inv_area;
        f.AddSegment(g, wt, rec);
      }
      if (plate) {
        // The plate force acts at the contact point y_c = y_p + L_y (docs/theory/homogenization.md#fields).
        const auto [h0, h1] = Range(y_end, y_end);
        for (Eigen::Index g = h0; g < h1; ++g) {
          f.AddPlatePoint(g, kernel_.phi(grid_.y(g) - y_end) * inv_area, rec);
        }
      }
    }
    return f;
  }

  /// The derived profile of one snapshot (sections 1.3-1.7).
  Profile Evaluate(const dem::Snapshot& s) const {
    Profile p = DeriveProfile(Accumulate(s), grid_, kernel_.width(), Kernel::kHasGradient);
    p.cutoff = kernel_.cutoff();
    return p;
  }

  /// Window fields between two snapshots matched by particle id (docs/theory/homogenization.md#fields): micro-rotation
  /// increment (inertia-weighted) and displacement (mass-weighted, from unwrapped positions), each
  /// particle placed at its mean height over the window.
  WindowProfile EvaluateWindow(const dem::Snapshot& begin, const dem::Snapshot& end) const {
    WindowProfile wp;
    const Eigen::Index n = grid_.size();
    wp.grid = grid_;
    wp.strain_begin = begin.strain;
    wp.strain_end = end.strain;
    const double inv_area = 1.0 / Coordinates::Area(end);
    const double grad_scale = Kernel::kHasGradient ? 1.0 / kernel_.GradientMoment() : 0.0;
    Eigen::ArrayXd rho = Eigen::ArrayXd::Zero(n), d_rho = rho, iner = rho, d_iner = rho;
    Array3X mu = Array3X::Zero(3, n), d_mu = mu, it = mu, d_it = mu;
    std::unordered_map<std::int64_t, std::size_t> index_of;
    for (std::size_t p = 0; p < begin.particles.size(); ++p) index_of[begin.particles.id[p]] = p;
    const auto& pe = end.particles;
    for (std::size_t p = 0; p < pe.size(); ++p) {
      const auto it_b = index_of.find(pe.id[p]);
      if (it_b == index_of.end()) continue;
      const std::size_t b = it_b->second;
      const Eigen::Vector3d du = pe.unwrapped_x.col(p) - begin.particles.unwrapped_x.col(b);
      const Eigen::Vector3d dth = pe.theta.col(p) - begin.particles.theta.col(b);
      const double y_p = 0.5 * (Coordinates::Resolved(pe.unwrapped_x.col(p)) +
                                Coordinates::Resolved(begin.particles.unwrapped_x.col(b)));
      const double m = pe.mass[p], in = pe.inertia[p];
      const auto [g0, g1] = Range(y_p, y_p);
      for (Eigen::Index g = g0; g < g1; ++g) {
        const double u = grid_.y(g) - y_p;
        const double phi = kernel_.phi(u) * inv_area, dphi = kernel_.dphi(u) * inv_area * grad_scale;
        rho(g) += m * phi;
        d_rho(g) += m * dphi;
        iner(g) += in * phi;
        d_iner(g) += in * dphi;
        mu.col(g) += m * phi * du.array();
        d_mu.col(g) += m * dphi * du.array();
        it.col(g) += in * phi * dth.array();
        d_it.col(g) += in * dphi * dth.array();
      }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    wp.rho = rho;
    for (Array3X* a : {&wp.delta_theta, &wp.delta_u, &wp.d_delta_u, &wp.delta_macro_rotation,
                       &wp.delta_relative_rotation, &wp.d_delta_theta}) {
      a->setConstant(3, n, nan);
    }
    for (Eigen::Index g = 0; g < n; ++g) {
      if (rho(g) > 0.0) {
        wp.delta_u.col(g) = mu.col(g) / rho(g);
        if (Kernel::kHasGradient) {
          wp.d_delta_u.col(g) = (d_mu.col(g) * rho(g) - mu.col(g) * d_rho(g)) / (rho(g) * rho(g));
          // Delta Omega = 1/2 curl Delta U with y derivatives only: (d_y U_z, 0, -d_y U_x) / 2.
          wp.delta_macro_rotation.col(g) << 0.5 * wp.d_delta_u(2, g), 0.0, -0.5 * wp.d_delta_u(0, g);
        }
      }
      if (iner(g) > 0.0) {
        wp.delta_theta.col(g) = it.col(g) / iner(g);
        if (Kernel::kHasGradient) {
          wp.d_delta_theta.col(g) = (d_it.col(g) * iner(g) - it.col(g) * d_iner(g)) / (iner(g) * iner(g));
        }
      }
    }
    wp.delta_relative_rotation = wp.delta_theta - wp.delta_macro_rotation;
    return wp;
  }

 private:
  // Grid points [g0, g1) with y in [lo - c, hi + c], widened by a few ulps: the kernel itself decides
  // at |u| = c, so that a point exactly one cutoff away is treated alike by every pass.
  std::pair<Eigen::Index, Eigen::Index> Range(double lo, double hi) const {
    const double c = kernel_.cutoff() * (1.0 + 1e-12);
    const double* b = grid_.y.data();
    const double* e = b + grid_.y.size();
    const auto g0 = static_cast<Eigen::Index>(std::lower_bound(b, e, lo - c) - b);
    const auto g1 = static_cast<Eigen::Index>(std::upper_bound(b, e, hi + c) - b);
    return {g0, std::max(g0, g1)};
  }

  Kernel kernel_;
  ProfileGrid grid_;
};

/// Default grid of a snapshot for a kernel: spacing w/4 from y_b - c to y_t + c (docs/theory/homogenization.md#coarse-graining).
template <CgKernel Kernel>
ProfileGrid DefaultGrid(const dem::Snapshot& s, const Kernel& k) {
  const auto [yb, yt] = PlateContactHeights(s);
  return MakeProfileGrid(yb, yt, k.width(), k.cutoff());
}

}  // namespace gouge::homogenize
