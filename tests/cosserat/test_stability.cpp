// Hard cases: strong softening is either solved through to the residual plateau by step
// cutting, or the solver stops with a message saying where and why; no non-finite value is recorded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "cosserat/errors.h"
#include "helpers.h"

namespace gouge::cosserat {
namespace {

struct Recorder : RunObserver {
  std::vector<StepRecord> steps;
  long cuts = 0;
  void OnStep(const StepRecord& r) override { steps.push_back(r); }
  void OnCut(long, double, double, const SolveInfo&) override { ++cuts; }
};

bool Finite(const StepRecord& r) {
  return std::isfinite(r.tau) && std::isfinite(r.sigma_n) && std::isfinite(r.height) &&
         std::isfinite(r.dissipation) && std::isfinite(r.max_gp_eq);
}

LayerSetup Strong(double gamma_s) {
  LayerSetup s = testing::SofteningSetup(100, 1e-4, gamma_s);
  s.rotation_bottom = s.rotation_top = RotationBc::kFollow;
  return s;
}

TEST(CosseratStability, StrongSofteningReachesTheResidualPlateauByStepCutting) {
  // gamma_s = 3e-3: the band's plastic slip over the softening (gamma_s t_b ~ 1.5e-6 m) barely exceeds
  // the elastic recovery of the layer (d tau H / G ~ 1.9e-6 m with t_b ~ 5 R): steep, but no snap-back.
  LayerSetup s = Strong(3e-3);
  Layer1D layer(PETSC_COMM_WORLD, s);
  Recorder rec;
  StepControl c;
  c.dgamma = c.dgamma_max = 2e-4;
  const RunSummary run = RunLayer(layer, testing::To(0.1), c, {}, &rec);
  EXPECT_GT(run.cuts, 0);
  for (const StepRecord& r : run.steps) ASSERT_TRUE(Finite(r));
  const double final_ratio = run.steps.back().stress_ratio;
  std::printf("  peak %.4f at %.4g, final %.4f (mu_ss %.2f), %ld cuts, %zu steps\n", run.peak_ratio,
              run.peak_strain, final_ratio, s.material.mu_ss, run.cuts, run.steps.size());
  EXPECT_NEAR(final_ratio, s.material.mu_ss, 0.03 * s.material.mu_ss);
  EXPECT_GT(run.peak_ratio, 0.58);
  // On the plateau the ratio has stopped falling: the last 10 % of strain changes it by < 0.5 %.
  const StepRecord* mid = nullptr;
  for (const StepRecord& r : run.steps)
    if (r.strain >= 0.09 && !mid) mid = &r;
  ASSERT_NE(mid, nullptr);
  EXPECT_LT(std::abs(mid->stress_ratio - final_ratio) / final_ratio, 5e-3);
}

TEST(CosseratStability, SnapBackStopsWithAMessageSayingWhereAndWhy) {
  // gamma_s = 2e-3: the elastic recovery exceeds the band's slip; displacement control cannot follow.
  LayerSetup s = Strong(2e-3);
  Layer1D layer(PETSC_COMM_WORLD, s);
  Recorder rec;
  StepControl c;
  c.dgamma = c.dgamma_max = 2e-4;
  try {
    RunLayer(layer, testing::To(0.1), c, {}, &rec);
    FAIL() << "expected the solver to stop";
  } catch (const SolverError& e) {
    const std::string what = e.what();
    std::printf("  %s\n", what.c_str());
    EXPECT_NE(what.find("load step"), std::string::npos);
    EXPECT_NE(what.find("strain"), std::string::npos);
    EXPECT_NE(what.find("DIVERGED"), std::string::npos);
    EXPECT_NE(what.find("snap-back"), std::string::npos);
    EXPECT_GT(e.step(), 1);
    // Where: at the peak, just past first yield (mu_peak P / G = 3e-3).
    EXPECT_GT(e.strain(), 2.5e-3);
    EXPECT_LT(e.strain(), 4e-3);
  }
  EXPECT_GT(rec.cuts, 5);
  ASSERT_FALSE(rec.steps.empty());
  for (const StepRecord& r : rec.steps) EXPECT_TRUE(Finite(r));
  // The committed state is still the last converged one: it can be measured and is finite.
  const Response r = layer.Measure();
  EXPECT_TRUE(std::isfinite(r.tau));
  EXPECT_NEAR(r.U / s.height, rec.steps.back().strain, 1e-12);
}

TEST(CosseratStability, ResidualFunctionRejectsNonFiniteIterates) {
  // A NaN in the iterate is a domain error for SNES (never propagated into the material state).
  LayerSetup s = testing::ElasticSetup(10);
  Layer1D layer(PETSC_COMM_WORLD, s);
  Vec x, f;
  DM dm;
  SNESGetDM(layer.Snes(), &dm);
  DMCreateGlobalVector(dm, &x);
  VecDuplicate(x, &f);
  VecSet(x, NAN);
  SNESComputeFunction(layer.Snes(), x, f);
  PetscBool domain = PETSC_FALSE;
  SNESGetFunctionDomainError(layer.Snes(), &domain);
  EXPECT_TRUE(domain);
  VecDestroy(&x);
  VecDestroy(&f);
  // And a normal solve afterwards is unaffected.
  EXPECT_TRUE(layer.Solve(1e-6).converged);
}

}  // namespace
}  // namespace gouge::cosserat
