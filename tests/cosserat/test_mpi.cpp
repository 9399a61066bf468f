// The same softening problem (rate-independent, with the mu(I) law, with two mechanisms) on all ranks
// of PETSC_COMM_WORLD (run with 2) and on one rank alone
// gives the same answer to 1e-10 relative.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstdio>

#include "helpers.h"

namespace gouge::cosserat {
namespace {

struct Result {
  std::vector<double> tau;
  Profile profile;
};

// law 0: rate-independent single surface; 1: with mu(I); 2: sliding and rolling as two mechanisms
Result Solve(MPI_Comm comm, int law = 0) {
  LayerSetup s = testing::SofteningSetup(60, 1e-4);
  s.material.beta_peak = 0.1;
  double velocity = 1e-5;
  if (law == 2) {  // without softening: where rolling yields the layer loses its internal length
    s.material.two_mechanism = true;
    s.material.mu_rho = 0.02;
    s.material.mu_peak = s.material.mu_ss;
  }
  if (law == 1) {  // mu(I) of the Jop form at I ~ 1e-3 (docs/theory/cosserat.md#rate-dependence)
    Material& m = s.material;
    m.rate_law = true;
    m.mu_of_i.form = MuOfI::Form::kJop;
    m.mu_of_i.mu_s = 0.4;
    m.mu_of_i.mu_2 = 0.9;
    m.mu_of_i.i0 = 3e-3;
    m.d50 = 2e-4;
    m.rho_s = 2e8;
    velocity = 1e-3 / (m.d50 * std::sqrt(m.rho_s / s.normal_stress)) * s.height;
  }
  s.rotation_bottom = RotationBc::kLocked;
  s.rotation_top = RotationBc::kFollow;
  Layer1D layer(comm, s);
  StepControl c;
  c.dgamma = c.dgamma_max = 2e-4;
  const RunSummary run = RunLayer(layer, {Stage{0.01, velocity}}, c, {}, nullptr);
  Result r;
  for (const StepRecord& st : run.steps) r.tau.push_back(st.tau);
  r.profile = layer.GatherProfile();
  return r;
}

double RelDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    num = std::max(num, std::abs(a[i] - b[i]));
    den = std::max(den, std::abs(a[i]));
  }
  return den > 0 ? num / den : num;
}

class CosseratMpi : public ::testing::TestWithParam<int> {};

TEST_P(CosseratMpi, OneAndTwoRanksAgree) {
  int size, rank;
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  ASSERT_EQ(size, 2) << "run under mpiexec -np 2";
  const Result par = Solve(PETSC_COMM_WORLD, GetParam());
  if (rank != 0) return;
  const Result ser = Solve(PETSC_COMM_SELF, GetParam());
  ASSERT_EQ(par.tau.size(), ser.tau.size());
  const double d_tau = RelDiff(ser.tau, par.tau);
  const double d_ux = RelDiff(ser.profile.ux, par.profile.ux);
  const double d_om = RelDiff(ser.profile.omega, par.profile.omega);
  const double d_gp = RelDiff(ser.profile.gp_eq, par.profile.gp_eq);
  const double d_sig = RelDiff(ser.profile.sigma, par.profile.sigma);
  std::printf("  1 vs 2 ranks, max relative difference: tau %.2e  u_x %.2e  omega %.2e  gp_eq %.2e  sigma %.2e\n",
              d_tau, d_ux, d_om, d_gp, d_sig);
  EXPECT_LT(d_tau, 1e-10);
  EXPECT_LT(d_ux, 1e-10);
  EXPECT_LT(d_om, 1e-10);
  EXPECT_LT(d_gp, 1e-10);
  EXPECT_LT(d_sig, 1e-10);
  EXPECT_GT(*std::max_element(par.profile.gp_eq.begin(), par.profile.gp_eq.end()), 0.0);
}

// rate-independent, with the mu(I) law, with two mechanisms
INSTANTIATE_TEST_SUITE_P(Laws, CosseratMpi, ::testing::Values(0, 1, 2));

}  // namespace
}  // namespace gouge::cosserat
