#include "homogenize/cosserat_fields.h"

#include <cmath>
#include <limits>

namespace gouge::homogenize {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Levi-Civita symbol.
constexpr double Eps(int i, int j, int k) {
  return static_cast<double>((i - j) * (j - k) * (k - i)) / 2.0;
}
}  // namespace

void CosseratFields::Resize(Eigen::Index n) {
  for (Eigen::ArrayXd* a : {&rho, &nu, &inertia, &d_rho, &d_nu, &d_inertia, &mass_below}) {
    a->setZero(n);
  }
  for (Array3X* a : {&j, &spin, &spin_volume, &d_j, &d_spin, &d_spin_volume, &d_sigma_c_y, &d_mu_c_y,
                     &d_k_y, &d_iwv_y,
                     &plate_force, &plate_couple, &force_density, &torque_density}) {
    a->setZero(3, n);
  }
  for (Array9X* a : {&k, &iwv, &sigma_c, &mu_c}) a->setZero(9, n);
}

void CosseratFields::AddParticle(Eigen::Index g, const ParticleWeight& wt, const ParticleRecord& p) {
  // docs/theory/homogenization.md#fields: every particle field is a kernel-weighted sum over A.
  rho(g) += p.mass * wt.phi;
  nu(g) += p.volume * wt.phi;
  inertia(g) += p.inertia * wt.phi;
  d_rho(g) += p.mass * wt.dphi;
  d_nu(g) += p.volume * wt.dphi;
  d_inertia(g) += p.inertia * wt.dphi;
  for (int i = 0; i < 3; ++i) {
    j(i, g) += p.mass * p.v(i) * wt.phi;
    d_j(i, g) += p.mass * p.v(i) * wt.dphi;
    spin(i, g) += p.inertia * p.w(i) * wt.phi;
    d_spin(i, g) += p.inertia * p.w(i) * wt.dphi;
    spin_volume(i, g) += p.volume * p.w(i) * wt.phi;
    d_spin_volume(i, g) += p.volume * p.w(i) * wt.dphi;
    force_density(i, g) += p.force(i) * wt.phi;
    torque_density(i, g) += p.torque(i) * wt.phi;
    d_k_y(i, g) += p.mass * p.v(i) * p.v(1) * wt.dphi;
    d_iwv_y(i, g) += p.inertia * p.w(i) * p.v(1) * wt.dphi;
    for (int jj = 0; jj < 3; ++jj) {
      k(Tij(i, jj), g) += p.mass * p.v(i) * p.v(jj) * wt.phi;
      iwv(Tij(i, jj), g) += p.inertia * p.w(i) * p.v(jj) * wt.phi;
    }
  }
}

void CosseratFields::AddSegment(Eigen::Index g, const SegmentWeight& wt, const ContactRecord& c) {
  // docs/theory/homogenization.md#fields: sigma^c_ij = (1/A) sum f_i L_j psi; the couple stress of the contact
  // moment plus the moment of f about the running point of the segment, (L x f)_i L_j (alpha psi - psi1).
  const Eigen::Vector3d lxf = c.l.cross(c.f);
  const double lever = c.alpha * wt.psi - wt.psi1;
  const double d_lever = c.alpha * wt.dlpsi - wt.dlpsi1;
  for (int i = 0; i < 3; ++i) {
    for (int jj = 0; jj < 3; ++jj) {
      sigma_c(Tij(i, jj), g) += c.f(i) * c.l(jj) * wt.psi;
      mu_c(Tij(i, jj), g) += (c.m(i) * wt.psi + lxf(i) * lever) * c.l(jj);
    }
    d_sigma_c_y(i, g) += c.f(i) * wt.dlpsi;
    d_mu_c_y(i, g) += c.m(i) * wt.dlpsi + lxf(i) * d_lever;
  }
}

void CosseratFields::AddPlatePoint(Eigen::Index g, double phi_c, const ContactRecord& c) {
  // docs/theory/homogenization.md#fields: the plate enters as a force density t_i and a couple density c_i at y_c.
  for (int i = 0; i < 3; ++i) {
    plate_force(i, g) += c.f(i) * phi_c;
    plate_couple(i, g) += c.m(i) * phi_c;
  }
}

void Profile::ForEachField(
    const std::function<void(std::string_view, std::string_view, Eigen::Ref<Eigen::ArrayXXd>)>& f) {
  f("rho", "kg/m^3", rho);
  f("nu", "1", nu);
  f("mass_below", "kg/m^2", mass_below);
  f("velocity", "m/s", velocity);
  f("micro_rotation_rate", "rad/s", micro_rotation_rate);
  f("micro_rotation_rate_vol", "rad/s", micro_rotation_rate_vol);
  f("sigma_k", "Pa", sigma_k);
  f("sigma_c", "Pa", sigma_c);
  f("sigma", "Pa", sigma);
  f("mu_k", "N/m", mu_k);
  f("mu_c", "N/m", mu_c);
  f("mu", "N/m", mu);
  f("plate_force", "N/m^3", plate_force);
  f("plate_couple", "N/m^2", plate_couple);
  f("velocity_gradient", "1/s", velocity_gradient);
  f("strain_rate", "1/s", strain_rate);
  f("shear_rate", "1/s", shear_rate);
  f("macro_rotation_rate", "rad/s", macro_rotation_rate);
  f("relative_rotation_rate", "rad/s", relative_rotation_rate);
  f("cosserat_strain_rate", "1/s", cosserat_strain_rate);
  f("d_sigma_y", "Pa/m", d_sigma_y);
  f("d_mu_y", "Pa", d_mu_y);
  f("momentum_balance", "N/m^3", momentum_balance);
  f("moment_balance", "N/m^2", moment_balance);
  f("curvature_rate", "rad/(m s)", curvature_rate);
  f("momentum_residual", "N/m^3", momentum_residual);
  f("angular_residual", "N/m^2", angular_residual);
}

void Profile::ForEachField(
    const std::function<void(std::string_view, std::string_view, Eigen::Ref<const Eigen::ArrayXXd>)>& f) const {
  // The mutable visit never writes when the callback only reads.
  const_cast<Profile*>(this)->ForEachField(
      [&f](std::string_view name, std::string_view unit, Eigen::Ref<Eigen::ArrayXXd> a) { f(name, unit, a); });
}

Profile DeriveProfile(const CosseratFields& f, const ProfileGrid& grid, double width,
                      bool has_gradient) {
  Profile p;
  const Eigen::Index n = grid.size();
  p.grid = grid;
  p.width = width;
  p.has_gradient = has_gradient;
  p.rho = f.rho;
  p.nu = f.nu;
  p.mass_below = f.mass_below;
  p.sigma_c = f.sigma_c;
  p.mu_c = f.mu_c;
  p.plate_force = f.plate_force;
  p.plate_couple = f.plate_couple;
  p.velocity.setConstant(3, n, kNaN);
  p.micro_rotation_rate.setConstant(3, n, kNaN);
  p.micro_rotation_rate_vol.setConstant(3, n, kNaN);
  p.sigma_k.setZero(9, n);
  p.mu_k.setZero(9, n);
  p.velocity_gradient.setConstant(9, n, kNaN);
  p.curvature_rate.setConstant(9, n, kNaN);
  Array3X d_w(3, n);
  d_w.setConstant(kNaN);

  for (Eigen::Index g = 0; g < n; ++g) {
    const double r = f.rho(g), in = f.inertia(g), vo = f.nu(g);
    if (r > 0.0) {
      for (int i = 0; i < 3; ++i) p.velocity(i, g) = f.j(i, g) / r;
      for (int i = 0; i < 3; ++i) {
        for (int jj = 0; jj < 3; ++jj) {
          // docs/theory/homogenization.md#fields: sigma^k = -(k - rho V V), symmetric by construction.
          p.sigma_k(Tij(i, jj), g) = -(f.k(Tij(i, jj), g) - r * p.velocity(i, g) * p.velocity(jj, g));
        }
      }
      if (has_gradient) {
        // docs/theory/homogenization.md#fields: quotient rule on analytic gradients, d_y V = (d_y j rho - j d_y rho) / rho^2.
        p.velocity_gradient.col(g).setZero();
        for (int i = 0; i < 3; ++i) {
          p.velocity_gradient(Tij(i, 1), g) = (f.d_j(i, g) * r - f.j(i, g) * f.d_rho(g)) / (r * r);
        }
      }
    }
    if (in > 0.0) {
      for (int i = 0; i < 3; ++i) p.micro_rotation_rate(i, g) = f.spin(i, g) / in;
      if (has_gradient) {
        p.curvature_rate.col(g).setZero();
        for (int i = 0; i < 3; ++i) {
          d_w(i, g) = (f.d_spin(i, g) * in - f.spin(i, g) * f.d_inertia(g)) / (in * in);
          p.curvature_rate(Tij(i, 1), g) = d_w(i, g);  // kappa_dot_iy = d_y W_i (docs/theory/homogenization.md#fields)
        }
      }
      if (r > 0.0) {
        for (int i = 0; i < 3; ++i) {
          for (int jj = 0; jj < 3; ++jj) {
            // docs/theory/homogenization.md#fields: mu^k_ij = -(sum I w_i v_j phi / A - s_i V_j).
            p.mu_k(Tij(i, jj), g) = -(f.iwv(Tij(i, jj), g) - f.spin(i, g) * p.velocity(jj, g));
          }
        }
      }
    }
    if (vo > 0.0) {
      for (int i = 0; i < 3; ++i) p.micro_rotation_rate_vol(i, g) = f.spin_volume(i, g) / vo;
    }
  }
  p.sigma = p.sigma_k + p.sigma_c;
  p.mu = p.mu_k + p.mu_c;

  // Kinematics (docs/theory/homogenization.md#fields), all from the velocity gradient L_ij = d_j V_i and W.
  p.strain_rate.resize(9, n);
  p.cosserat_strain_rate.resize(9, n);
  p.macro_rotation_rate.resize(3, n);
  for (int i = 0; i < 3; ++i) {
    for (int jj = 0; jj < 3; ++jj) {
      p.strain_rate.row(Tij(i, jj)) =
          0.5 * (p.velocity_gradient.row(Tij(i, jj)) + p.velocity_gradient.row(Tij(jj, i)));
      p.cosserat_strain_rate.row(Tij(i, jj)) = p.velocity_gradient.row(Tij(i, jj));
      for (int kk = 0; kk < 3; ++kk) {
        if (Eps(i, jj, kk) != 0.0) {
          p.cosserat_strain_rate.row(Tij(i, jj)) += Eps(i, jj, kk) * p.micro_rotation_rate.row(kk);
        }
      }
    }
  }
  // Omega_dot_k = 1/2 eps_kij d_i V_j = 1/2 eps_kij L_ji.
  p.macro_rotation_rate.setZero();
  for (int kk = 0; kk < 3; ++kk) {
    for (int i = 0; i < 3; ++i) {
      for (int jj = 0; jj < 3; ++jj) {
        if (Eps(kk, i, jj) != 0.0) {
          p.macro_rotation_rate.row(kk) += 0.5 * Eps(kk, i, jj) * p.velocity_gradient.row(Tij(jj, i));
        }
      }
    }
  }
  p.shear_rate = -p.velocity_gradient.row(Tij(0, 1)).transpose();
  p.relative_rotation_rate = p.micro_rotation_rate - p.macro_rotation_rate;

  // Balance residuals C2, C3 (docs/theory/homogenization.md#consistency-checks), per snapshot and to round-off.
  p.momentum_residual = f.d_sigma_c_y + f.plate_force - f.force_density;
  p.momentum_scale = f.d_sigma_c_y.abs().max(f.plate_force.abs()).max(f.force_density.abs());
  Array3X skew(3, n);
  skew.setZero();
  for (int i = 0; i < 3; ++i) {
    for (int jj = 0; jj < 3; ++jj) {
      for (int kk = 0; kk < 3; ++kk) {
        if (Eps(i, jj, kk) != 0.0) skew.row(i) += Eps(i, jj, kk) * f.sigma_c.row(Tij(kk, jj));
      }
    }
  }
  p.angular_residual = f.d_mu_c_y + skew + f.plate_couple - f.torque_density;

  // Total y-gradients: the contact parts are exact (from phi), the kinetic parts follow from the
  // quotient rule, d_y sigma^k_iy = -(d_y k_iy - d_y(rho V_i V_y)), d_y mu^k_iy = -(d_y iwv_iy - d_y(s_i V_y)).
  p.d_sigma_y = f.d_sigma_c_y;
  p.d_mu_y = f.d_mu_c_y;
  for (Eigen::Index g = 0; g < n; ++g) {
    const double r = f.rho(g);
    if (!has_gradient) {
      p.d_sigma_y.col(g).setConstant(kNaN);
      p.d_mu_y.col(g).setConstant(kNaN);
      continue;
    }
    if (!(r > 0.0)) continue;  // no grains: no kinetic part
    const double vy = p.velocity(1, g), dvy = p.velocity_gradient(Tij(1, 1), g);
    for (int i = 0; i < 3; ++i) {
      const double vi = p.velocity(i, g), dvi = p.velocity_gradient(Tij(i, 1), g);
      p.d_sigma_y(i, g) -= f.d_k_y(i, g) - (f.d_rho(g) * vi * vy + r * dvi * vy + r * vi * dvy);
      p.d_mu_y(i, g) -= f.d_iwv_y(i, g) - (f.d_spin(i, g) * vy + f.spin(i, g) * dvy);
    }
  }
  Array3X skew_total(3, n);
  skew_total.setZero();
  for (int i = 0; i < 3; ++i) {
    for (int jj = 0; jj < 3; ++jj) {
      for (int kk = 0; kk < 3; ++kk) {
        if (Eps(i, jj, kk) != 0.0) skew_total.row(i) += Eps(i, jj, kk) * p.sigma.row(Tij(kk, jj));
      }
    }
  }
  p.momentum_balance = p.d_sigma_y + f.plate_force;
  p.moment_balance = p.d_mu_y + skew_total + f.plate_couple;
  p.angular_scale = f.d_mu_c_y.abs().max(skew.abs()).max(f.plate_couple.abs()).max(
      f.torque_density.abs());
  return p;
}

}  // namespace gouge::homogenize
