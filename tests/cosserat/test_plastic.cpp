// Elasto-plastic layer against closed forms and identities (docs/theory/cosserat.md#closed-form-solutions: perfect plasticity, linear
// hardening, flow-rule identities).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "cosserat/exact.h"
#include "helpers.h"

namespace gouge::cosserat {
namespace {

using testing::ElasticSetup;
using testing::To;

TEST(CosseratPlastic, PerfectPlasticityReachesFrictionOnThePlateau) {
  LayerSetup s = ElasticSetup(20);
  s.material.mu_peak = s.material.mu_ss = 0.5;
  s.material.beta_peak = 0;
  s.material.cohesion = 0;
  s.K0 = 1.0;
  s.rotation_bottom = s.rotation_top = RotationBc::kFree;
  Layer1D layer(PETSC_COMM_WORLD, s);
  StepControl c;
  c.dgamma = 2.5e-4;
  c.dgamma_max = 2.5e-4;
  const RunSummary run = RunLayer(layer, To(0.02), c, {}, nullptr);
  const double yield_strain = 0.5 * s.normal_stress / s.material.G;
  int plateau = 0;
  for (const StepRecord& r : run.steps) {
    const double expected = exact::PerfectPlasticTau(s.material.G, 0.5, s.normal_stress, r.strain);
    EXPECT_NEAR(r.tau / expected, 1.0, 1e-9) << "strain " << r.strain;
    if (r.strain >= yield_strain) {
      EXPECT_NEAR(r.stress_ratio, 0.5, 1e-9);
      ++plateau;
    }
  }
  EXPECT_GT(plateau, 50);
}

TEST(CosseratPlastic, VelocityStagesUnloadElastically) {
  // Two stages: load to 0.01 on the plateau (yield at 0.005), then reverse to 0.0075. Unloading is elastic with slope G
  // (the perfect-plasticity setting of docs/theory/cosserat.md#closed-form-solutions), so tau = mu P - G (0.01 - gamma) on the way back.
  LayerSetup s = ElasticSetup(20);
  s.material.mu_peak = s.material.mu_ss = 0.5;
  s.rotation_bottom = s.rotation_top = RotationBc::kFree;
  Layer1D layer(PETSC_COMM_WORLD, s);
  StepControl c;
  c.dgamma = c.dgamma_max = 2.5e-4;
  const RunSummary run = RunLayer(layer, {Stage{0.01, 1e-5}, Stage{0.0075, 2e-5}}, c, {}, nullptr);
  int back = 0;
  for (const StepRecord& r : run.steps) {
    if (r.step * 2.5e-4 <= 0.01 + 1e-12) continue;
    const double expected = 0.5 * s.normal_stress - s.material.G * (0.01 - r.strain);
    EXPECT_NEAR(r.tau, expected, 1e-9 * 0.5 * s.normal_stress) << "strain " << r.strain;
    EXPECT_EQ(r.plastic_points, 0);
    ++back;
  }
  EXPECT_EQ(back, 10);
  EXPECT_NEAR(run.steps.back().strain, 0.0075, 1e-12);
  EXPECT_NEAR(run.steps.back().tau, 2.5e6, 1e-3);
  // Pseudo-time: 0.01 H0 / 1e-5 + 0.0025 H0 / 2e-5.
  EXPECT_NEAR(run.steps.back().time, 0.01 * s.height / 1e-5 + 0.0025 * s.height / 2e-5, 1e-9);
}

TEST(CosseratPlastic, LinearHardeningFollowsClosedForm) {
  LayerSetup s = ElasticSetup(20);
  Material& m = s.material;
  m.friction_law = FrictionLaw::kLinear;
  m.mu0 = 0.4;
  m.h_mu = 2.0;
  m.mu_floor = 0.0;
  m.beta_peak = 0;
  s.K0 = 1.0;
  s.rotation_bottom = s.rotation_top = RotationBc::kFollow;
  Layer1D layer(PETSC_COMM_WORLD, s);
  StepControl c;
  c.dgamma = c.dgamma_max = 2.5e-4;
  const RunSummary run = RunLayer(layer, To(0.03), c, {}, nullptr);
  double worst = 0;
  for (const StepRecord& r : run.steps) {
    const double expected = exact::LinearHardeningTau(m.G, 0.4, 2.0, s.normal_stress, r.strain);
    worst = std::max(worst, std::abs(r.tau / expected - 1.0));
  }
  std::printf("  linear hardening: max relative error %.2e over %zu steps\n", worst, run.steps.size());
  EXPECT_LT(worst, 1e-9);
}

TEST(CosseratPlastic, FlowRuleAndEnergyIdentitiesHoldInTheLayer) {
  // Softening with dilatancy and couple stress, a band forming: external work = elastic energy
  // + dissipation to solver tolerance; dissipation non-negative and non-decreasing (docs/theory/cosserat.md#closed-form-solutions: flow-rule identities).
  LayerSetup s = testing::SofteningSetup(50, 1e-4);
  s.material.beta_peak = 0.2;
  s.material.gamma_beta = 0.05;
  s.K0 = 0.8;
  Layer1D layer(PETSC_COMM_WORLD, s);
  StepControl c;
  c.dgamma = c.dgamma_max = 2e-4;
  const RunSummary run = RunLayer(layer, To(0.02), c, {}, nullptr);
  double last = 0, worst = 0;
  for (const StepRecord& r : run.steps) {
    EXPECT_GE(r.dissipation, last - 1e-12);
    last = r.dissipation;
    worst = std::max(worst, std::abs(r.energy_balance) / r.work_external);
  }
  const StepRecord& end = run.steps.back();
  std::printf("  energy: work %.6e J/m2, elastic %.6e, dissipation %.6e (rolling %.3e), max |balance|/work %.2e\n",
              end.work_external, end.energy_elastic, end.dissipation, end.dissipation_rolling, worst);
  EXPECT_GT(end.dissipation, 0.5 * end.work_external);
  EXPECT_LT(worst, 1e-8);
  // Dilatancy: the layer thickens while beta > 0.
  EXPECT_GT(end.height, s.height);
  // Every plastic point satisfies F = 0 at the end of the step.
  const Profile p = layer.GatherProfile();
  int plastic = 0;
  for (size_t k = 0; k < p.y_gp.size(); ++k) {
    if (p.dgp_eq[k] <= 0) continue;
    Tensor sig, mu;
    for (int i = 0; i < 9; ++i) {
      sig(i / 3, i % 3) = p.sigma[9 * k + i];
      mu(i / 3, i % 3) = p.mu[9 * k + i];
    }
    const double z = (p.y_gp[k] - s.imperfection_y0) / s.imperfection_width;
    const double f = YieldFunction(s.material, sig, mu, p.gp_eq[k], s.imperfection * std::exp(-0.5 * z * z));
    EXPECT_NEAR(f / s.normal_stress, 0.0, 1e-10);
    ++plastic;
  }
  EXPECT_GT(plastic, 0);
}

}  // namespace
}  // namespace gouge::cosserat
