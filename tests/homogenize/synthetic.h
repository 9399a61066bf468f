// Synthetic snapshots for the homogenize tests: grains and contacts placed by hand, so that every
// expected value is a closed form. Nothing here calls the DEM engine.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <numbers>
#include <random>

#include "dem/snapshot.h"

namespace gouge::homogenize::testing {

inline dem::Snapshot EmptySnapshot(double lx, double lz, double y_bottom, double y_top) {
  dem::Snapshot s;
  s.lx = lx;
  s.lz = lz;
  s.y_bottom = y_bottom;
  s.y_top = y_top;
  s.particles.x.resize(3, 0);
  s.particles.v.resize(3, 0);
  s.particles.w.resize(3, 0);
  s.particles.theta.resize(3, 0);
  s.particles.unwrapped_x.resize(3, 0);
  for (Eigen::Matrix3Xd* m : {&s.contacts.force, &s.contacts.moment, &s.contacts.point, &s.contacts.branch}) {
    m->resize(3, 0);
  }
  return s;
}

inline void Append(Eigen::Matrix3Xd& m, const Eigen::Vector3d& v) {
  m.conservativeResize(3, m.cols() + 1);
  m.col(m.cols() - 1) = v;
}

/// Adds a sphere of radius r and solid density rho_s; returns its index.
inline int AddGrain(dem::Snapshot& s, const Eigen::Vector3d& x, double r, double rho_s = 2650.0,
                    const Eigen::Vector3d& v = Eigen::Vector3d::Zero(),
                    const Eigen::Vector3d& w = Eigen::Vector3d::Zero(),
                    const Eigen::Vector3d& theta = Eigen::Vector3d::Zero()) {
  auto& p = s.particles;
  const double m = rho_s * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  p.id.push_back(static_cast<std::int64_t>(p.id.size()));
  Append(p.x, x);
  Append(p.v, v);
  Append(p.w, w);
  Append(p.theta, theta);
  Append(p.unwrapped_x, x);
  p.radius.push_back(r);
  p.mass.push_back(m);
  p.inertia.push_back(0.4 * m * r * r);
  return static_cast<int>(p.radius.size()) - 1;
}

/// Minimum-image difference x_q - x_p in the periodic x and z.
inline Eigen::Vector3d MinImage(const dem::Snapshot& s, Eigen::Vector3d d) {
  d(0) -= s.lx * std::round(d(0) / s.lx);
  d(2) -= s.lz * std::round(d(2) / s.lz);
  return d;
}

/// Particle-particle contact; the contact point sits at x_p + alpha L.
inline int AddPairContact(dem::Snapshot& s, int p, int q, const Eigen::Vector3d& f,
                          const Eigen::Vector3d& m = Eigen::Vector3d::Zero(), double alpha = 0.5) {
  auto& c = s.contacts;
  const Eigen::Vector3d l = MinImage(s, s.particles.x.col(q) - s.particles.x.col(p));
  c.p.push_back(p);
  c.q.push_back(q);
  c.partner.push_back(dem::PartnerKind::kParticle);
  Append(c.force, f);
  Append(c.moment, m);
  Append(c.point, s.particles.x.col(p) + alpha * l);
  Append(c.branch, l);
  c.normal_force.push_back(std::abs(f.dot(l.normalized())));
  c.sliding.push_back(0);
  c.rolling_at_cap.push_back(0);
  return static_cast<int>(c.p.size()) - 1;
}

/// Plate contact at point x_c.
inline int AddPlateContact(dem::Snapshot& s, int p, dem::PartnerKind kind, const Eigen::Vector3d& point,
                           const Eigen::Vector3d& f, const Eigen::Vector3d& m = Eigen::Vector3d::Zero()) {
  auto& c = s.contacts;
  c.p.push_back(p);
  c.q.push_back(-1);
  c.partner.push_back(kind);
  Append(c.force, f);
  Append(c.moment, m);
  Append(c.point, point);
  Append(c.branch, point - s.particles.x.col(p));
  c.normal_force.push_back(std::abs(f(1)));
  c.sliding.push_back(0);
  c.rolling_at_cap.push_back(0);
  return static_cast<int>(c.p.size()) - 1;
}

/// Projects the contact forces and moments onto the set that puts every grain in exact force and
/// torque balance (least change in the Euclidean norm): f <- f - B^T (B B^T)^-1 B f, with B the
/// 6N x 6C equilibrium matrix. Plate contacts are the supports. Returns the imbalance left.
inline double Equilibrate(dem::Snapshot& s) {
  const auto n = static_cast<Eigen::Index>(s.particles.size());
  const auto nc = static_cast<Eigen::Index>(s.contacts.size());
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(6 * n, 6 * nc);
  Eigen::VectorXd u(6 * nc);
  auto skew = [](const Eigen::Vector3d& a) {
    Eigen::Matrix3d m;
    m << 0, -a(2), a(1), a(2), 0, -a(0), -a(1), a(0), 0;
    return m;
  };
  const auto& c = s.contacts;
  for (Eigen::Index k = 0; k < nc; ++k) {
    u.segment<3>(6 * k) = c.force.col(k);
    u.segment<3>(6 * k + 3) = c.moment.col(k);
    const int p = c.p[k];
    const Eigen::Vector3d arm_p = c.point.col(k) - s.particles.x.col(p);
    b.block<3, 3>(6 * p, 6 * k) += Eigen::Matrix3d::Identity();
    b.block<3, 3>(6 * p + 3, 6 * k) += skew(arm_p);
    b.block<3, 3>(6 * p + 3, 6 * k + 3) += Eigen::Matrix3d::Identity();
    if (c.partner[k] == dem::PartnerKind::kParticle) {
      const int q = c.q[k];
      const Eigen::Vector3d arm_q = arm_p - c.branch.col(k);
      b.block<3, 3>(6 * q, 6 * k) -= Eigen::Matrix3d::Identity();
      b.block<3, 3>(6 * q + 3, 6 * k) -= skew(arm_q);
      b.block<3, 3>(6 * q + 3, 6 * k + 3) -= Eigen::Matrix3d::Identity();
    }
  }
  // Pseudo-inverse: a floating cluster of grains makes B B^T singular, but its internal forces
  // already sum to zero, so B u stays in the range.
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> bbt(b * b.transpose());
  u -= b.transpose() * bbt.solve(b * u);
  // One refinement step brings the residual to round-off.
  u -= b.transpose() * bbt.solve(b * u);
  for (Eigen::Index k = 0; k < nc; ++k) {
    s.contacts.force.col(k) = u.segment<3>(6 * k);
    s.contacts.moment.col(k) = u.segment<3>(6 * k + 3);
  }
  return (b * u).cwiseAbs().maxCoeff() / u.cwiseAbs().maxCoeff();  // relative imbalance left
}

/// Random loose packing of n grains of radii in [r_min, r_max] in the box [0,lx) x [y0,y1) x [0,lz)
/// (overlaps allowed: the coarse graining does not care), with neighbours within `reach` in contact
/// and random forces and moments; the lowest and highest grains also touch the plates.
inline dem::Snapshot RandomContactNetwork(std::mt19937& rng, int n, double lx, double lz, double y0,
                                          double y1, double r_min, double r_max, double reach) {
  dem::Snapshot s = EmptySnapshot(lx, lz, y0, y1);
  std::uniform_real_distribution<double> ux(0, lx), uy(y0 + r_max, y1 - r_max), uz(0, lz),
      ur(r_min, r_max), uf(-1, 1);
  auto rand3 = [&](double scale) -> Eigen::Vector3d {
    const double a = uf(rng), b = uf(rng), c = uf(rng);  // fixed evaluation order
    return Eigen::Vector3d(a, b, c) * scale;
  };
  for (int i = 0; i < n; ++i) {
    AddGrain(s, {ux(rng), uy(rng), uz(rng)}, ur(rng), 2650.0, rand3(0.1), rand3(50.0), rand3(1.0));
  }
  std::uniform_real_distribution<double> ua(0.3, 0.7);
  for (int p = 0; p < n; ++p) {
    for (int q = p + 1; q < n; ++q) {
      const Eigen::Vector3d l = MinImage(s, s.particles.x.col(q) - s.particles.x.col(p));
      if (l.norm() < reach) {
        // A compressive normal part plus a random tangential part.
        const Eigen::Vector3d f = -10.0 * l.normalized() + rand3(3.0);
        AddPairContact(s, p, q, f, rand3(1e-3), ua(rng));
      }
    }
    const double yp = s.particles.x(1, p), r = s.particles.radius[p];
    if (yp - y0 < 2.5 * r_max) {
      const Eigen::Vector3d pt(s.particles.x(0, p) + 0.3 * r, y0, s.particles.x(2, p) - 0.2 * r);
      AddPlateContact(s, p, dem::PartnerKind::kBottomPlate, pt, Eigen::Vector3d(2.0, 10.0, 0) + rand3(1.0),
                      rand3(1e-3));
    }
    if (y1 - yp < 2.5 * r_max) {
      const Eigen::Vector3d pt(s.particles.x(0, p) - 0.1 * r, y1, s.particles.x(2, p) + 0.4 * r);
      AddPlateContact(s, p, dem::PartnerKind::kTopPlate, pt, Eigen::Vector3d(-2.0, -10.0, 0) + rand3(1.0),
                      rand3(1e-3));
    }
  }
  return s;
}

}  // namespace gouge::homogenize::testing
