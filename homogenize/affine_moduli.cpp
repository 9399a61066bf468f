#include "homogenize/affine_moduli.h"

#include <cmath>

#include "common/input_error.h"
#include "homogenize/coordinates.h"

namespace gouge::homogenize {

ContactStiffness HertzMindlinStiffness(const HertzMindlinMaterial& m, double r_p, double r_q, double distance) {
  if (!(m.young > 0.0) || !(m.poisson > -1.0 && m.poisson < 0.5)) {
    throw InputError("material", "young, poisson", std::to_string(m.young) + ", " + std::to_string(m.poisson),
                     "young > 0, -1 < poisson < 0.5");
  }
  ContactStiffness c;
  const bool plate = r_q <= 0.0;
  c.overlap = plate ? r_p - distance : r_p + r_q - distance;
  c.r_eff = plate ? r_p : r_p * r_q / (r_p + r_q);
  if (!(c.overlap > 0.0)) return c;
  // Identical materials: 1/E* = 2 (1 - nu^2)/Y, 1/G* = 4 (2 - nu)(1 + nu)/Y (Mindlin 1949; Di Renzo &
  // Di Maio 2004). Tangent stiffnesses of F_n = 4/3 E* sqrt(R*) delta^1.5: k_n = 2 E* a, k_t = 8 G* a.
  const double e_star = m.young / (2.0 * (1.0 - m.poisson * m.poisson));
  const double g_star = m.young / (4.0 * (2.0 - m.poisson) * (1.0 + m.poisson));
  c.contact_radius = std::sqrt(c.r_eff * c.overlap);
  c.k_n = 2.0 * e_star * c.contact_radius;
  c.k_t = 8.0 * g_star * c.contact_radius;
  const double r2 = c.r_eff * c.r_eff;
  c.k_r = m.rolling == RollingStiffness::kAi2011 ? 2.25 * c.k_n * m.rolling_friction * m.rolling_friction * r2
                                                  : c.k_t * r2;
  return c;
}

AffineModuli AffineEstimate(const dem::Snapshot& s, const HertzMindlinMaterial& m, double volume) {
  AffineModuli a;
  if (volume > 0.0) {
    a.volume = volume;
  } else {
    const auto [yb, yt] = PlateContactHeights(s);
    a.volume = s.area() * (yt - yb);
  }
  const auto& c = s.contacts;
  double sxy = 0.0, sxyyx = 0.0, roll = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.partner[k] != dem::PartnerKind::kParticle) continue;  // plates are boundaries, not fabric
    const Eigen::Vector3d l = c.branch.col(k);
    const double len = l.norm();
    const ContactStiffness st =
        HertzMindlinStiffness(m, s.particles.radius[c.p[k]], s.particles.radius[c.q[k]], len);
    if (!(st.overlap > 0.0)) continue;
    const Eigen::Vector3d n = l / len;
    const double l2 = len * len;
    // C_xyxy = sum |L|^2 [(k_n - k_t) n_x^2 n_y^2 + k_t n_y^2], C_xyyx = sum |L|^2 (k_n - k_t) n_x^2 n_y^2.
    const double nn = n(0) * n(0) * n(1) * n(1);
    sxy += l2 * ((st.k_n - st.k_t) * nn + st.k_t * n(1) * n(1));
    sxyyx += l2 * (st.k_n - st.k_t) * nn;
    roll += st.k_r * l2 * n(1) * n(1) * (1.0 - n(2) * n(2));
    ++a.contacts;
  }
  a.g_voigt = 0.5 * (sxy + sxyyx) / a.volume;
  a.gc_voigt = 0.5 * (sxy - sxyyx) / a.volume;
  a.rolling_sum = roll / a.volume;
  return a;
}

}  // namespace gouge::homogenize
