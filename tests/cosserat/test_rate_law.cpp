// The viscoplastic friction mu(I) (docs/theory/cosserat.md#rate-dependence): the law and its slope,
// its fit over stages (homogenize/mu_of_i_fit.h), the consistent tangent of the rate-dependent return
// map against central differences, the exact steady state of uniform shear, and mesh convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "common/mu_of_i.h"
#include "cosserat/material.h"
#include "helpers.h"
#include "homogenize/mu_of_i_fit.h"

namespace gouge::cosserat {
namespace {

MuOfI Jop() {
  MuOfI law;
  law.form = MuOfI::Form::kJop;
  law.mu_s = 0.4;
  law.mu_2 = 0.9;
  law.i0 = 3e-3;
  return law;
}

MuOfI Logarithmic() {
  MuOfI law;
  law.form = MuOfI::Form::kLogarithmic;
  law.mu_ref = 0.45;
  law.slope = 0.03;
  law.i_ref = 1e-3;
  law.i_min = 1e-5;
  law.i_max = 1e-1;
  return law;
}

TEST(MuOfI, SlopeMatchesCentralDifferencesAndEnds) {
  for (const MuOfI& law : {Jop(), Logarithmic()}) {
    for (double i : {2e-5, 3e-4, 1e-3, 7e-3, 5e-2}) {
      double d = 0;
      law.Value(i, &d);
      const double h = 1e-6 * i;
      const double fd = (law.Value(i + h, nullptr) - law.Value(i - h, nullptr)) / (2 * h);
      EXPECT_NEAR(d, fd, 1e-6 * std::abs(fd) + 1e-12) << law.Text() << " at I = " << i;
    }
  }
  const MuOfI j = Jop();
  EXPECT_DOUBLE_EQ(j.Value(0.0, nullptr), 0.4);
  EXPECT_NEAR(j.Value(1e6, nullptr), 0.9, 1e-8);
  EXPECT_DOUBLE_EQ(j.Value(3e-3, nullptr), 0.65);  // half way at I = I0
  const MuOfI l = Logarithmic();
  double d = 1;
  EXPECT_DOUBLE_EQ(l.Value(1e-7, &d), l.Value(1e-5, nullptr));  // held below the fitted range
  EXPECT_EQ(d, 0.0);
  EXPECT_DOUBLE_EQ(l.Value(1e-3, nullptr), 0.45);
}

TEST(MuOfIFit, RecoversALogarithmicLawAndLeavesOutUnsteadyStages) {
  // three steady points on mu = 0.5 + 0.02 ln(I / 1e-3), one not steady far off the line
  std::vector<homogenize::RatePoint> p;
  int k = 1;
  for (double i : {1e-4, 1e-3, 1e-2}) p.push_back({k++, i, 0.5 + 0.02 * std::log(i / 1e-3), 0.002, true});
  p.push_back({k, 3e-2, 0.9, 0.01, false});
  const homogenize::MuOfIFit f = homogenize::FitMuOfI(p);
  ASSERT_TRUE(f.chosen) << f.why;
  EXPECT_EQ(f.law.form, MuOfI::Form::kLogarithmic);
  EXPECT_NEAR(f.law.slope, 0.02, 1e-12);
  EXPECT_NEAR(f.law.Value(1e-3, nullptr), 0.5, 1e-12);
  EXPECT_EQ(f.stages, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(f.left_out, (std::vector<int>{4}));
  // slope error of a weighted line: se / sqrt(sum (x - xbar)^2), x = ln I
  EXPECT_NEAR(f.se_slope, 0.002 / std::sqrt(2 * std::pow(std::log(10.0), 2)), 1e-12);
  EXPECT_NEAR(f.law.i_min, 1e-4, 1e-18);
  EXPECT_NEAR(f.law.i_max, 1e-2, 1e-18);
}

TEST(MuOfIFit, FlatDataChooseNoLawAndCurvedDataChooseJop) {
  std::vector<homogenize::RatePoint> flat = {{1, 1e-3, 0.57, 0.025, true}, {2, 3e-3, 0.55, 0.04, true}};
  const homogenize::MuOfIFit f = homogenize::FitMuOfI(flat);
  EXPECT_FALSE(f.chosen);
  EXPECT_NE(f.why.find("rate-independent"), std::string::npos) << f.why;
  EXPECT_FALSE(homogenize::FitMuOfI({{1, 1e-3, 0.5, 0.01, true}}).chosen);
  // five points on the Jop form, errors 1e-3: the data choose it over the logarithmic law
  std::vector<homogenize::RatePoint> curved;
  const MuOfI j = Jop();
  int k = 0;
  for (double i : {1e-5, 1e-4, 1e-3, 1e-2, 1e-1}) curved.push_back({k++, i, j.Value(i, nullptr), 1e-3, true});
  const homogenize::MuOfIFit g = homogenize::FitMuOfI(curved);
  ASSERT_TRUE(g.chosen) << g.why;
  EXPECT_EQ(g.law.form, MuOfI::Form::kJop) << g.why;
  EXPECT_NEAR(g.law.mu_s, 0.4, 2e-3);
  EXPECT_NEAR(g.law.mu_2, 0.9, 2e-2);
  EXPECT_NEAR(std::log(g.law.i0 / 3e-3), 0.0, 0.05);
}

Material RateMaterial(const MuOfI& law) {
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
  m.cohesion = 1e5;
  m.rate_law = true;
  m.mu_of_i = law;
  m.d50 = 2e-4;
  m.rho_s = 2e8;
  return m;
}

Tensor Random(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tensor t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) t(i, j) = scale * u(rng);
  return t;
}

class RateTangent : public ::testing::TestWithParam<int> {};

TEST_P(RateTangent, MatchesCentralDifferences) {
  const Material m = RateMaterial(GetParam() == 0 ? Jop() : Logarithmic());
  std::mt19937 rng(7 + GetParam());
  const double dt = 1e-3;  // increments of 1e-3 over 1 ms: I of order 1e-3
  int checked = 0;
  double worst = 0;
  for (int trial = 0; trial < 30; ++trial) {
    PointState n;
    n.sigma = -1e7 * Tensor::Identity() + Random(rng, 1e6);
    n.mu = Random(rng, 1e6 * m.R);
    n.gp_eq = 0.003;
    const Tensor dg = Random(rng, 2e-3), dk = Random(rng, 2e-3 / m.R);
    const ReturnResult r = ReturnMap(m, n, dg, dk, 0.0, dt);
    if (r.apex || !r.plastic) continue;
    if (m.mu_of_i.form == MuOfI::Form::kLogarithmic &&
        (std::abs(std::log(r.inertial / m.mu_of_i.i_min)) < 1e-3 || std::abs(std::log(r.inertial / m.mu_of_i.i_max)) < 1e-3))
      continue;  // at the kink where the law is held constant
    EXPECT_NEAR(r.yield, 0.0, 1e-6 * std::abs(r.tau));
    // the friction of the returned state is mu_f(gp) - mu_ss + mu(I) at the step's rate
    const double rate = (r.state.gp_eq - n.gp_eq) / dt;
    const double i = rate * m.d50 * std::sqrt(m.rho_s / r.p);
    EXPECT_NEAR(r.inertial, i, 1e-12 * i);
    const Tangent18 t = FullTangent(m, r);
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
      const ReturnResult a = ReturnMap(m, n, gp, kp, 0.0, dt), b = ReturnMap(m, n, gm, km, 0.0, dt);
      for (int k = 0; k < 9; ++k) {
        fd(k, c) = (a.state.sigma(k / 3, k % 3) - b.state.sigma(k / 3, k % 3)) / (2 * step);
        fd(9 + k, c) = (a.state.mu(k / 3, k % 3) - b.state.mu(k / 3, k % 3)) / (2 * step);
      }
    }
    Tangent18 scaled = t, scaled_fd = fd;
    for (int k = 0; k < 18; ++k)
      for (int c = 0; c < 18; ++c) {
        const double f = (k >= 9 ? 1.0 / len : 1.0) * (c >= 9 ? len : 1.0) / m.G;
        scaled(k, c) *= f;
        scaled_fd(k, c) *= f;
      }
    const double err = (scaled - scaled_fd).norm() / scaled.norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 1e-6) << "trial " << trial;
    // without the rate terms the tangent is off by far more than the tolerance (the test can fail)
    ReturnResult no_rate = r;
    no_rate.dmu_ddl = no_rate.dmu_dp = 0;
    Tangent18 wrong = FullTangent(m, no_rate);
    for (int k = 0; k < 18; ++k)
      for (int c = 0; c < 18; ++c) wrong(k, c) *= (k >= 9 ? 1.0 / len : 1.0) * (c >= 9 ? len : 1.0) / m.G;
    EXPECT_GT((wrong - scaled_fd).norm() / scaled.norm(), 1e-4) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 15);
  std::printf("  rate-law tangent, worst relative difference to central differences: %.2e over %d points\n", worst, checked);
}

INSTANTIATE_TEST_SUITE_P(Forms, RateTangent, ::testing::Values(0, 1));

// Uniform shear, K0 = 1, no dilatancy or softening, grains following the continuum rotation: in the
// steady state p = P, the shear invariant is tau = tau_xy, and the plastic rate is the shear rate V/H,
// so tau / P = mu(I) with I = (V/H) d50 sqrt(rho_s / P) exactly (docs/theory/cosserat.md#rate-dependence).
TEST(RateLawLayer, UniformShearReachesMuOfIExactly) {
  for (double target : {3e-4, 1e-3, 3e-3}) {
    LayerSetup s = testing::ElasticSetup(20);
    Material& m = s.material;
    m.mu_peak = m.mu_ss = 0.45;
    m.rate_law = true;
    m.mu_of_i = Jop();
    m.d50 = 2e-4;
    m.rho_s = 2e8;
    s.rotation_bottom = s.rotation_top = RotationBc::kFollow;
    const double rate = target / (m.d50 * std::sqrt(m.rho_s / s.normal_stress));
    const double v = rate * s.height;
    Layer1D layer(PETSC_COMM_WORLD, s);
    StepControl c;
    c.dgamma = c.dgamma_max = 1e-3;
    const RunSummary run = RunLayer(layer, {Stage{0.06, v}}, c, {}, nullptr);
    const double expect = Jop().Value(target, nullptr);
    EXPECT_NEAR(run.steps.back().stress_ratio, expect, 1e-7 * expect) << "I = " << target;
    // and the rate-independent layer at mu_ss = mu(I) gives the same response
    LayerSetup r = s;
    r.material.rate_law = false;
    r.material.mu_peak = r.material.mu_ss = expect;
    Layer1D plain(PETSC_COMM_WORLD, r);
    const RunSummary ref = RunLayer(plain, {Stage{0.06, v}}, c, {}, nullptr);
    EXPECT_NEAR(run.steps.back().tau, ref.steps.back().tau, 1e-7 * ref.steps.back().tau);
  }
}

// Locked rotation at both plates (spin boundary layers) with the rate law: the end stress ratio converges
// as the mesh is refined.
TEST(RateLawLayer, MeshConvergence) {
  std::vector<double> ratio;
  for (int cells : {25, 50, 100, 200}) {
    LayerSetup s = testing::SofteningSetup(cells, 1e-4, 0.05);
    Material& m = s.material;
    m.rate_law = true;
    m.mu_of_i = Jop();
    m.d50 = 2e-4;
    m.rho_s = 2e8;
    m.mu_ss = 0.45;
    s.imperfection = 0;
    Layer1D layer(PETSC_COMM_WORLD, s);
    StepControl c;
    c.dgamma = c.dgamma_max = 2e-3;
    const double v = 1e-3 / (m.d50 * std::sqrt(m.rho_s / s.normal_stress)) * s.height;
    const RunSummary run = RunLayer(layer, {Stage{0.04, v}}, c, {}, nullptr);
    ratio.push_back(run.steps.back().stress_ratio);
  }
  const double e1 = std::abs(ratio[0] - ratio[3]), e2 = std::abs(ratio[1] - ratio[3]), e3 = std::abs(ratio[2] - ratio[3]);
  std::printf("  stress ratio at 25/50/100/200 cells: %.10f %.10f %.10f %.10f; order %.2f, %.2f\n", ratio[0], ratio[1],
              ratio[2], ratio[3], std::log2(e1 / e2), std::log2(e2 / e3));
  EXPECT_GT(e1, 0.0);
  EXPECT_LT(e2, 0.6 * e1);
  EXPECT_LT(e3, 0.6 * e2);
}

}  // namespace
}  // namespace gouge::cosserat
