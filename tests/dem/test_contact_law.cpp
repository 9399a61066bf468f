// Each contact part against its formula, on one contact driven by hand (no engine).
#include <gtest/gtest.h>

#include <cmath>

#include "dem/contact/contact_law.h"
#include "dem/contact/effective.h"

namespace gouge::dem {
namespace {

constexpr double kY = 70e9, kNu = 0.3;
const double kYStar = EffectiveYoungs(kY, kNu);
const double kGStar = EffectiveShear(kY, kNu);

ContactGeometry Pair(double delta, double r_eff) {
  ContactGeometry g;
  g.n = Eigen::Vector3d(0, 1, 0);
  g.delta = delta;
  g.r_eff = r_eff;
  g.m_eff = 1e-5;
  g.i_eff = 2e-14;
  g.lever_i = 1e-4;
  g.v_rel.setZero();
  g.w_rel.setZero();
  return g;
}

TEST(ContactLaw, EffectiveModuliFollowTheSameMaterialRule) {
  // 1/Y* = 2 (1 - nu^2) / Y and 1/G* = 2 * 2 (2 - nu)(1 + nu) / Y for two bodies of one material
  EXPECT_NEAR(kYStar, 70e9 / (2 * 0.91), 1e-3);
  EXPECT_NEAR(kGStar, 70e9 / (4 * 1.7 * 1.3), 1e-3);
}

TEST(ContactLaw, HertzNormalForce) {
  using Law = ContactLaw<HertzNormal, NoDamping, NoTangential, NoRolling>;
  static_assert(Law::kHistorySize == 0);
  Law law(HertzNormal{kYStar}, {}, {}, {});
  const double delta = 1e-6, r = 5e-5;
  ContactResult out;
  DissipationLedger ledger;
  const double energy = law.Evaluate<true>(Pair(delta, r), 1e-7, nullptr, out, ledger);
  const double f = 4.0 / 3.0 * kYStar * std::sqrt(r) * std::pow(delta, 1.5);
  EXPECT_NEAR(out.normal_force, f, 1e-12 * f);
  EXPECT_NEAR(out.force_i.y(), -f, 1e-12 * f);  // pushes i away from its partner (n = +y)
  EXPECT_NEAR(energy, 8.0 / 15.0 * kYStar * std::sqrt(r) * std::pow(delta, 2.5), 1e-12 * f * delta);
  EXPECT_EQ(ledger.Total(), 0.0);
}

TEST(ContactLaw, TangentialSticksBelowTheCapAndSlidesAtIt) {
  using Law = ContactLaw<HertzNormal, NoDamping, MindlinTangential, NoRolling>;
  const double mu = 0.5;
  Law law(HertzNormal{kYStar}, {}, MindlinTangential{kGStar, mu}, {});
  const double delta = 1e-6, r = 5e-5, dt = 1e-8, v = 1e-3;
  ContactGeometry g = Pair(delta, r);
  g.v_rel = Eigen::Vector3d(v, 0, 0);
  double history[3] = {0, 0, 0};
  ContactResult out;
  DissipationLedger ledger;
  const double k_t = 8.0 * kGStar * std::sqrt(r * delta);
  const double f_n = 4.0 / 3.0 * kYStar * std::sqrt(r * delta) * delta;
  const int stick_steps = static_cast<int>(mu * f_n / (k_t * v * dt)) - 2;
  for (int k = 1; k <= stick_steps; ++k) {
    law.Evaluate<false>(g, dt, history, out, ledger);
    ASSERT_FALSE(out.sliding) << k;
    EXPECT_NEAR(out.tangential.x(), -k_t * v * dt * k, 1e-9 * mu * f_n);
  }
  EXPECT_EQ(ledger.sliding, 0.0);
  for (int k = 0; k < 100; ++k) law.Evaluate<false>(g, dt, history, out, ledger);
  EXPECT_TRUE(out.sliding);
  EXPECT_NEAR(out.tangential.norm(), mu * f_n, 1e-12 * f_n);
  // sliding dissipates mu f_n per unit slip: 100 steps of v dt, minus the little that was still elastic
  EXPECT_NEAR(ledger.sliding, mu * f_n * v * dt * 100, 0.03 * mu * f_n * v * dt * 100);
  // elastic unloading: reversing the motion takes the force off at the spring rate at once
  g.v_rel = -g.v_rel;
  law.Evaluate<false>(g, dt, history, out, ledger);
  EXPECT_FALSE(out.sliding);
  EXPECT_NEAR(out.tangential.norm(), mu * f_n - k_t * v * dt, 1e-9 * f_n);
}

TEST(ContactLaw, SpringTurnsWithTheContactPlaneKeepingItsLength) {
  Eigen::Vector3d h(3e-9, 0, 0);
  const double a = 0.1;  // the normal turns by 0.1 rad about z
  RotateIntoPlane(h, Eigen::Vector3d(std::sin(a), std::cos(a), 0));
  EXPECT_NEAR(h.norm(), 3e-9, 1e-21);
  EXPECT_NEAR(h.dot(Eigen::Vector3d(std::sin(a), std::cos(a), 0)), 0.0, 1e-21);
}

class EpsdRollingTest : public ::testing::Test {
 protected:
  static constexpr double kMuR = 0.5, kEtaR = 0.3, kDelta = 1e-6, kR = 5e-5, kDt = 1e-8, kW = 20.0;
  double k_n() const { return 4.0 / 3.0 * kYStar * std::sqrt(kR * kDelta); }
  double f_n() const { return k_n() * kDelta; }
  double k_r() const { return 2.25 * k_n() * kMuR * kMuR * kR * kR; }
};

TEST_F(EpsdRollingTest, SpringGrowsAtKrToTheCapThenHolds) {
  using Law = ContactLaw<HertzNormal, NoDamping, NoTangential, EpsdRolling<false>>;
  static_assert(Law::kHistorySize == 3 && Law::kNeedsSpin);
  Law law(HertzNormal{kYStar}, {}, {}, EpsdRolling<false>{kMuR, 0.0});
  ContactGeometry g = Pair(kDelta, kR);
  g.w_rel = Eigen::Vector3d(0, 0, kW);  // relative rotation about z, in the contact plane (n = y)
  double history[3] = {0, 0, 0};
  ContactResult out;
  DissipationLedger ledger;
  const double m_max = kMuR * kR * f_n();
  const int elastic_steps = static_cast<int>(m_max / (k_r() * kW * kDt)) - 1;
  for (int k = 1; k <= elastic_steps; ++k) {
    law.Evaluate<false>(g, kDt, history, out, ledger);
    ASSERT_FALSE(out.rolling_at_cap);
    EXPECT_NEAR(out.moment_i.z(), -k_r() * kW * kDt * k, 1e-9 * m_max);
  }
  for (int k = 0; k < 50; ++k) law.Evaluate<false>(g, kDt, history, out, ledger);
  EXPECT_TRUE(out.rolling_at_cap);
  // |M_r| = mu_r R* f_n exactly at slip (the effective-radius convention of docs/theory/contact-law.md,
  // "Rolling resistance: elastic-plastic spring-dashpot")
  EXPECT_NEAR(out.moment_i.norm(), m_max, 1e-12 * m_max);
  EXPECT_NEAR(ledger.rolling_plastic, m_max * kW * kDt * 50, 0.05 * m_max * kW * kDt * 50);
  // elastic unloading from the cap
  g.w_rel = -g.w_rel;
  law.Evaluate<false>(g, kDt, history, out, ledger);
  EXPECT_FALSE(out.rolling_at_cap);
  EXPECT_NEAR(out.moment_i.norm(), m_max - k_r() * kW * kDt, 1e-9 * m_max);
}

TEST_F(EpsdRollingTest, DashpotActsBelowTheCapAndIsOffAtIt) {
  using Law = ContactLaw<HertzNormal, NoDamping, NoTangential, EpsdRolling<true>>;
  Law law(HertzNormal{kYStar}, {}, {}, EpsdRolling<true>{kMuR, kEtaR});
  ContactGeometry g = Pair(kDelta, kR);
  g.w_rel = Eigen::Vector3d(kW, 0, 0);
  double history[3] = {0, 0, 0};
  ContactResult out;
  DissipationLedger ledger;
  law.Evaluate<false>(g, kDt, history, out, ledger);
  const double c_r = 2.0 * kEtaR * std::sqrt(g.i_eff * k_r());
  ASSERT_FALSE(out.rolling_at_cap);
  EXPECT_NEAR(out.moment_i.x(), -k_r() * kW * kDt - c_r * kW, 1e-12 * std::abs(c_r * kW));
  EXPECT_NEAR(history[0], -k_r() * kW * kDt, 1e-20);  // the dashpot is not stored in the spring
  EXPECT_NEAR(ledger.rolling_viscous, c_r * kW * kW * kDt, 1e-12 * c_r * kW * kW * kDt);
  for (int k = 0; k < 100000 && !out.rolling_at_cap; ++k) law.Evaluate<false>(g, kDt, history, out, ledger);
  ASSERT_TRUE(out.rolling_at_cap);
  const double before = ledger.rolling_viscous;
  law.Evaluate<false>(g, kDt, history, out, ledger);
  EXPECT_NEAR(out.moment_i.norm(), kMuR * kR * f_n(), 1e-12 * kMuR * kR * f_n());  // no dashpot at the cap
  EXPECT_EQ(ledger.rolling_viscous, before);
}

TEST_F(EpsdRollingTest, TwistingAboutTheNormalIsNotResisted) {
  using Law = ContactLaw<HertzNormal, NoDamping, NoTangential, EpsdRolling<true>>;
  Law law(HertzNormal{kYStar}, {}, {}, EpsdRolling<true>{kMuR, kEtaR});
  ContactGeometry g = Pair(kDelta, kR);
  g.w_rel = Eigen::Vector3d(0, kW, 0);  // spin about the normal
  double history[3] = {0, 0, 0};
  ContactResult out;
  DissipationLedger ledger;
  law.Evaluate<false>(g, kDt, history, out, ledger);
  EXPECT_EQ(out.moment_i.norm(), 0.0);
}

TEST(ContactLaw, RestitutionDampingCoefficientsFollowTheHertzViscoelasticForm) {
  const double e = 0.8;
  const auto d = RestitutionDamping::FromRestitution(e, kYStar, kGStar);
  const double beta = std::log(e) / std::sqrt(std::log(e) * std::log(e) + M_PI * M_PI);
  EXPECT_NEAR(d.beta, beta, 1e-15);
  const double sqrt_rd = 7e-6, m = 2e-5;
  EXPECT_NEAR(d.GammaN(sqrt_rd, m), -2 * std::sqrt(5.0 / 6) * beta * std::sqrt(2 * kYStar * sqrt_rd * m), 1e-12);
  EXPECT_NEAR(d.GammaT(sqrt_rd, m), -2 * std::sqrt(5.0 / 6) * beta * std::sqrt(8 * kGStar * sqrt_rd * m), 1e-12);
}

}  // namespace
}  // namespace gouge::dem
