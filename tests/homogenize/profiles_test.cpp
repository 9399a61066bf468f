// Run-time profile API, time averages with block errors, steady profile checks (docs/theory/homogenization.md:
// "Consistency checks", "Steady state and uncertainty")
// and the stage summary on synthetic runs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "common/input_error.h"
#include "homogenize/balance_checks.h"
#include "homogenize/profiles.h"
#include "homogenize/stage_summary.h"
#include "synthetic.h"

namespace gouge::homogenize {
namespace {

using testing::AddGrain;
using testing::AddPairContact;
using testing::AddPlateContact;

TEST(Profiles, KernelKeywordsAndDefaultWidth) {
  EXPECT_EQ(ParseKernel("gaussian"), KernelKind::kGaussian);
  EXPECT_EQ(ParseKernel("lucy"), KernelKind::kLucy);
  EXPECT_EQ(ParseKernel("heaviside"), KernelKind::kHeaviside);
  try {
    ParseKernel("cubic", "scene.toml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "scene.toml");
    EXPECT_EQ(e.key(), "kernel");
    EXPECT_EQ(e.value(), "cubic");
  }
  dem::Snapshot s = testing::EmptySnapshot(1e-2, 1e-2, 0.0, 2e-2);
  for (double r : {0.4e-3, 0.5e-3, 0.45e-3, 0.6e-3, 0.55e-3}) AddGrain(s, {0.005, 0.01, 0.005}, r);
  EXPECT_DOUBLE_EQ(MedianDiameter(s.particles), 1e-3);
  EXPECT_DOUBLE_EQ(ResolveWidth(s, {}), 0.5e-3);  // w = d50 / 2 (docs/theory/homogenization.md#coarse-graining)
  const ProfileGrid g = GridFor(s, {});
  EXPECT_NEAR(g.spacing, 0.125e-3, 1e-18);
  EXPECT_NEAR(g.y(0), -1.5e-3, 1e-15);  // y_b - 3w
  EXPECT_NEAR(g.y(g.size() - 1), 2e-2 + 1.5e-3, 1e-12);
  EXPECT_TRUE(g.near_plate(0));
  EXPECT_FALSE(g.near_plate(g.size() / 2));
  // Truncated Gaussian variance: w^2 (1 - 6 phi_N(3) / erf(3/sqrt2)).
  EXPECT_NEAR(KernelVariance(s, {}), 0.25e-6 * (1 - 6 * std::exp(-4.5) / std::sqrt(2 * M_PI) / std::erf(3 / std::sqrt(2.0))),
              1e-18);
  CgOptions lucy{KernelKind::kLucy, 0.7e-3, 0.0};
  EXPECT_NEAR(KernelVariance(s, lucy), 0.49e-6, 1e-20);
  EXPECT_NEAR(ResolveCutoff(s, lucy), 0.7e-3 * std::sqrt(10.5), 1e-15);
}

// A sheared simple cubic column lattice in exact force and torque balance: vertical contacts carry
// (-S, -N), horizontal ones (0, -S), so that sigma_xy = sigma_yx = -S/d^2 and sigma_yy = -N/d^2.
dem::Snapshot ShearedLattice(double s_force, double n_force, double d = 1e-3, int nx = 3, int ny = 12, int nz = 2) {
  dem::Snapshot s = testing::EmptySnapshot(nx * d, nz * d, 0.0, ny * d);
  auto id = [&](int i, int j, int k) { return (j * nz + k) * nx + i; };
  for (int j = 0; j < ny; ++j) {
    for (int k = 0; k < nz; ++k) {
      for (int i = 0; i < nx; ++i) AddGrain(s, {(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d}, 0.5 * d);
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int k = 0; k < nz; ++k) {
      for (int i = 0; i < nx; ++i) {
        const int p = id(i, j, k);
        AddPairContact(s, p, id((i + 1) % nx, j, k), {0.0, -s_force, 0.0});
        if (j + 1 < ny) AddPairContact(s, p, id(i, j + 1, k), {-s_force, -n_force, 0.0});
        const Eigen::Vector3d x = s.particles.x.col(p);
        if (j == 0) AddPlateContact(s, p, dem::PartnerKind::kBottomPlate, x - Eigen::Vector3d(0, 0.5 * d, 0), {s_force, n_force, 0});
        if (j == ny - 1) AddPlateContact(s, p, dem::PartnerKind::kTopPlate, x + Eigen::Vector3d(0, 0.5 * d, 0), {-s_force, -n_force, 0});
      }
    }
  }
  s.top_plate_force = {nx * nz * s_force, nx * nz * n_force, 0.0};
  s.bottom_plate_force = -s.top_plate_force;
  return s;
}

TEST(Profiles, ShearedLatticeInBalanceMeetsC1ToTwoPercentAndC2C3Exactly) {
  const double d = 1e-3, sf = 20.0, nf = 100.0;
  const dem::Snapshot s = ShearedLattice(sf, nf);
  const CgOptions o{KernelKind::kGaussian, 0.5 * d, 0.0};
  const Profile p = ComputeProfile(s, o, GridFor(s, o));
  const BalanceReport r = CheckBalances(s, p);
  EXPECT_NEAR(r.shear.plate_traction, -sf / (d * d), 1e-9);
  EXPECT_NEAR(r.normal.plate_traction, -nf / (d * d), 1e-9);
  EXPECT_NEAR(r.shear.contact_mean, r.shear.plate_traction, 1e-12 * sf / (d * d));
  EXPECT_LT(std::abs(r.shear.mismatch), 0.02);   // grid integral of the profile, within 2 %
  EXPECT_LT(std::abs(r.normal.mismatch), 0.02);
  EXPECT_LT(r.momentum_error, 1e-12);
  EXPECT_LT(r.angular_error, 1e-12);
  EXPECT_LT(r.mass_error, 1e-14);
  EXPECT_NE(r.Summary().find("C1 shear"), std::string::npos);
  // sigma_xy is exactly -S/d^2 in the bulk (the vertical segments tile the column).
  for (Eigen::Index g = 0; g < p.size(); ++g) {
    if (p.grid.y(g) < 1.5e-3 || p.grid.y(g) > 10.5e-3) continue;
    EXPECT_NEAR(p.sigma(Tij(0, 1), g), -sf / (d * d), 1e-12 * sf / (d * d));
    EXPECT_NEAR(p.momentum_balance(0, g), 0.0, 1e-3);
  }
}

TEST(Profiles, TimeAverageAndBlockErrorsPerPoint) {
  // Eight snapshots, all grains moving at a_k: the mean velocity profile is mean(a_k); with blocks
  // of two, the SE is the sd of the four block means over 2.
  const double a[8] = {1.0, 3.0, 2.0, 2.0, 5.0, 1.0, 0.0, 2.0};
  std::vector<Profile> profiles;
  dem::Snapshot s = ShearedLattice(1.0, 5.0);
  const CgOptions o{KernelKind::kLucy, 0.6e-3, 0.0};
  const ProfileGrid grid = GridFor(s, o);
  for (double ak : a) {
    for (std::size_t p = 0; p < s.particles.size(); ++p) s.particles.v(0, p) = ak;
    profiles.push_back(ComputeProfile(s, o, grid));
  }
  const ProfileStatistics st = BlockAverage(profiles, 2);
  EXPECT_EQ(st.blocks, 4);
  const double means[4] = {2.0, 2.0, 3.0, 1.0};
  double m = 0, ss = 0;
  for (double b : means) m += b / 4;
  for (double b : means) ss += (b - m) * (b - m);
  const Eigen::Index mid = grid.size() / 2;
  EXPECT_NEAR(st.mean.velocity(0, mid), m, 1e-13);
  EXPECT_NEAR(st.standard_error.velocity(0, mid), std::sqrt(ss / 3 / 4), 1e-13);
  EXPECT_NEAR(MeanProfile(profiles).velocity(0, mid), 2.0, 1e-13);
  // Strain windows of 0.25 over profiles at strains 0, 0.1, ..., 0.7: windows [0, .25) [.25, .5) [.5, .75).
  const std::vector<double> strain = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7};
  const auto w = StrainWindows(profiles, strain, 0.25);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].count, 3);
  EXPECT_NEAR(w[0].strain_centre, 0.125, 1e-15);
  EXPECT_NEAR(w[0].mean.velocity(0, mid), 2.0, 1e-13);       // (1 + 3 + 2)/3
  EXPECT_EQ(w[1].count, 2);                                  // strains 0.3, 0.4
  EXPECT_NEAR(w[1].mean.velocity(0, mid), 3.5, 1e-13);       // (2 + 5)/2
  EXPECT_EQ(w[2].count, 3);                                  // strains 0.5, 0.6, 0.7
  EXPECT_NEAR(w[2].mean.velocity(0, mid), 1.0, 1e-13);       // (1 + 0 + 2)/3
}

TEST(Profiles, BulkStressSitsOnAWidthPlateau) {
  // A balanced sheared lattice (tall enough for a bulk at w = 2 d50): tau = S/d^2 and sigma_n = N/d^2
  // at every width (the vertical segments tile the column); the solid fraction of the cubic lattice
  // pi/6 and p = N/(3 d^2) (sigma_xx = sigma_zz = 0) carry only the layering of docs/theory/homogenization.md#coarse-graining, which is
  // nil for w >= d/2 with Lucy. At w = d/4 the layering shows: no plateau at 0.5 %.
  const double d = 1e-3;
  const dem::Snapshot s = ShearedLattice(20.0, 100.0, d, 2, 20, 2);
  const WidthStudy st = StudyWidths({s}, KernelKind::kLucy, {0.5, 1.0, 2.0});
  ASSERT_EQ(st.rows.size(), 3u);
  for (const auto& r : st.rows) {
    ASSERT_GT(r.bulk_points, 0);
    EXPECT_NEAR(r.tau, 20.0 / (d * d), 1e-9 * 20.0 / (d * d));
    EXPECT_NEAR(r.sigma_n, 100.0 / (d * d), 1e-9 * 100.0 / (d * d));
    EXPECT_NEAR(r.solid_fraction, M_PI / 6, 5e-3);
    EXPECT_NEAR(r.pressure, 100.0 / (3 * d * d), 5e-3 * 100.0 / (3 * d * d));
  }
  EXPECT_TRUE(st.plateau) << st.max_deviation;
  const WidthStudy fine = StudyWidths({s}, KernelKind::kLucy, {0.25, 0.5}, 0.005);
  EXPECT_FALSE(fine.plateau) << fine.max_deviation;
}

TEST(Profiles, CsvWriterColumnsAndValues) {
  const dem::Snapshot s = ShearedLattice(20.0, 100.0);
  const CgOptions o{KernelKind::kGaussian, 0.5e-3, 0.0};
  const Profile p = ComputeProfile(s, o, GridFor(s, o));
  const std::string path = ::testing::TempDir() + "/profile.csv";
  WriteProfileCsv(path, p, &p);
  std::ifstream in(path);
  std::string header, units, row;
  std::getline(in, header);
  std::getline(in, units);
  for (Eigen::Index g = 0; g <= p.size() / 2; ++g) std::getline(in, row);
  auto split = [](const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) out.push_back(c);
    return out;
  };
  const auto h = split(header), u = split(units), r = split(row);
  ASSERT_EQ(h.size(), r.size());
  ASSERT_EQ(h.size(), u.size());
  const auto col = [&](const std::string& name) { return std::find(h.begin(), h.end(), name) - h.begin(); };
  ASSERT_LT(col("sigma_xy"), static_cast<long>(h.size()));
  EXPECT_EQ(h[col("sigma_xy") + 1], "sigma_xy_se");
  EXPECT_EQ(u[col("sigma_xy")], "Pa");
  const Eigen::Index g = p.size() / 2;
  EXPECT_NEAR(std::stod(r[col("sigma_xy")]), p.sigma(Tij(0, 1), g), 1e-10 * std::abs(p.sigma(Tij(0, 1), g)));
  EXPECT_NEAR(std::stod(r[col("y")]), p.grid.y(g), 1e-15);
  EXPECT_NEAR(std::stod(r[col("velocity_x")]), 0.0, 1e-12);
  EXPECT_NEAR(std::stod(r[col("rho")]), p.rho(g), 1e-10 * p.rho(g));
  EXPECT_NEAR(std::stod(r[col("shear_rate")]), p.shear_rate(g), 1e-9);
  // One column per component, each followed by its SE column: 4 scalar fields (rho, nu, mass_below,
  // shear_rate), 13 vector fields, 10 tensor fields = 4 + 39 + 90 = 133 values.
  EXPECT_EQ(h.size(), 2u + 2u * 133u);
  EXPECT_EQ(std::count(h.begin(), h.end(), "rho"), 1);
  std::remove(path.c_str());
}

TEST(Profiles, SteadyProfileChecksPassForBalancedShearAndFailForAGradient) {
  std::mt19937 rng(8);
  std::normal_distribution<double> n01;
  std::vector<Profile> profiles;
  const CgOptions o{KernelKind::kGaussian, 0.5e-3, 0.0};
  ProfileGrid grid;
  for (int k = 0; k < 32; ++k) {
    const dem::Snapshot s = ShearedLattice(20.0 * (1 + 0.02 * n01(rng)), 100.0 * (1 + 0.02 * n01(rng)));
    if (k == 0) grid = GridFor(s, o);
    profiles.push_back(ComputeProfile(s, o, grid));
  }
  const ProfileStatistics st = BlockAverage(profiles, 4);
  const SteadyProfileCheck c = CheckSteadyProfile(st);
  EXPECT_NEAR(c.tau, 20.0 / 1e-6, 0.02 * 20.0 / 1e-6);
  EXPECT_GT(c.bulk_points, 20);
  EXPECT_TRUE(c.constant_stress) << c.Summary();
  EXPECT_TRUE(c.moment_balance) << c.Summary();
  EXPECT_LT(c.shear_gradient, 1e-9);
  // Limit on the largest deviation: Bonferroni 95 % point for (bulk length)/(2w) independent points.
  const double bulk = st.mean.BulkHigh() - st.mean.BulkLow();
  EXPECT_EQ(c.independent_points, static_cast<int>(std::floor(bulk / (2.0 * 0.5e-3))));
  EXPECT_NEAR(std::erfc(c.deviation_limit / std::sqrt(2.0)) * c.independent_points, 0.05, 1e-9);
  EXPECT_GT(c.deviation_limit, 2.0);
  // A stress gradient of 10 % across the layer, far beyond the block errors: flagged.
  ProfileStatistics bad = st;
  const double h = grid.y_top - grid.y_bottom;
  bad.mean.sigma.row(Tij(0, 1)) *= (1.0 + 0.1 * (grid.y - grid.y_bottom).transpose() / h);
  EXPECT_FALSE(CheckSteadyProfile(bad).constant_stress);
  EXPECT_NE(CheckSteadyProfile(bad).Summary().find("FAILED"), std::string::npos);
}

TEST(Profiles, RotationBoundaryRatio) {
  // Uniform shear with grains spinning at eta times the continuum rotation rate gamma_dot/2.
  const double d = 1e-3, rate = 40.0, eta = 0.35, delta = d / 50;
  const int n = 1500;
  dem::Snapshot s = testing::EmptySnapshot(4e-3, 4e-3, 0.0, n * delta);
  for (int k = 0; k < n; ++k) {
    const double y = (k + 0.5) * delta;
    AddGrain(s, {std::fmod(k * 0.618034, 1.0) * 4e-3, y, 0.0}, 0.5 * d, 2650.0, {-rate * y, 0, 0}, {0, 0, eta * 0.5 * rate});
  }
  s.y_bottom = 0.35 * n * delta;  // plates well inside the lattice: the kernel sees a uniform flow
  s.y_top = 0.65 * n * delta;
  const CgOptions o{KernelKind::kLucy, 0.5 * d, 0.0};
  const RotationBoundaryRatio r = EtaOmega(s, o);
  EXPECT_NEAR(r.bottom, eta, 1e-5);
  EXPECT_NEAR(r.top, eta, 1e-5);
  const Profile p = ComputeProfile(s, o, GridFor(s, o));
  const RotationBoundaryRatio q = EtaOmega(p, d);
  EXPECT_NEAR(q.bottom, eta, 1e-4);
  EXPECT_NEAR(q.top, eta, 1e-4);
}

// A whole synthetic stage: plate series with a transient, profiles of a balanced sheared lattice,
// band fits, a ledger. The summary's numbers are checked against the inputs that made them.
StageInput SyntheticStage(std::mt19937& rng) {
  StageInput in;
  in.run = "runs/synthetic";
  in.stage = 1;
  in.seed = 7;
  std::normal_distribution<double> n01;
  const int n = 1200;
  double noise = 0.0;
  for (int i = 0; i < n; ++i) {
    const double g = 0.005 * i;
    noise = 0.6 * noise + 0.008 * n01(rng);
    in.strain.push_back(g);
    in.mu.push_back(0.5 + 0.2 * std::exp(-g / 0.15) * (g / 0.05) / (1 + g / 0.05) + noise);
    in.height.push_back(0.012 * (1 + 0.02 * (1 - std::exp(-g / 0.3))) + 1e-6 * n01(rng));
  }
  const CgOptions o{KernelKind::kGaussian, 0.5e-3, 0.0};
  ProfileGrid grid;
  for (int k = 0; k < 40; ++k) {
    dem::Snapshot s = ShearedLattice(20.0 * (1 + 0.02 * n01(rng)), 40.0 * (1 + 0.02 * n01(rng)));
    if (k == 0) grid = GridFor(s, o);
    in.profiles.push_back(ComputeProfile(s, o, grid));
    in.profile_strain.push_back(6.0 * k / 40.0);
    in.snapshot_checks.push_back(CheckBalances(s, in.profiles.back()));
  }
  for (int k = 0; k < 6; ++k) {
    BandFit f;
    f.converged = true;
    f.t_b = 4e-3 + 1e-4 * k;
    f.y_c = 6e-3;
    f.se_t_b = 1e-4;
    in.band_fits.push_back(f);
  }
  DissipationLedger l;
  l.plate_work = 100.0;
  l.sliding = 70.0;
  l.rolling_plastic = 20.0;
  l.rolling_viscous = 9.0;
  l.d_elastic = 0.4;
  l.d_kinetic = 0.2;
  in.steady_ledger = l;
  in.d50 = 1e-3;
  in.r_mean = 0.5e-3;
  in.solid_density = 2650.0;
  in.pressure = 40.0 / 1e-6;
  in.plate_velocity = 0.01;
  in.h0 = 0.012;
  in.rolling_friction = 0.1;
  in.g_measured = 2e8;
  return in;
}

TEST(StageSummary, SyntheticStageEndToEnd) {
  std::mt19937 rng(21);
  const StageInput in = SyntheticStage(rng);
  const StageSummary s = SummarizeStage(in);
  EXPECT_TRUE(s.steady.steady) << s.steady.reason;
  EXPECT_NEAR(s.params.Get("mu_ss").value, 0.5, 4 * s.params.Get("mu_ss").standard_error);
  EXPECT_GT(s.params.Get("mu_peak").value, 0.55);
  EXPECT_NEAR(s.params.Get("t_b").value, 4.25e-3, 1e-12);
  EXPECT_NEAR(s.params.Get("chi_r").value, 29.0 / 99.0, 1e-12);
  EXPECT_NEAR(s.params.Get("chi_r_plastic").value, 20.0 / 90.0, 1e-12);
  EXPECT_NEAR(s.params.Get("chi_v").value, 9.0 / 99.0, 1e-12);
  EXPECT_NEAR(s.params.Get("M_std").value, 4 * 2e8 * 0.25e-6, 1e-6);
  EXPECT_NEAR(s.params.Get("Gc").value, 1e8, 1e-6);  // fallback G/2 without contact data
  EXPECT_NEAR(s.params.Get("g1").value, 1.6, 1e-14);
  // The lattice has sigma = [[0, -S', 0], [-S', -N', 0], [0, 0, 0]] with S'/N' = 1/2 and no couple
  // stress in the bulk: p = N'/3, tau_s^2 = (h1 + h2) s:s = N'^2/3 + S'^2, so mu_dp = 3 sqrt(1/3 + 1/4)
  // (layering of sigma_yx at w = d/2 and the 2 % load noise: 3 % tolerance).
  const double mu_dp = 3.0 * std::sqrt(1.0 / 3.0 + 0.25);
  EXPECT_NEAR(s.params.Get("mu_dp").value, mu_dp, 0.03 * mu_dp);
  EXPECT_LT(s.params.Get("couple_ratio").value, 0.05);
  EXPECT_EQ(s.params.Get("mu_ss").provenance.stage, 1);
  EXPECT_EQ(s.params.Get("mu_ss").provenance.seeds.front(), 7);
  EXPECT_NEAR(s.params.Get("mu_ss").provenance.strain_begin, s.steady.start_strain, 1e-15);
  ASSERT_TRUE(s.energy.has_value());
  EXPECT_TRUE(s.energy->closed);
  EXPECT_TRUE(s.failures.empty()) << s.Text();
  EXPECT_NE(s.Text().find("all checks passed"), std::string::npos);
  // Everything exported passes the reader's validation.
  const std::string path = ::testing::TempDir() + "/stage_params.json";
  WriteParams(path, s.params);
  const ParameterSet back = ReadParams(path);
  EXPECT_EQ(back.entries().size(), s.params.entries().size());
  std::remove(path.c_str());

  // A ledger that does not close fails loudly.
  StageInput broken = in;
  broken.steady_ledger->sliding = 60.0;
  const StageSummary b = SummarizeStage(broken);
  ASSERT_FALSE(b.failures.empty());
  EXPECT_NE(b.Text().find("FAILED: C5"), std::string::npos);
}

// The friction's softening strain scale, in band-local plastic strain (g - g_peak) h0 / t_b: a decay
// the batch means resolve is fitted; one faster than the output spacing (the excess below 5 % by the
// second batch after the peak) gives the one-point estimate x_5 / ln 20 that the Cosserat layer needs
// for the peak it is given, without a standard error; a peak at the end of the series gives none.
TEST(StageSummary, SofteningIsFittedOrBoundedByTheDropIntoTheNoise) {
  const double h0 = 0.01, t_b = 0.002, mu_ss = 0.5, excess = 0.1, gamma_s = 0.5;  // band strain = 5 x strain
  auto series = [&](double scale, std::vector<double>& strain, std::vector<double>& mu) {
    strain.clear();
    mu.clear();
    for (int k = 0; k < 400; ++k) {
      const double g = 0.0025 * k;
      strain.push_back(g);
      mu.push_back(mu_ss + excess * std::exp(-(g * h0 / t_b) / scale));
    }
  };
  std::vector<double> strain, mu;
  series(gamma_s, strain, mu);
  const Peak peak = FindPeak(strain, mu);
  const SofteningFit fit = FitSoftening(strain, mu, mu_ss, peak, h0, t_b);
  ASSERT_TRUE(fit.found);
  EXPECT_FALSE(fit.one_point);
  EXPECT_NEAR(fit.gamma_s, gamma_s, 0.1 * gamma_s);  // batch means of an exponential: a few per cent off
  // decay within one batch (5 samples = strain 0.0125 = band strain 0.0625): no fit, the bound
  series(0.01, strain, mu);
  const Peak sharp = FindPeak(strain, mu);
  const SofteningFit bound = FitSoftening(strain, mu, mu_ss, sharp, h0, t_b);
  ASSERT_TRUE(bound.found);
  EXPECT_TRUE(bound.one_point);
  EXPECT_GT(bound.x_5, 0.0);
  EXPECT_NEAR(bound.gamma_s, bound.x_5 / std::log(20.0), 1e-15);
  EXPECT_TRUE(std::isnan(bound.standard_error));
  // friction still rising at the end of the series (the peak in its last batch): nothing found
  std::vector<double> rising(strain.size());
  for (std::size_t k = 0; k < rising.size(); ++k) rising[k] = mu_ss + excess * static_cast<double>(k) / rising.size();
  const SofteningFit none = FitSoftening(strain, rising, mu_ss, FindPeak(strain, rising), h0, t_b);
  EXPECT_FALSE(none.found);
}

TEST(StageSummary, SeedEnsembleCombinesParameters) {
  std::vector<StageSummary> runs;
  for (int seed : {1, 2, 3}) {
    std::mt19937 rng(100 + seed);
    StageInput in = SyntheticStage(rng);
    in.seed = seed;
    runs.push_back(SummarizeStage(in));
  }
  const ParameterSet e = CombineSeedParameters(runs);
  const double m = (runs[0].params.Get("mu_ss").value + runs[1].params.Get("mu_ss").value +
                    runs[2].params.Get("mu_ss").value) / 3;
  EXPECT_NEAR(e.Get("mu_ss").value, m, 1e-15);
  EXPECT_EQ(e.Get("mu_ss").provenance.seeds.size(), 3u);
  EXPECT_NE(e.Get("mu_ss").provenance.method.find("chi2"), std::string::npos);
}

}  // namespace
}  // namespace gouge::homogenize
