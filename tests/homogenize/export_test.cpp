// Dissipation fractions and energy balance (docs/theory/homogenization.md#energy-dissipation-split), params.json (docs/theory/homogenization.md#parameter-export), and the affine
// contact moduli with Hertz-Mindlin stiffnesses: each against hand computations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "common/input_error.h"
#include "homogenize/affine_moduli.h"
#include "homogenize/dissipation.h"
#include "homogenize/parameter_export.h"
#include "synthetic.h"

namespace gouge::homogenize {
namespace {

TEST(Dissipation, FractionsFromLedgerTotals) {
  DissipationLedger l;
  l.sliding = 6.0;
  l.rolling_plastic = 2.0;
  l.rolling_viscous = 1.0;
  l.normal_viscous = 0.5;
  l.tangential_viscous = 0.5;
  const DissipationFractions f = Fractions(l);
  EXPECT_DOUBLE_EQ(f.chi_r, 3.0 / 9.0);
  EXPECT_DOUBLE_EQ(f.chi_r_plastic, 2.0 / 8.0);
  EXPECT_DOUBLE_EQ(f.chi_v, 2.0 / 10.0);
  EXPECT_DOUBLE_EQ(f.sliding + f.rolling_plastic + f.rolling_viscous + f.normal_viscous + f.tangential_viscous, 1.0);
}

TEST(Dissipation, EnergyBalanceClosesOrFailsLoudly) {
  EnergyRecord a, b;
  a.plate_work = 10.0;
  a.kinetic = 1.0;
  a.elastic = 2.0;
  b = a;
  b.plate_work = 110.0;  // 100 J in
  b.kinetic = 1.5;       // +0.5
  b.elastic = 2.5;       // +0.5
  b.sliding = 70.0;
  b.rolling_plastic = 20.0;
  b.rolling_viscous = 8.5;
  b.normal_viscous = 0.2;
  b.tangential_viscous = 0.1;  // 98.8 dissipated: 99.8 accounted, residual 0.2 %
  const DissipationLedger l = LedgerBetween(a, b);
  EXPECT_DOUBLE_EQ(l.plate_work, 100.0);
  const EnergyBalance e = CheckEnergyBalance(l, 0.01);
  EXPECT_NEAR(e.relative_residual, 0.002, 1e-12);
  EXPECT_TRUE(e.closed);
  EXPECT_NE(e.Summary().find("closed"), std::string::npos);
  b.sliding = 67.0;  // 3 J missing
  const EnergyBalance bad = CheckEnergyBalance(LedgerBetween(a, b), 0.01);
  EXPECT_FALSE(bad.closed);
  EXPECT_NE(bad.Summary().find("NOT CLOSED"), std::string::npos);
}

TEST(Dissipation, PlatePowerFromForcesOnThePlates) {
  dem::Snapshot s = testing::EmptySnapshot(1e-2, 1e-2, 0, 1e-2);
  s.bottom_plate_velocity = {0.2, 0, 0};
  s.bottom_plate_force = {-30.0, -1000.0, 0};  // grains resist the drive
  s.top_plate_velocity = {0, -1e-3, 0};        // compaction
  s.top_plate_force = {25.0, 1000.0, 0};       // grains push the top plate up
  EXPECT_DOUBLE_EQ(PlatePower(s), 30.0 * 0.2 + 1000.0 * 1e-3);
  EXPECT_DOUBLE_EQ(IntegratePower({0.0, 1.0, 3.0}, {2.0, 4.0, 4.0}), 3.0 + 8.0);
}

ParameterSet Sample() {
  ParameterSet p;
  Provenance pv;
  pv.runs = {"runs/quick_s1"};
  pv.stage = 2;
  pv.strain_begin = 0.5;
  pv.strain_end = 2.0;
  pv.seeds = {1};
  pv.method = "test";
  p.Set("d50", 1e-3, 0.0, pv);
  p.Set("R", 5e-4, 0.0, pv);
  p.Set("mu_ss", 0.42, 0.011, pv);
  p.Set("t_b", 8e-3, std::nan(""), pv);
  p.source()["scene"] = "quick.toml";
  return p;
}

TEST(ParameterExport, RoundTripThroughParamsJson) {
  const std::string path = ::testing::TempDir() + "/params_roundtrip.json";
  WriteParams(path, Sample());
  const ParameterSet q = ReadParams(path);
  EXPECT_DOUBLE_EQ(q.Get("mu_ss").value, 0.42);
  EXPECT_DOUBLE_EQ(q.Get("mu_ss").standard_error, 0.011);
  EXPECT_EQ(q.Get("mu_ss").unit, "1");
  EXPECT_EQ(q.Get("t_b").unit, "m");
  EXPECT_TRUE(std::isnan(q.Get("t_b").standard_error));  // written as null
  EXPECT_EQ(q.Get("mu_ss").provenance.stage, 2);
  EXPECT_DOUBLE_EQ(q.Get("mu_ss").provenance.strain_begin, 0.5);
  EXPECT_EQ(q.Get("mu_ss").provenance.runs.front(), "runs/quick_s1");
  EXPECT_EQ(q.source()["scene"], "quick.toml");
  std::remove(path.c_str());
}

// Mutates one field of a valid record and expects a InputError naming file, key and the allowed range.
void ExpectRejected(const std::function<void(nlohmann::json&)>& mutate, const std::string& key,
                    const std::string& allowed_part) {
  nlohmann::json j = ToJson(Sample());
  mutate(j);
  try {
    FromJson(j, "run/params.json");
    ADD_FAILURE() << "accepted a record with a bad " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "run/params.json");
    EXPECT_EQ(e.key(), key);
    EXPECT_NE(e.allowed().find(allowed_part), std::string::npos) << e.what();
  }
}

TEST(ParameterExport, ReaderValidatesAndNamesFileKeyRange) {
  ExpectRejected([](nlohmann::json& j) { j["parameters"]["mu_ss"]["value"] = 7.5; }, "parameters.mu_ss.value", "[0, 5]");
  ExpectRejected([](nlohmann::json& j) { j["parameters"]["mu_ss"].erase("value"); }, "parameters.mu_ss.value", "[0, 5]");
  ExpectRejected([](nlohmann::json& j) { j["parameters"].erase("mu_ss"); }, "parameters.mu_ss", "required");
  ExpectRejected([](nlohmann::json& j) { j["parameters"]["t_b"]["unit"] = "mm"; }, "parameters.t_b.unit", "\"m\"");
  ExpectRejected([](nlohmann::json& j) { j["parameters"]["mu_ss"]["standard_error"] = -1; },
                 "parameters.mu_ss.standard_error", ">= 0");
  ExpectRejected([](nlohmann::json& j) { j["parameters"]["friction"] = j["parameters"]["mu_ss"]; },
                 "parameters.friction", "unknown key");
  ExpectRejected([](nlohmann::json& j) { j["schema"] = "other/2"; }, "schema", kParamsSchema);
  ExpectRejected([](nlohmann::json& j) { j["parameters"]["d50"]["value"] = -1e-3; }, "parameters.d50.value", "m");
  EXPECT_THROW(ReadParams(::testing::TempDir() + "/does_not_exist.json"), InputError);
  EXPECT_THROW(ParameterSet().Set("not_a_key", 1.0, 0.0, {}), InputError);
}

TEST(ParameterExport, DualCoefficientsOfTheDefaults) {
  // docs/theory/cosserat.md#plasticity: h = (2/3, -1/6, 2/3, -1/6) -> g = (8/5, 2/5, 8/5, 2/5).
  const auto g = DualCoefficients({2.0 / 3.0, -1.0 / 6.0, 2.0 / 3.0, -1.0 / 6.0});
  EXPECT_NEAR(g[0], 1.6, 1e-15);
  EXPECT_NEAR(g[1], 0.4, 1e-15);
  EXPECT_NEAR(g[2], 1.6, 1e-15);
  EXPECT_NEAR(g[3], 0.4, 1e-15);
}

TEST(AffineModuli, HertzMindlinTangentStiffness) {
  HertzMindlinMaterial m{70e9, 0.25, 0.1, RollingStiffness::kAi2011};
  // Two grains r = 1 mm, 0.5 mm apart by 1.499 mm: delta = 1 um, R* = 1/3 mm.
  const ContactStiffness c = HertzMindlinStiffness(m, 1e-3, 0.5e-3, 1.499e-3);
  const double r_eff = 1e-3 * 0.5e-3 / 1.5e-3, delta = 1e-6, a = std::sqrt(r_eff * delta);
  const double e_star = 70e9 / (2 * (1 - 0.0625)), g_star = 70e9 / (4 * 1.75 * 1.25);
  EXPECT_NEAR(c.overlap, delta, 1e-18);
  EXPECT_NEAR(c.k_n, 2 * e_star * a, 1e-6 * c.k_n);
  EXPECT_NEAR(c.k_t, 8 * g_star * a, 1e-6 * c.k_t);
  EXPECT_NEAR(c.k_r, 2.25 * c.k_n * 0.01 * r_eff * r_eff, 1e-6 * c.k_r);
  // k_n is the derivative of F = 4/3 E* sqrt(R*) delta^1.5.
  auto force = [&](double d) { return 4.0 / 3.0 * e_star * std::sqrt(r_eff) * std::pow(d, 1.5); };
  EXPECT_NEAR(c.k_n, (force(delta * 1.001) - force(delta * 0.999)) / (0.002 * delta), 1e-5 * c.k_n);
  // Plate partner: R* = r_p; no overlap -> zero.
  EXPECT_NEAR(HertzMindlinStiffness(m, 1e-3, 0.0, 0.999e-3).r_eff, 1e-3, 1e-18);
  EXPECT_EQ(HertzMindlinStiffness(m, 1e-3, 1e-3, 2.1e-3).k_n, 0.0);
  m.rolling = RollingStiffness::kTangential;
  EXPECT_NEAR(HertzMindlinStiffness(m, 1e-3, 0.5e-3, 1.499e-3).k_r, c.k_t * r_eff * r_eff, 1e-6 * c.k_t * r_eff * r_eff);
}

TEST(AffineModuli, IsotropicFabricGivesTheClosedForms) {
  // The 12 icosahedron vertices form a spherical 5-design: their second and fourth moment tensors are
  // exactly isotropic, so G_V = sum |L|^2 (2 k_n + 3 k_t) / (30 V), Gc_V = sum |L|^2 k_t / (6 V) and the
  // rolling sum is (4/15) sum k_r |L|^2 / V (docs/theory/homogenization.md#parameter-export).
  const double phi = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> dirs;
  for (double s1 : {-1.0, 1.0}) {
    for (double s2 : {-1.0, 1.0}) {
      dirs.emplace_back(0, s1, s2 * phi);
      dirs.emplace_back(s1, s2 * phi, 0);
      dirs.emplace_back(s2 * phi, 0, s1);
    }
  }
  // A random rotation of the whole star keeps the isotropy.
  const Eigen::Matrix3d rot = (Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()) *
                               Eigen::AngleAxisd(1.1, Eigen::Vector3d(-2, 1, 0.5).normalized())).toRotationMatrix();
  const double r = 1e-3, gap = 1.998e-3;  // overlap 2 um
  dem::Snapshot s = testing::EmptySnapshot(0.1, 0.1, 0.0, 0.1);
  const int c0 = testing::AddGrain(s, {0.05, 0.05, 0.05}, r);
  for (const auto& d : dirs) {
    const int q = testing::AddGrain(s, Eigen::Vector3d(0.05, 0.05, 0.05) + gap * (rot * d.normalized()), r);
    testing::AddPairContact(s, c0, q, Eigen::Vector3d::Zero());
  }
  const HertzMindlinMaterial m{70e9, 0.25, 0.1, RollingStiffness::kAi2011};
  const double volume = 1e-6;
  const AffineModuli a = AffineEstimate(s, m, volume);
  const ContactStiffness k = HertzMindlinStiffness(m, r, r, gap);
  const double sum_l2 = 12 * gap * gap;
  EXPECT_EQ(a.contacts, 12);
  EXPECT_NEAR(a.g_voigt, sum_l2 * (2 * k.k_n + 3 * k.k_t) / (30 * volume), 1e-10 * a.g_voigt);
  EXPECT_NEAR(a.gc_voigt, sum_l2 * k.k_t / (6 * volume), 1e-10 * a.gc_voigt);
  EXPECT_NEAR(a.rolling_sum, 4.0 / 15.0 * sum_l2 * k.k_r / volume, 1e-10 * a.rolling_sum);
  // Affine ratio Gc/G = 5 k_t / (2 k_n + 3 k_t) applied to a measured G (docs/theory/homogenization.md#parameter-export).
  EXPECT_NEAR(a.Gc(1e8), 1e8 * 5 * k.k_t / (2 * k.k_n + 3 * k.k_t), 1e-12 * 1e8);
  EXPECT_NEAR(a.MRoll(1e8), 1e8 / a.g_voigt * a.rolling_sum, 1e-12);
  // Default volume: A (y_t - y_b) from the plate heights when no plate contact exists.
  EXPECT_NEAR(AffineEstimate(s, m).volume, 0.1 * 0.1 * 0.1, 1e-15);
}

}  // namespace
}  // namespace gouge::homogenize
