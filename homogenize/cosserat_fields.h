// The fields policy of CoarseGrain: what each particle, each contact segment and
// each plate contact point contributes to a profile, and the continuum fields derived from the sums
// (docs/theory/homogenization.md#fields). Geometry (which grid points, which kernel values) lives in
// coarse_grain.h; physics (which products of force, branch and moment) lives here.
//
// Storage: one column per grid point; vectors are 3 rows (x, y, z), tensors 9 rows in row-major
// order, row 3*i + j holds component ij (force-first: i = force/moment component, j = face normal).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <functional>
#include <string_view>

#include "homogenize/coordinates.h"

namespace gouge::homogenize {

using Array3X = Eigen::Array<double, 3, Eigen::Dynamic>;
using Array9X = Eigen::Array<double, 9, Eigen::Dynamic>;

/// Row of tensor component ij in an Array9X.
constexpr int Tij(int i, int j) { return 3 * i + j; }

/// Kernel values for one particle at one grid point, already divided by the area A.
struct ParticleWeight {
  double phi = 0.0;   ///< phi(y - y_p) / A, 1/m^3
  double dphi = 0.0;  ///< d/dy of phi(y - y_p) / A, divided by the kernel's gradient moment, 1/m^4
};

/// What a particle carries into the fields, SI units.
struct ParticleRecord {
  double mass = 0.0, volume = 0.0, inertia = 0.0;
  Eigen::Vector3d v, w;
  Eigen::Vector3d force;   ///< sum of the contact forces on the particle, N
  Eigen::Vector3d torque;  ///< sum of lever-arm torques and contact moments on the particle, N m
};

/// Kernel line integrals along one contact segment at one grid point, divided by A.
struct SegmentWeight {
  double psi = 0.0;     ///< int_0^1 phi(y - y_p - s L_y) ds / A (docs/theory/homogenization.md#fields), 1/m^3
  double psi1 = 0.0;    ///< int_0^1 s phi(y - y_p - s L_y) ds / A (docs/theory/homogenization.md#fields), 1/m^3
  double dlpsi = 0.0;   ///< d/dy (L_y psi) / A = [phi(y - y_p) - phi(y - y_p - L_y)] / A, 1/m^3
  double dlpsi1 = 0.0;  ///< d/dy (L_y psi1) / A = [psi - phi(y - y_p - L_y)] / A, 1/m^3
};

/// What a contact carries into the fields.
struct ContactRecord {
  Eigen::Vector3d f;  ///< force on p, N
  Eigen::Vector3d m;  ///< contact moment on p (no lever arm), N m
  Eigen::Vector3d l;  ///< segment L, m
  double alpha = 0.0; ///< (x_c - x_p).L / |L|^2: where the contact point sits on the segment
};

/// Raw coarse-grained sums (the fields policy). Every member is a density per unit volume.
struct CosseratFields {
  Eigen::ArrayXd rho, nu, inertia;        ///< kg/m^3; solid fraction; sum I_p phi / A, kg/m
  Eigen::ArrayXd d_rho, d_nu, d_inertia;  ///< their y-gradients
  Eigen::ArrayXd mass_below;              ///< (1/A) sum m_p Phi(y - y_p): int rho dy from -inf, kg/m^2
  Array3X j, spin, spin_volume;           ///< momentum kg/(m^2 s); spin I w, kg/(m s); vol-weighted w, 1/s
  Array3X d_j, d_spin, d_spin_volume;     ///< y-gradients
  Array9X k;                              ///< (1/A) sum m v_i v_j phi, Pa
  Array9X iwv;                            ///< (1/A) sum I w_i v_j phi, N/m
  Array3X d_k_y, d_iwv_y;                 ///< d_y k_iy and d_y iwv_iy (kinetic stress gradients)
  Array9X sigma_c;                        ///< contact stress, Pa (docs/theory/homogenization.md#fields)
  Array3X d_sigma_c_y;                    ///< d_y sigma^c_iy, Pa/m
  Array9X mu_c;                           ///< contact couple stress, N/m (docs/theory/homogenization.md#fields)
  Array3X d_mu_c_y;                       ///< d_y mu^c_iy, Pa
  Array3X plate_force;                    ///< t_i, plate force density on the grains, N/m^3
  Array3X plate_couple;                   ///< c_i, plate couple density, N/m^2
  Array3X force_density;                  ///< (1/A) sum F_p phi_p, N/m^3 (right side of C2)
  Array3X torque_density;                 ///< (1/A) sum T_p phi_p, N/m^2 (right side of C3)

  /// Allocates n grid points, all zero.
  void Resize(Eigen::Index n);
  /// Particle contribution at grid point g.
  void AddParticle(Eigen::Index g, const ParticleWeight& wt, const ParticleRecord& p);
  /// Cumulative-mass contribution at grid point g: cdf = (Phi(y - y_p) + 1/2) / A.
  void AddMassBelow(Eigen::Index g, double cdf, double mass) { mass_below(g) += mass * cdf; }
  /// Segment contribution of a contact at grid point g (stress and couple stress).
  void AddSegment(Eigen::Index g, const SegmentWeight& wt, const ContactRecord& c);
  /// Plate contact point contribution at grid point g: phi_c = phi(y - y_c) / A.
  void AddPlatePoint(Eigen::Index g, double phi_c, const ContactRecord& c);
};

/// A coarse-grained profile with every derived field of docs/theory/homogenization.md#fields, on its grid.
struct Profile {
  ProfileGrid grid;
  double width = 0.0;               ///< kernel standard deviation w, m
  double cutoff = 0.0;              ///< kernel cutoff c, m (3w Gaussian, 3.24w Lucy, 1.73w Heaviside)
  /// Lower and upper edge of the bulk: max(3w, c) inside each plate, where no plate kernel reaches
  /// (the Gaussian's cutoff is 3w; Lucy's longer reach would otherwise let the plate edge into the bulk;
  /// docs/theory/homogenization.md, "Consistency checks").
  double BulkLow() const { return grid.y_bottom + std::max(3.0 * width, cutoff); }
  double BulkHigh() const { return grid.y_top - std::max(3.0 * width, cutoff); }
  bool has_gradient = true;         ///< false for the Heaviside kernel (gradients are NaN)
  Eigen::ArrayXd rho, nu;           ///< density kg/m^3, solid fraction
  Eigen::ArrayXd mass_below;        ///< int_{-inf}^y rho dy, kg/m^2
  Array3X velocity;                 ///< V = j/rho, m/s
  Array3X micro_rotation_rate;      ///< W = s / (sum I phi), inertia-weighted, rad/s
  Array3X micro_rotation_rate_vol;  ///< volume-weighted variant, rad/s
  Array9X sigma_k, sigma_c, sigma;  ///< kinetic, contact, total stress, Pa (tension positive)
  Array9X mu_k, mu_c, mu;           ///< kinetic, contact, total couple stress, N/m
  Array3X plate_force;              ///< t_i, N/m^3
  Array3X plate_couple;             ///< c_i, N/m^2
  Array9X velocity_gradient;        ///< L_ij = d_j V_i (only j = y nonzero), 1/s
  Array9X strain_rate;              ///< D = sym(L), 1/s
  Eigen::ArrayXd shear_rate;        ///< gamma_dot = -d_y V_x, 1/s
  Array3X macro_rotation_rate;      ///< Omega_dot_k = 1/2 eps_kij d_i V_j, rad/s
  Array3X relative_rotation_rate;   ///< W - Omega_dot, rad/s
  Array9X cosserat_strain_rate;     ///< gamma_dot_ij = d_j V_i + eps_ijk W_k, 1/s
  Array3X d_sigma_y;                ///< d_y sigma_iy, total (kinetic + contact), Pa/m
  Array3X d_mu_y;                   ///< d_y mu_iy, total, Pa
  Array3X momentum_balance;         ///< d_y sigma_iy + t_i: zero on time average in steady state, N/m^3
  Array3X moment_balance;           ///< d_y mu_iy + eps_ijk sigma_kj + c_i: same for angular momentum, N/m^2
  Array9X curvature_rate;           ///< kappa_dot_ij = d_j W_i, rad/(m s)
  // Balance residuals per point (docs/theory/homogenization.md#consistency-checks), filled by DeriveProfile:
  Array3X momentum_residual;        ///< C2: d_y sigma^c_iy + t_i - (1/A) sum F_p phi_p, N/m^3
  Array3X momentum_scale;           ///< max of the magnitudes of the three C2 terms, N/m^3
  Array3X angular_residual;         ///< C3: d_y mu^c_iy + eps_ijk sigma^c_kj + c_i - (1/A) sum T_p phi_p, N/m^2
  Array3X angular_scale;            ///< max of the magnitudes of the C3 terms, N/m^2
  Eigen::Index size() const { return grid.size(); }

  /// Visits every per-point field as (name, unit, rows, data) so writers and averages need no list.
  void ForEachField(const std::function<void(std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd>)>& f);
  /// Read-only visit, same order.
  void ForEachField(
      const std::function<void(std::string_view, std::string_view, Eigen::Ref<const Eigen::ArrayXXd>)>& f) const;
};

/// Forms the continuum fields from the raw sums (docs/theory/homogenization.md#fields): V = j/rho with the quotient-rule
/// gradient, W = s / (sum I phi), sigma^k = -(k - rho V V), mu^k = -(sum I w v phi - s V), and the
/// C2/C3 residuals. Points with zero density get NaN velocities and rotations.
Profile DeriveProfile(const CosseratFields& f, const ProfileGrid& grid, double width, bool has_gradient);

/// Fields over a strain window [t1, t2] (docs/theory/homogenization.md#fields): micro-rotation increment, displacement.
struct WindowProfile {
  ProfileGrid grid;
  double strain_begin = 0.0, strain_end = 0.0;
  Eigen::ArrayXd rho;                   ///< density of the window-mean positions, kg/m^3
  Array3X delta_theta;                  ///< inertia-weighted Delta Theta, rad
  Array3X delta_u;                      ///< mass-weighted Delta U, m
  Array3X d_delta_u;                    ///< d_y Delta U, 1
  Array3X delta_macro_rotation;         ///< Delta Omega_k = 1/2 eps_kij d_i Delta U_j, rad
  Array3X delta_relative_rotation;      ///< Delta Theta - Delta Omega, rad
  Array3X d_delta_theta;                ///< d_y Delta Theta (curvature increment), rad/m
};

}  // namespace gouge::homogenize
