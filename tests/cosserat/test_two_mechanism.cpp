// Sliding and rolling as two mechanisms (docs/theory/cosserat.md#sliding-and-rolling-mechanisms): at every
// returned point both surfaces hold (F <= 0, = 0 where active), the rolling dissipation is
// dlambda_r mu_rho p, the consistent tangent matches central differences, and the layer's rolling share
// of the dissipation follows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "cosserat/material.h"
#include "helpers.h"

namespace gouge::cosserat {
namespace {

Material TwoMechanisms() {
  Material m;
  m.K = 4e9;
  m.G = 2e9;
  m.Gc = 1e9;
  m.R = 1e-4;
  m.M0 = m.G * m.R * m.R;
  m.mu_peak = 0.6;
  m.mu_ss = 0.45;
  m.gamma_s = 0.01;
  m.beta_peak = 0.2;
  m.gamma_beta = 0.05;
  m.two_mechanism = true;
  m.mu_rho = 0.1;
  return m;
}

Tensor Random(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tensor t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t(i, j) = scale * u(rng);
  return t;
}

double Dot(const Tensor& a, const Tensor& b) { return (a.array() * b.array()).sum(); }

// tau_s and tau_m of a state (the two parts of the invariant, docs/theory/cosserat.md#plasticity)
void Parts(const Material& m, const Tensor& sigma, const Tensor& mu, double* ts, double* tm) {
  const Tensor s = sigma - sigma.trace() / 3.0 * Tensor::Identity();
  *ts = std::sqrt(m.h1 * Dot(s, s) + m.h2 * Dot(s, s.transpose()));
  *tm = std::sqrt(m.h3 * Dot(mu, mu) + m.h4 * Dot(mu, mu.transpose())) / m.R;
}

TEST(TwoMechanisms, BothSurfacesHoldAndRollingDissipatesMuRhoP) {
  const Material m = TwoMechanisms();
  std::mt19937 rng(3);
  int sliding = 0, rolling = 0, both = 0;
  for (int trial = 0; trial < 200; ++trial) {
    PointState n;
    n.sigma = -1e7 * Tensor::Identity() + Random(rng, 1e6);
    n.mu = Random(rng, 3e5 * m.R);
    n.mu -= n.mu.trace() / 3.0 * Tensor::Identity();  // the elastic couple is traceless (L1 = -L2/3)
    const Tensor dg = Random(rng, 2e-3), dk = Random(rng, 1e-3 / m.R);
    const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0);
    if (r.apex) continue;
    double ts, tm;
    Parts(m, r.state.sigma, r.state.mu, &ts, &tm);
    const double p = -r.state.sigma.trace() / 3.0;
    double mu_f, dmu;
    Friction(m, r.state.gp_eq, 0.0, &mu_f, &dmu);
    EXPECT_LE(ts - mu_f * p, 1e-8 * p) << trial;
    EXPECT_LE(tm - m.mu_rho * p, 1e-8 * p) << trial;
    if (r.plastic) {
      ++sliding;
      EXPECT_NEAR(ts, mu_f * p, 1e-8 * p) << trial;
    }
    if (r.rolling) {
      ++rolling;
      EXPECT_NEAR(tm, m.mu_rho * p, 1e-8 * p) << trial;
      const double d_roll = Dot(r.state.mu, r.state.kappa_p - n.kappa_p);
      EXPECT_NEAR(d_roll, r.dlambda_r * m.mu_rho * p, 1e-8 * std::abs(d_roll)) << trial;
      EXPECT_GT(d_roll, 0.0);
      EXPECT_NEAR(r.state.gp_roll - n.gp_roll, r.dlambda_r, 1e-15);
      // rolling changes neither the stress nor the pressure
      EXPECT_NEAR(r.p, p, 1e-9 * p);
    } else {
      EXPECT_EQ(r.state.kappa_p, n.kappa_p);  // sliding alone leaves the plastic curvature
    }
    both += r.plastic && r.rolling;
  }
  EXPECT_GT(sliding, 20);
  EXPECT_GT(rolling, 20);
  EXPECT_GT(both, 5);
  std::printf("  sliding %d, rolling %d, both %d of 200 random steps\n", sliding, rolling, both);
}

TEST(TwoMechanisms, TangentMatchesCentralDifferences) {
  const Material m = TwoMechanisms();
  std::mt19937 rng(11);
  int checked = 0;
  double worst = 0;
  for (int trial = 0; trial < 60; ++trial) {
    PointState n;
    n.sigma = -1e7 * Tensor::Identity() + Random(rng, 1e6);
    n.mu = Random(rng, 3e5 * m.R);
    n.mu -= n.mu.trace() / 3.0 * Tensor::Identity();  // the elastic couple is traceless (L1 = -L2/3)
    n.gp_eq = 0.003;
    const Tensor dg = Random(rng, 2e-3), dk = Random(rng, 1e-3 / m.R);
    const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0);
    if (r.apex || !r.rolling) continue;
    Tangent18 t = FullTangent(m, r);
    const double len = m.R, eps = 1e-7;
    Tangent18 fd;
    for (int c = 0; c < 18; ++c) {
      Tensor gp = dg, gm = dg, kp = dk, km = dk;
      const double step = c < 9 ? eps : eps / len;
      if (c < 9) {
        gp(c / 3, c % 3) += step;
        gm(c / 3, c % 3) -= step;
      } else {
        kp((c - 9) / 3, (c - 9) % 3) += step;
        km((c - 9) / 3, (c - 9) % 3) -= step;
      }
      const ReturnResult a = ReturnMap(m, n, gp, kp, 0.0), b = ReturnMap(m, n, gm, km, 0.0);
      for (int k = 0; k < 9; ++k) {
        fd(k, c) = (a.state.sigma(k / 3, k % 3) - b.state.sigma(k / 3, k % 3)) / (2 * step);
        fd(9 + k, c) = (a.state.mu(k / 3, k % 3) - b.state.mu(k / 3, k % 3)) / (2 * step);
      }
    }
    for (int k = 0; k < 18; ++k)
      for (int c = 0; c < 18; ++c) {
        const double f = (k >= 9 ? 1.0 / len : 1.0) * (c >= 9 ? len : 1.0) / m.G;
        t(k, c) *= f;
        fd(k, c) *= f;
      }
    const double err = (t - fd).norm() / t.norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "trial " << trial << (r.plastic ? " sliding and rolling" : " rolling");
    ++checked;
  }
  EXPECT_GT(checked, 15);
  std::printf("  two-mechanism tangent, worst relative difference to central differences: %.2e over %d points\n", worst,
              checked);
}

// Locked rotation at both plates: curvature in the boundary layers. With two mechanisms tau_m is capped at
// mu_rho p and part of the work goes into rolling; the energy still balances.
TEST(TwoMechanisms, LayerRollsInTheBoundaryLayersAndBalancesEnergy) {
  LayerSetup s = testing::SofteningSetup(100, 1e-4, 0.05);
  s.imperfection = 0;
  s.material.mu_peak = s.material.mu_ss;
  s.material.two_mechanism = true;
  s.material.mu_rho = 0.02;
  Layer1D layer(PETSC_COMM_WORLD, s);
  StepControl c;
  c.dgamma = c.dgamma_max = 2e-3;
  const RunSummary run = RunLayer(layer, testing::To(0.2), c, {}, nullptr);
  const StepRecord& last = run.steps.back();
  EXPECT_GT(last.dissipation_rolling, 1e-4 * last.dissipation);
  EXPECT_LT(last.dissipation_rolling, last.dissipation);
  EXPECT_LT(std::abs(last.energy_balance), 1e-6 * last.work_external);
  // the single surface on the same layer, for the record
  LayerSetup single = s;
  single.material.two_mechanism = false;
  Layer1D one(PETSC_COMM_WORLD, single);
  const RunSummary ref = RunLayer(one, testing::To(0.2), c, {}, nullptr);
  std::printf("  rolling share: two mechanisms %.4f, single surface %.4f\n", last.dissipation_rolling / last.dissipation,
              ref.steps.back().dissipation_rolling / ref.steps.back().dissipation);
}

}  // namespace
}  // namespace gouge::cosserat
