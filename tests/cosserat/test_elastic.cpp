// Linear elastic Cosserat layer against closed forms (docs/theory/cosserat.md#closed-form-solutions: elastic boundary layer, patch test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cosserat/exact.h"
#include "helpers.h"

namespace gouge::cosserat {
namespace {

using testing::ElasticSetup;

struct Errors {
  double omega, ux, tau;
};

// One elastic step U = 1e-4 H with omega = 0 at both plates; max nodal errors relative to the
// largest omega, to U, and the relative error of the reaction stress.
Errors SolveBoundaryLayer(int cells) {
  LayerSetup s = ElasticSetup(cells);
  Layer1D layer(PETSC_COMM_WORLD, s);
  const double U = 1e-4 * s.height;
  const SolveInfo info = layer.Solve(U);
  EXPECT_TRUE(info.converged) << info.reason_name;
  layer.Commit();
  const exact::ElasticBoundaryLayer ex{s.material.G, s.material.Gc, s.material.BendingModulus(), s.height, U};
  const Profile p = layer.GatherProfile();
  double e_om = 0, e_ux = 0, om_max = 0;
  for (size_t i = 0; i < p.y.size(); ++i) {
    e_om = std::max(e_om, std::abs(p.omega[i] - ex.Omega(p.y[i])));
    e_ux = std::max(e_ux, std::abs(p.ux[i] - ex.Ux(p.y[i])));
    om_max = std::max(om_max, std::abs(ex.Omega(p.y[i])));
  }
  const Response r = layer.Measure();
  return {e_om / om_max, e_ux / U, std::abs(r.tau + ex.SigmaXY()) / std::abs(ex.SigmaXY())};
}

TEST(CosseratElastic, BoundaryLayerMatchesClosedFormWithSecondOrderConvergence) {
  const int cells[] = {25, 50, 100, 200};
  Errors e[4];
  for (int k = 0; k < 4; ++k) e[k] = SolveBoundaryLayer(cells[k]);
  for (int k = 0; k < 4; ++k)
    std::printf("  N = %3d  h = R/%-5.2f  |omega err|/max = %.3e  |ux err|/U = %.3e  tau err = %.3e\n",
                cells[k], 1e-4 / (2.5e-3 / cells[k]), e[k].omega, e[k].ux, e[k].tau);
  for (int k = 1; k < 4; ++k) {
    const double order_om = std::log2(e[k - 1].omega / e[k].omega);
    const double order_tau = std::log2(e[k - 1].tau / e[k].tau);
    std::printf("  order N=%d->%d: omega %.3f  tau %.3f\n", cells[k - 1], cells[k], order_om, order_tau);
    if (k >= 2) {
      EXPECT_NEAR(order_om, 2.0, 0.15);
      EXPECT_NEAR(order_tau, 2.0, 0.15);
    }
  }
  // At the default mesh h = R/4 (N = 100): stated tolerance 5e-4 on omega, 1e-4 on tau.
  EXPECT_LT(e[2].omega, 5e-4);
  EXPECT_LT(e[2].tau, 1e-4);
  EXPECT_LT(e[3].ux, 1e-4);
}

TEST(CosseratElastic, ClosedFormHasTheStatedLimits) {
  // tau H / U -> G as R -> 0 and -> G + Gc as R -> infinity (docs/theory/cosserat.md#closed-form-solutions: elastic boundary layer).
  const double G = 1e9, Gc = 0.5e9, H = 2.5e-3, U = 1e-7;
  auto modulus = [&](double R) {
    const exact::ElasticBoundaryLayer ex{G, Gc, 4 * G * R * R, H, U};
    return -ex.SigmaXY() * H / U;
  };
  EXPECT_NEAR(modulus(1e-9) / G, 1.0, 1e-5);
  EXPECT_NEAR(modulus(10.0) / (G + Gc), 1.0, 1e-5);
}

TEST(CosseratElastic, PatchTestGivesUniformState) {
  // omega = Omega at both plates: uniform shear, tau = G U / H, sigma^A = 0, mu = 0 (docs/theory/cosserat.md#closed-form-solutions: patch test).
  // kRatio with eta = 1 is the same row as kFollow.
  for (RotationBc bc : {RotationBc::kFollow, RotationBc::kFree, RotationBc::kRatio}) {
    LayerSetup s = ElasticSetup(40);
    s.rotation_bottom = s.rotation_top = bc;
    s.eta_bottom = s.eta_top = 1.0;
    Layer1D layer(PETSC_COMM_WORLD, s);
    const double U = 2e-4 * s.height;
    ASSERT_TRUE(layer.Solve(U).converged);
    layer.Commit();
    const Response r = layer.Measure();
    EXPECT_NEAR(r.tau / (s.material.G * U / s.height), 1.0, 1e-10);
    const Profile p = layer.GatherProfile();
    for (size_t k = 0; k < p.y_gp.size(); ++k) {
      EXPECT_NEAR((p.sigma[9 * k + 1] - p.sigma[9 * k + 3]) / r.tau, 0.0, 1e-9);
      EXPECT_NEAR(p.mu[9 * k + 7] / (r.tau * s.material.R), 0.0, 1e-9);
      EXPECT_NEAR(p.omega_gp[k] - p.Omega_gp[k], 0.0, 1e-9 * U / s.height);
    }
  }
}

}  // namespace
}  // namespace gouge::cosserat
