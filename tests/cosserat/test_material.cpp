// Unit tests of the material point (docs/theory/cosserat.md: "Elasticity",
// "Plasticity", "Return mapping and consistent tangent", and the flow-rule identities of "Closed-form solutions").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "cosserat/material.h"

namespace gouge::cosserat {
namespace {

Material TestMaterial(bool classical = false, FrictionLaw law = FrictionLaw::kExponential) {
  Material m;
  m.K = 4e9;
  m.G = 2e9;
  m.Gc = classical ? 0.0 : 1e9;
  m.R = classical ? 0.0 : 1e-4;
  m.M0 = m.G * m.R * m.R;
  if (classical) m.h3 = m.h4 = 0.0;
  m.friction_law = law;
  m.mu_peak = 0.6;
  m.mu_ss = 0.45;
  m.gamma_s = 0.01;
  m.mu0 = 0.5;
  m.h_mu = 0.3;
  m.mu_floor = 0.1;
  m.dilatancy_law = DilatancyLaw::kExponential;
  m.beta_peak = 0.2;
  m.gamma_beta = 0.05;
  m.cohesion = 1e5;
  return m;
}

Tensor Random(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tensor t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t(i, j) = scale * u(rng);
  return t;
}

// A committed state inside the yield surface at pressure ~10 MPa, with some plastic history.
PointState RandomState(const Material& m, std::mt19937& rng) {
  PointState n;
  n.sigma = -1e7 * Tensor::Identity() + Random(rng, 1.5e6);
  if (!m.Classical()) n.mu = Random(rng, 1.5e6 * m.R);
  n.gp_eq = 0.003;
  for (int k = 0; k < 20 && YieldFunction(m, n.sigma, n.mu, n.gp_eq, 0.0) > 0; ++k) {
    const Tensor sph = n.sigma.trace() / 3.0 * Tensor::Identity();
    n.sigma = sph + 0.7 * (n.sigma - sph);
    n.mu *= 0.7;
  }
  return n;
}

double Dot(const Tensor& a, const Tensor& b) { return (a.array() * b.array()).sum(); }
Tensor Dev(const Tensor& t) { return t - t.trace() / 3.0 * Tensor::Identity(); }

TEST(CosseratMaterial, GWeightsFollowFromDuality) {
  const Eigen::Vector4d g = Material{}.GWeights();
  EXPECT_NEAR(g[0], 8.0 / 5.0, 1e-14);
  EXPECT_NEAR(g[1], 2.0 / 5.0, 1e-14);
  EXPECT_NEAR(g[2], 8.0 / 5.0, 1e-14);
  EXPECT_NEAR(g[3], 2.0 / 5.0, 1e-14);
}

TEST(CosseratMaterial, InvariantReducesToSqrtJ2ForSymmetricStress) {
  const Material m = TestMaterial();
  Tensor s;
  s << 1, 2, 0, 2, -3, 0.5, 0, 0.5, 2;
  const Tensor d = Dev(s);
  EXPECT_NEAR(ShearInvariant(m, s, Tensor::Zero()), std::sqrt(0.5 * Dot(d, d)), 1e-12);
}

TEST(CosseratMaterial, ElasticTrialIsAccepted) {
  const Material m = TestMaterial();
  PointState n;
  n.sigma = -1e7 * Tensor::Identity();
  Tensor dg = Tensor::Zero(), dk = Tensor::Zero();
  dg(0, 1) = 1e-4;
  dk(2, 1) = 1.0;
  const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0);
  EXPECT_FALSE(r.plastic);
  EXPECT_NEAR((r.state.sigma - n.sigma - ElasticStress(m, dg)).norm(), 0.0, 1e-6);
  // mu_zy = M kappa_zy with M = M0 (L2 + L3)/2 = 4 G R^2 (docs/theory/cosserat.md#elasticity).
  EXPECT_NEAR(r.state.mu(2, 1), 4.0 * m.G * m.R * m.R, 1e-9);
  // sigma_xy - sigma_yx = 4 Gc (omega - Omega) in 1D: here gamma_xy = 1e-4, gamma_yx = 0.
  EXPECT_NEAR(r.state.sigma(0, 1) - r.state.sigma(1, 0), 2.0 * m.Gc * 1e-4, 1e-3);
}

TEST(CosseratMaterial, TensionReturnsToApex) {
  const Material m = TestMaterial();
  PointState n;
  n.sigma = -1e5 * Tensor::Identity();
  Tensor dg = 1e-2 * Tensor::Identity();
  dg(0, 1) = 1e-3;
  const ReturnResult r = ReturnMap(m, n, dg, Tensor::Zero(), 0.0);
  EXPECT_TRUE(r.plastic);
  EXPECT_TRUE(r.apex);
}

class ReturnMapRandom : public ::testing::TestWithParam<int> {};

TEST_P(ReturnMapRandom, FlowRuleIdentitiesHold) {
  const int variant = GetParam();
  const Material m = TestMaterial(variant == 1, variant == 2 ? FrictionLaw::kLinear : FrictionLaw::kExponential);
  std::mt19937 rng(1234 + variant);
  int plastic = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const PointState n = RandomState(m, rng);
    const Tensor dg = Random(rng, 2e-3);
    const Tensor dk = m.Classical() ? Tensor(Tensor::Zero()) : Random(rng, 2e-3 / m.R);
    const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0);
    if (!r.plastic || r.apex) continue;
    ++plastic;
    const PointState& s = r.state;
    const double scale = 1e7;
    // Consistency F = 0 at the end of the step, with the invariant written from h directly.
    EXPECT_NEAR(YieldFunction(m, s.sigma, s.mu, s.gp_eq, 0.0) / scale, 0.0, 1e-11);
    EXPECT_NEAR(ShearInvariant(m, s.sigma, s.mu), r.tau, 1e-9 * scale);
    const Tensor dgp = s.gamma_p - n.gamma_p, dkp = s.kappa_p - n.kappa_p;
    // Elastic part: sigma = sigma_tr - C : dgamma^p, mu = mu_tr - B : dkappa^p.
    EXPECT_NEAR((s.sigma - (n.sigma + ElasticStress(m, dg - dgp))).norm() / scale, 0.0, 1e-12);
    if (!m.Classical()) {
      EXPECT_NEAR((s.mu - (n.mu + ElasticCouple(m, dk - dkp))).norm() / (scale * m.R), 0.0, 1e-12);
    }
    // Duality: gamma^p_eq increment with the g weights equals dlambda; volumetric part beta dlambda.
    const Eigen::Vector4d g = m.GWeights();
    const Tensor e = Dev(dgp);
    double eq2 = g[0] * Dot(e, e) + g[1] * Dot(e, e.transpose());
    if (!m.Classical()) eq2 += m.R * m.R * (g[2] * Dot(dkp, dkp) + g[3] * Dot(dkp, dkp.transpose()));
    EXPECT_NEAR(std::sqrt(eq2), r.dlambda, 1e-10 * r.dlambda);
    EXPECT_NEAR(s.gp_eq - n.gp_eq, r.dlambda, 1e-15);
    EXPECT_NEAR(dgp.trace(), r.beta * r.dlambda, 1e-12 * r.dlambda + 1e-18);
    // Dissipation sigma:dgamma^p + mu:dkappa^p = dlambda (tau - beta p) >= 0.
    const double diss = Dot(s.sigma, dgp) + Dot(s.mu, dkp);
    EXPECT_NEAR(diss, r.dlambda * (r.tau - r.beta * r.p), 1e-9 * std::abs(diss) + 1e-12);
    EXPECT_GE(diss, 0.0);
  }
  EXPECT_GT(plastic, 20);
}

TEST_P(ReturnMapRandom, TangentMatchesCentralDifferences) {
  const int variant = GetParam();
  const Material m = TestMaterial(variant == 1, variant == 2 ? FrictionLaw::kLinear : FrictionLaw::kExponential);
  std::mt19937 rng(99 + variant);
  int checked = 0;
  double worst = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const PointState n = RandomState(m, rng);
    const Tensor dg = Random(rng, 2e-3);
    const Tensor dk = m.Classical() ? Tensor(Tensor::Zero()) : Random(rng, 2e-3 / m.R);
    const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0);
    if (r.apex) continue;
    const Tangent18 t = FullTangent(m, r);
    // Dimensionless comparison: kappa columns times 1/R, mu rows divided by R, all over G.
    const double len = m.Classical() ? 1.0 : m.R;
    const double eps = 1e-7;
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
      for (int i = 0; i < 9; ++i) {
        fd(i, c) = (a.state.sigma(i / 3, i % 3) - b.state.sigma(i / 3, i % 3)) / (2 * step);
        fd(9 + i, c) = (a.state.mu(i / 3, i % 3) - b.state.mu(i / 3, i % 3)) / (2 * step);
      }
    }
    if (m.Classical()) {
      fd.block<9, 18>(9, 0).setZero();
      fd.block<18, 9>(0, 9).setZero();
    }
    Tangent18 scaled = t, scaled_fd = fd;
    for (int i = 0; i < 18; ++i)
      for (int c = 0; c < 18; ++c) {
        const double f = (i >= 9 ? 1.0 / len : 1.0) * (c >= 9 ? len : 1.0) / m.G;
        scaled(i, c) *= f;
        scaled_fd(i, c) *= f;
      }
    const double err = (scaled - scaled_fd).norm() / scaled.norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "trial " << trial << (r.plastic ? " plastic" : " elastic");
    // The assembled 4x4 block is the matching part of the full tangent.
    const Eigen::Matrix4d b4 = LayerTangent(m, r);
    const int rows[4] = {1, 3, 4, 9 + 7}, cols[4] = {1, 3, 4, 9 + 7};
    for (int i = 0; i < 4; ++i)
      for (int c = 0; c < 4; ++c) EXPECT_DOUBLE_EQ(b4(i, c), t(rows[i], cols[c]));
    ++checked;
  }
  EXPECT_GT(checked, 20);
  RecordProperty("worst_relative_error", std::to_string(worst));
  std::printf("  variant %d: worst relative tangent error %.2e over %d states\n", variant, worst, checked);
}

// Brute-force backward Euler on the full system: unknowns sigma (9), mu (9), dgamma^p (9),
// dkappa^p (9), dlambda (1), Newton with a finite-difference Jacobian. Independent of the scaled
// return map: it uses the flow rule and the yield function as written in 3.4.
bool BruteForce(const Material& m, const PointState& n, const Tensor& dg, const Tensor& dk,
                PointState* out, double* dlambda) {
  using Vec = Eigen::Matrix<double, 37, 1>;
  const double len = m.Classical() ? 1.0 : m.R;
  const Tensor sig_tr = n.sigma + ElasticStress(m, dg);
  const Tensor mu_tr = m.Classical() ? Tensor(Tensor::Zero()) : Tensor(n.mu + ElasticCouple(m, dk));
  auto unpack = [&](const Vec& z, Tensor* s, Tensor* mu, Tensor* gp, Tensor* kp, double* dl) {
    for (int i = 0; i < 9; ++i) {
      (*s)(i / 3, i % 3) = z[i] * m.G;
      (*mu)(i / 3, i % 3) = z[9 + i] * m.G * len;
      (*gp)(i / 3, i % 3) = z[18 + i];
      (*kp)(i / 3, i % 3) = z[27 + i] / len;
    }
    *dl = z[36];
  };
  auto residual = [&](const Vec& z) {
    Tensor s, mu, gp, kp;
    double dl;
    unpack(z, &s, &mu, &gp, &kp, &dl);
    const double tau = ShearInvariant(m, s, mu);
    double beta, dbeta;
    Dilatancy(m, n.gp_eq + dl, &beta, &dbeta);
    const Tensor sd = Dev(s);
    const Tensor r1 = (s - sig_tr + ElasticStress(m, gp)) / m.G;
    const Tensor r2 = m.Classical() ? Tensor(mu / (m.G * len)) : Tensor((mu - mu_tr + ElasticCouple(m, kp)) / (m.G * len));
    const Tensor r3 = gp - dl * ((m.h1 * sd + m.h2 * sd.transpose()) / tau + beta / 3.0 * Tensor::Identity());
    const Tensor r4 = m.Classical() ? Tensor(kp * len)
                                    : Tensor(len * (kp - dl * (m.h3 * mu + m.h4 * mu.transpose()) / (m.R * m.R * tau)));
    Vec r;
    for (int i = 0; i < 9; ++i) {
      r[i] = r1(i / 3, i % 3);
      r[9 + i] = r2(i / 3, i % 3);
      r[18 + i] = r3(i / 3, i % 3);
      r[27 + i] = r4(i / 3, i % 3);
    }
    r[36] = YieldFunction(m, s, mu, n.gp_eq + dl, 0.0) / m.G;
    return r;
  };
  Vec z = Vec::Zero();
  for (int i = 0; i < 9; ++i) {
    z[i] = sig_tr(i / 3, i % 3) / m.G;
    z[9 + i] = mu_tr(i / 3, i % 3) / (m.G * len);
  }
  z[36] = 1e-6;
  for (int it = 0; it < 100; ++it) {
    const Vec r = residual(z);
    if (r.norm() < 1e-15) break;
    Eigen::Matrix<double, 37, 37> j;
    for (int c = 0; c < 37; ++c) {
      Vec zp = z, zm = z;
      const double step = 1e-7 * std::max(std::abs(z[c]), 1e-3);
      zp[c] += step;
      zm[c] -= step;
      j.col(c) = (residual(zp) - residual(zm)) / (2 * step);
    }
    const Vec dz = j.fullPivLu().solve(-r);
    double lambda = 1.0;
    for (int k = 0; k < 30; ++k, lambda *= 0.5) {
      Vec zt = z + lambda * dz;
      if (zt[36] <= 0) continue;
      if (residual(zt).norm() < r.norm() || k == 29) {
        z = zt;
        break;
      }
    }
  }
  if (residual(z).norm() > 1e-12) return false;
  Tensor s, mu, gp, kp;
  unpack(z, &s, &mu, &gp, &kp, dlambda);
  out->sigma = s;
  out->mu = mu;
  out->gamma_p = n.gamma_p + gp;
  out->kappa_p = n.kappa_p + kp;
  out->gp_eq = n.gp_eq + *dlambda;
  return true;
}

TEST_P(ReturnMapRandom, AgreesWithBruteForceNewton) {
  const int variant = GetParam();
  const Material m = TestMaterial(variant == 1, variant == 2 ? FrictionLaw::kLinear : FrictionLaw::kExponential);
  std::mt19937 rng(7 + variant);
  int compared = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const PointState n = RandomState(m, rng);
    const Tensor dg = Random(rng, 2e-3);
    const Tensor dk = m.Classical() ? Tensor(Tensor::Zero()) : Random(rng, 2e-3 / m.R);
    const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0);
    if (!r.plastic || r.apex) continue;
    PointState bf;
    double dl = 0;
    ASSERT_TRUE(BruteForce(m, n, dg, dk, &bf, &dl)) << "trial " << trial;
    EXPECT_NEAR(dl, r.dlambda, 1e-8 * r.dlambda);
    EXPECT_LT((bf.sigma - r.state.sigma).norm() / r.state.sigma.norm(), 1e-8);
    if (!m.Classical()) {
      EXPECT_LT((bf.mu - r.state.mu).norm(), 1e-8 * 1e7 * m.R);
    }
    EXPECT_LT((bf.gamma_p - r.state.gamma_p).norm(), 1e-8 * r.dlambda);
    if (!m.Classical()) {
      EXPECT_LT((bf.kappa_p - r.state.kappa_p).norm() * m.R, 1e-8 * r.dlambda);
    }
    ++compared;
  }
  EXPECT_GT(compared, 8);
}

// 0: Cosserat, exponential softening and dilatancy; 1: classical (R = 0); 2: linear friction law.
INSTANTIATE_TEST_SUITE_P(Variants, ReturnMapRandom, ::testing::Values(0, 1, 2));

}  // namespace
}  // namespace gouge::cosserat
