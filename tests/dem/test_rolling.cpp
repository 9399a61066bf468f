// Rolling resistance in the engine against closed forms: a sphere rocking on a flat plate under its
// weight (frequency sqrt(k_r / I*) with I* = I + m R^2, decay with damping ratio eta_r), and a pair
// rotating together as a rigid body, which must feel no rolling moment.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <complex>
#include <vector>

#include "dem/contact/effective.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::MakeEngine;
using testing::Replace;

constexpr double kR = 1e-3, kMuR = 0.1;

Scene RockingScene(double eta_r) {
  std::string t = BaseSceneText();
  t = Replace(t, "rolling_resistance = false", "rolling_resistance = true");
  t = Replace(t, "rolling_damping = false", eta_r > 0 ? "rolling_damping = true\ngravity = true" : "gravity = true");
  t = Replace(t, "friction = 0.5", "friction = 0.5\nrolling_friction = " + std::to_string(kMuR) +
                                       (eta_r > 0 ? "\nrolling_damping = " + std::to_string(eta_r) : ""));
  t = Replace(t, "dt = 1.0e-8", "dt = 1.0e-7");
  return ParseSceneText(t, "rocking.toml");
}

struct Mode {
  double omega;  // damped angular frequency, rad/s
  double zeta;   // damping ratio
};

// Slowest mode of the linearised sphere on a plate: translation x and rotation theta coupled by the
// tangential spring at the contact point, the rolling spring and dashpot acting on theta:
//   m x'' = -k_t (x + R theta),  I theta'' = -k_t R (x + R theta) - k_r theta - c_r theta'
Mode RockingMode(double m, double inertia, double k_t, double k_r, double c_r) {
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a(0, 2) = a(1, 3) = 1.0;
  a(2, 0) = -k_t / m;
  a(2, 1) = -k_t * kR / m;
  a(3, 0) = -k_t * kR / inertia;
  a(3, 1) = -(k_t * kR * kR + k_r) / inertia;
  a(3, 3) = -c_r / inertia;
  Eigen::EigenSolver<Eigen::Matrix4d> es(a);
  Mode best{1e300, 0};
  for (int k = 0; k < 4; ++k) {
    const std::complex<double> l = es.eigenvalues()[k];
    if (l.imag() > 0 && l.imag() < best.omega) best = {l.imag(), -l.real() / std::abs(l)};
  }
  return best;
}

struct Rocking {
  double period = 0.0;       // measured from zero crossings of w_z
  double log_decrement = 0;  // ln of the ratio of successive peaks of |w_z| (half a period apart)
  Mode expected;
  double rigid_omega = 0.0;  // sqrt(k_r / (I + m R^2))
};

Rocking Rock(double eta_r) {
  const Scene s = RockingScene(eta_r);
  const double y_star = EffectiveYoungs(s.material.youngs_modulus, s.material.poisson_ratio);
  const double g_star = EffectiveShear(s.material.youngs_modulus, s.material.poisson_ratio);
  const double m = s.material.density * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double inertia = 0.4 * m * kR * kR;
  // static overlap under the weight: m g = (4/3) Y* sqrt(R) delta^(3/2)
  const double delta = std::pow(m * 9.81 / (4.0 / 3.0 * y_star * std::sqrt(kR)), 2.0 / 3.0);
  const double k_n = 4.0 / 3.0 * y_star * std::sqrt(kR * delta);
  const double k_t = 8.0 * g_star * std::sqrt(kR * delta);
  const double k_r = 2.25 * k_n * kMuR * kMuR * kR * kR;
  const double i_star = inertia + m * kR * kR;
  const double c_r = 2.0 * eta_r * std::sqrt(i_star * k_r);
  Rocking out;
  out.expected = RockingMode(m, inertia, k_t, k_r, c_r);
  out.rigid_omega = std::sqrt(k_r / i_star);

  // start rolling without slip at 10 % of the rolling cap's angular amplitude
  const double theta_cap = kMuR * kR * m * 9.81 / k_r;
  const double w0 = 0.1 * theta_cap * out.rigid_omega;
  Engine e = MakeEngine(s, {Eigen::Vector3d(5e-3, kR - delta, 5e-3)}, {Eigen::Vector3d(-kR * w0, 0, 0)}, kR, 0.0, 0.05,
                        {}, {Eigen::Vector3d(0, 0, w0)});
  const double period_guess = 2 * M_PI / out.expected.omega;
  std::vector<double> crossings, peaks;
  double prev = w0, peak = 0.0;
  const int steps = static_cast<int>(6 * period_guess / s.dt);
  for (int k = 0; k < steps; ++k) {
    e.Step();
    const double w = e.state().particles.w(2, 0);
    peak = std::max(peak, std::abs(w));
    if ((w > 0) != (prev > 0)) {
      // linear interpolation of the crossing time
      crossings.push_back(e.state().time - s.dt * w / (w - prev));
      peaks.push_back(peak);
      peak = 0.0;
    }
    prev = w;
  }
  EXPECT_GE(crossings.size(), 8u);
  out.period = 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  // peaks between crossings k and k+1, for k >= 1 (the first one includes the start)
  out.log_decrement = std::log(peaks[1] / peaks[peaks.size() - 1]) / static_cast<double>(peaks.size() - 2);
  return out;
}

TEST(Rolling, SphereRockingOnAPlateOscillatesAtSqrtKrOverIStar) {
  const Rocking r = Rock(0.0);
  const double expected = 2 * M_PI / r.expected.omega;
  EXPECT_NEAR(r.period, expected, 0.01 * expected);
  // with a stiff tangential spring the coupled mode is the rolling-without-slip oscillator
  EXPECT_NEAR(r.expected.omega, r.rigid_omega, 0.03 * r.rigid_omega);
  EXPECT_NEAR(r.log_decrement, 0.0, 0.01);  // no damping: no decay
}

TEST(Rolling, RockingDecaysWithDampingRatioEtaR) {
  const double eta_r = 0.05;
  const Rocking r = Rock(eta_r);
  // per half period the amplitude falls by exp(-pi zeta / sqrt(1 - zeta^2))
  const double z = r.expected.zeta;
  const double expected = M_PI * z / std::sqrt(1 - z * z);
  EXPECT_NEAR(r.log_decrement, expected, 0.05 * expected);
  EXPECT_NEAR(z, eta_r, 0.1 * eta_r);  // and the mode's damping ratio is eta_r for a stiff tangential spring
}

TEST(Rolling, PairRotatingAsARigidBodyFeelsNoRollingMoment) {
  std::string t = BaseSceneText();
  t = Replace(t, "rolling_resistance = false", "rolling_resistance = true");
  t = Replace(t, "rolling_damping = false", "rolling_damping = true");
  t = Replace(t, "friction = 0.5", "friction = 0.5\nrolling_friction = 0.5\nrolling_damping = 0.5");
  const Scene s = ParseSceneText(t, "t.toml");
  const double overlap = 1e-7;
  const Eigen::Vector3d c(5e-3, 5e-3, 5e-3);
  // a rigid rotation about c, perpendicular to the line of centres: without the constraint forces of a
  // true rigid body the free grains follow it to second order in time, so the test runs 20 steps
  const Eigen::Vector3d omega(300.0, 0.0, 500.0);  // rad/s
  const Eigen::Vector3d a = c - Eigen::Vector3d(0, kR - 0.5 * overlap, 0), b = c + Eigen::Vector3d(0, kR - 0.5 * overlap, 0);
  Engine e = MakeEngine(s, {a, b}, {omega.cross(a - c), omega.cross(b - c)}, kR, 0.0, 0.05, {}, {omega, omega});
  ContactSnapshot contacts;
  StepRecord rec;
  for (int k = 0; k < 20; ++k) {
    if (k == 19) rec.contacts = &contacts;
    e.Step(k == 19 ? &rec : nullptr);
  }
  ASSERT_EQ(rec.particle_contacts, 1);
  const double f_n = contacts.normal_force[0];
  // resisting the absolute spin instead of the relative one would reach 2/3 of the cap mu_r R* f_n here
  EXPECT_LT(contacts.moment.col(0).norm(), 1e-9 * 0.5 * 0.5 * kR * f_n);
  // and the tangential force stays zero too (no relative sliding in a rigid motion)
  const Eigen::Vector3d n = contacts.branch.col(0).normalized();
  const Eigen::Vector3d ft = contacts.force.col(0) - contacts.force.col(0).dot(n) * n;
  EXPECT_LT(ft.norm(), 1e-6 * f_n);
}

}  // namespace
}  // namespace gouge::dem
