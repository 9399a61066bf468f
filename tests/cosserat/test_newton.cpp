// Newton converges quadratically near the solution: the residual history of a plastic
// step shows r_{k+1} ~ C r_k^2.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "helpers.h"

namespace gouge::cosserat {
namespace {

TEST(CosseratNewton, ConvergesQuadraticallyInAPlasticStep) {
  LayerSetup s = testing::SofteningSetup(40, 1e-4);
  s.rotation_bottom = s.rotation_top = RotationBc::kFollow;
  s.material.beta_peak = 0.1;
  s.rtol = 1e-14;  // iterate down to the absolute tolerance 1e-11 P, ten decades below the start
  Layer1D layer(PETSC_COMM_WORLD, s);
  // Elastic step to just below yield, then one large plastic step from the elastic state.
  ASSERT_TRUE(layer.Solve(2.8e-3 * s.height).converged);
  layer.Commit();
  const SolveInfo info = layer.Solve(3.4e-3 * s.height);
  ASSERT_TRUE(info.converged) << info.reason_name;
  const std::vector<double>& r = info.residuals;
  std::printf("  residuals:");
  for (double v : r) std::printf(" %.3e", v);
  std::printf("\n");
  ASSERT_GE(r.size(), 4u);
  // Orders p_k = log(r_{k+1}/r_k) / log(r_k/r_{k-1}) over the iterations whose residual is well above
  // round-off (1e-9 of the first); the best of them must be quadratic.
  double best = 0;
  for (size_t k = 1; k + 1 < r.size(); ++k) {
    if (r[k + 1] < 1e-9 * r[0]) break;
    const double p = std::log(r[k + 1] / r[k]) / std::log(r[k] / r[k - 1]);
    std::printf("  order at iteration %zu: %.2f\n", k, p);
    best = std::max(best, p);
  }
  EXPECT_GT(best, 1.8);
  EXPECT_LE(info.iterations, 12);
}

TEST(CosseratNewton, AssembledJacobianMatchesDirectionalDifferences) {
  // A plastic iterate: J dx against [F(x + e dx) - F(x - e dx)] / 2e with a displacement-scaled e
  // (PETSc's -snes_test_jacobian perturbs by at least 1e-6, which is 10 % of the displacements here).
  LayerSetup s = testing::SofteningSetup(20, 1e-4);
  s.material.beta_peak = 0.1;
  s.rotation_bottom = s.rotation_top = RotationBc::kFollow;
  Layer1D layer(PETSC_COMM_WORLD, s);
  ASSERT_TRUE(layer.Solve(2.7e-3 * s.height).converged);
  layer.Commit();
  ASSERT_TRUE(layer.Solve(3.3e-3 * s.height).converged);
  SNES snes = layer.Snes();
  Vec x, f1, f2, dx, jdx, xp;
  Mat j, p;
  ASSERT_EQ(SNESGetSolution(snes, &x), 0);
  ASSERT_EQ(VecDuplicate(x, &f1), 0);
  VecDuplicate(x, &f2);
  VecDuplicate(x, &dx);
  VecDuplicate(x, &jdx);
  VecDuplicate(x, &xp);
  PetscRandom rnd;
  PetscRandomCreate(PETSC_COMM_WORLD, &rnd);
  PetscRandomSetSeed(rnd, 7);
  PetscRandomSeed(rnd);
  VecSetRandom(dx, rnd);
  VecShift(dx, -0.5);
  // Scale dx to the displacement scale and perturb the iterate slightly off the solution.
  PetscReal xn;
  VecNorm(x, NORM_INFINITY, &xn);
  VecScale(dx, xn);
  VecAXPY(x, 1e-3, dx);
  SNESGetJacobian(snes, &j, &p, nullptr, nullptr);
  ASSERT_EQ(SNESComputeJacobian(snes, x, j, p), 0);
  MatMult(j, dx, jdx);
  const double e = 1e-7;
  VecWAXPY(xp, e, dx, x);
  SNESComputeFunction(snes, xp, f1);
  VecWAXPY(xp, -e, dx, x);
  SNESComputeFunction(snes, xp, f2);
  VecAXPY(f1, -1.0, f2);
  VecScale(f1, 1.0 / (2 * e));
  PetscReal nj, nd;
  VecNorm(jdx, NORM_2, &nj);
  VecAXPY(f1, -1.0, jdx);
  VecNorm(f1, NORM_2, &nd);
  std::printf("  |J dx - FD| / |J dx| = %.3e\n", nd / nj);
  EXPECT_LT(nd / nj, 1e-5);
  PetscRandomDestroy(&rnd);
  VecDestroy(&f1);
  VecDestroy(&f2);
  VecDestroy(&dx);
  VecDestroy(&jdx);
  VecDestroy(&xp);
}

}  // namespace
}  // namespace gouge::cosserat
