#include "homogenize/balance_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "homogenize/coarse_grain.h"

namespace gouge::homogenize {

double Integrate(const Eigen::ArrayXd& y, const Eigen::ArrayXd& f) {
  double s = 0.0;
  for (Eigen::Index i = 1; i < y.size(); ++i) {
    const double a = std::isfinite(f(i - 1)) ? f(i - 1) : 0.0;
    const double b = std::isfinite(f(i)) ? f(i) : 0.0;
    s += 0.5 * (a + b) * (y(i) - y(i - 1));
  }
  return s;
}

GlobalStressCheck CheckGlobalStress(const dem::Snapshot& s, const Profile& p, int i) {
  // docs/theory/homogenization.md#consistency-checks, C1: A int sigma^c_iy dy = sum_plate f_i y_c - sum_p F_pi y_p (Love-Weber), and the
  // plate sums split into F^top_i (y_t - y_b) when the grains are in equilibrium.
  GlobalStressCheck r;
  r.component = i;
  const auto& c = s.contacts;
  const auto& x = s.particles.x;
  double f_top = 0.0, fy_top = 0.0, f_bot = 0.0, fy_bot = 0.0, sum_fl = 0.0, plate_moment = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double f = c.force(i, k);
    sum_fl += f * c.branch(1, k);
    if (c.partner[k] == dem::PartnerKind::kParticle) continue;
    const double y_c = x(1, c.p[k]) + c.branch(1, k);
    plate_moment += f * y_c;
    if (c.partner[k] == dem::PartnerKind::kTopPlate) {
      f_top += f;
      fy_top += f * y_c;
    } else {
      f_bot += f;
      fy_bot += f * y_c;
    }
  }
  Eigen::Matrix3Xd force, torque;
  ParticleForcesAndTorques(s, force, torque);
  double fp_y = 0.0;
  for (Eigen::Index q = 0; q < force.cols(); ++q) fp_y += force(i, q) * x(1, q);
  const double area = s.area();
  const double y_t = f_top != 0.0 ? fy_top / f_top : p.grid.y_top;
  const double y_b = f_bot != 0.0 ? fy_bot / f_bot : p.grid.y_bottom;
  r.h_c = y_t - y_b;
  r.plate_traction = f_top / area;
  r.contact_mean = sum_fl / (area * r.h_c);
  r.love_weber_remainder = -fp_y / (area * r.h_c);
  const Eigen::ArrayXd sig = p.sigma.row(Tij(i, 1)).transpose();
  r.profile_mean = Integrate(p.grid.y, sig) / r.h_c;
  const double scale = std::max(std::abs(r.plate_traction), 1e-300);
  // The exact identity: sum_c f_i L_y = sum_plate f_i y_c - sum_p F_pi y_p.
  r.identity_error = std::abs(sum_fl - (plate_moment - fp_y)) / (area * r.h_c * scale);
  r.mismatch = (r.profile_mean - r.plate_traction) / scale;
  return r;
}

BalanceReport CheckBalances(const dem::Snapshot& s, const Profile& p) {
  BalanceReport r;
  auto rel = [](const Array3X& res, const Array3X& scale) {
    double m = 0.0, sc = 0.0;
    for (Eigen::Index g = 0; g < res.cols(); ++g) {
      for (int i = 0; i < 3; ++i) {
        m = std::max(m, std::abs(res(i, g)));
        sc = std::max(sc, scale(i, g));
      }
    }
    return sc > 0.0 ? m / sc : 0.0;
  };
  r.momentum_error = rel(p.momentum_residual, p.momentum_scale);
  r.angular_error = rel(p.angular_residual, p.angular_scale);
  for (double m : s.particles.mass) r.mass_grains += m;
  const double area = s.area();
  const Eigen::Index n = p.size();
  r.mass_profile = area * (p.mass_below(n - 1) - p.mass_below(0));
  r.mass_profile_trapezoid = area * Integrate(p.grid.y, p.rho);
  r.mass_error = r.mass_grains > 0.0 ? std::abs(r.mass_profile - r.mass_grains) / r.mass_grains : 0.0;
  r.shear = CheckGlobalStress(s, p, 0);
  r.normal = CheckGlobalStress(s, p, 1);
  return r;
}

std::string BalanceReport::Summary() const {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "C1 shear : <sigma_xy> = %.6g Pa, F_top_x/A = %.6g Pa, mismatch %+.3e, Love-Weber "
                "remainder %.3g Pa\n"
                "C1 normal: <sigma_yy> = %.6g Pa, F_top_y/A = %.6g Pa, mismatch %+.3e, Love-Weber "
                "remainder %.3g Pa\n"
                "C2 momentum balance: max relative residual %.2e\n"
                "C3 angular momentum balance: max relative residual %.2e\n"
                "C4 mass: profile %.9g kg, grains %.9g kg, relative error %.2e\n",
                shear.profile_mean, shear.plate_traction, shear.mismatch, shear.love_weber_remainder,
                normal.profile_mean, normal.plate_traction, normal.mismatch,
                normal.love_weber_remainder, momentum_error, angular_error, mass_profile, mass_grains,
                mass_error);
  return buf;
}

}  // namespace gouge::homogenize
