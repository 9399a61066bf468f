// The internal length from the plastic flow rule (docs/theory/cosserat.md#internal-length-from-the-grains):
// on a profile built to obey kappa_dot_zy = (h3 mu_zy + h4 mu_yz) gamma_dot / (2 (h1 + h2) tau_xy R^2),
// InternalLengthFromFlow returns R; points that do not flow are left out.
#include <gtest/gtest.h>

#include <cmath>

#include "homogenize/stage_summary.h"

namespace gouge::homogenize {
namespace {

Profile FlowProfile(double r, int n) {
  Profile p;
  p.grid.y = Eigen::ArrayXd::LinSpaced(n, 0.0, 2e-3);
  p.grid.y_bottom = 0.0;
  p.grid.y_top = 2e-3;
  p.sigma = Array9X::Zero(9, n);
  p.mu = Array9X::Zero(9, n);
  p.curvature_rate = Array9X::Zero(9, n);
  p.shear_rate = Eigen::ArrayXd::Zero(n);
  const std::array<double, 4> h = {2.0 / 3.0, -1.0 / 6.0, 2.0 / 3.0, -1.0 / 6.0};
  for (int g = 0; g < n; ++g) {
    const double eta = p.grid.y(g) / 2e-3;
    const double tau = 5e6;
    p.sigma(Tij(0, 1), g) = p.sigma(Tij(1, 0), g) = -tau;
    p.shear_rate(g) = std::exp(-std::pow((eta - 0.5) / 0.15, 2));  // a band at mid-height
    p.mu(Tij(2, 1), g) = 80.0 * std::sin(2 * M_PI * eta);
    p.mu(Tij(1, 2), g) = 10.0 * std::cos(2 * M_PI * eta);
    const double a = (h[2] * p.mu(Tij(2, 1), g) + h[3] * p.mu(Tij(1, 2), g)) * p.shear_rate(g) / (2 * (h[0] + h[1]) * tau);
    // the plug (rate below a tenth of the peak) carries a curvature rate that breaks the relation
    p.curvature_rate(Tij(2, 1), g) = p.shear_rate(g) > 0.1 ? a / (r * r) : 1e6;
  }
  return p;
}

TEST(InternalLength, RecoversRFromTheFlowRuleOverTheFlowingPoints) {
  const std::array<double, 4> h = {2.0 / 3.0, -1.0 / 6.0, 2.0 / 3.0, -1.0 / 6.0};
  for (double r : {5e-5, 1e-4, 3e-4}) {
    const Profile p = FlowProfile(r, 201);
    EXPECT_NEAR(InternalLengthFromFlow(p, 0.0, 2e-3, h), r, 1e-12 * r);
  }
  // a profile with no couple stress gives no length
  Profile flat = FlowProfile(1e-4, 101);
  flat.mu.setZero();
  EXPECT_TRUE(std::isnan(InternalLengthFromFlow(flat, 0.0, 2e-3, h)));
}

}  // namespace
}  // namespace gouge::homogenize
