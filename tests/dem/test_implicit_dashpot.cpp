// The implicit rolling dashpot (time.rolling_dashpot = "implicit"; docs/theory/time-integration.md,
// "The implicit rolling dashpot"): stable far above the explicit dashpot's limit, applies the scene's
// C_r at the spins the step ends with (the stable scheme applies C_eff < C_r), follows the one-step map
// derived for one grain between two plates and converges to the exact decay, only dissipates, and a
// restart continues it bit for bit.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "dem/contact/effective.h"
#include "dem/contact/rolling.h"
#include "dem/implicit_dashpot.h"
#include "dem/restart.h"
#include "dem/time_step.h"
#include "tests/dem/scene_fixture.h"

namespace gouge::dem {
namespace {

using testing::BaseSceneText;
using testing::MakeEngine;
using testing::Replace;

constexpr double kR = 1e-3, kOverlap = 1e-7;
constexpr double kW0 = 1e-3;  // rad/s: far below the rolling cap over these steps
constexpr int kGrains = 8;
constexpr double kMuR = 1.0, kEtaR = 1.0;  // the explicit limit far below the chain's normal mode

// The scene of these tests: rolling spring and dashpot, no tangential spring (it does not enter the
// rolling modes of equal grains), the given scheme and step; without `dashpot`, the spring alone.
Scene RollingScene(const std::string& scheme, double dt, double lx, bool dashpot = true) {
  std::string t = BaseSceneText();
  t = Replace(t, "rolling_resistance = false", "rolling_resistance = true");
  if (dashpot) t = Replace(t, "rolling_damping = false", "rolling_damping = true");
  t = Replace(t, "tangential_friction = true", "tangential_friction = false");
  char material[128];
  std::snprintf(material, sizeof material, "rolling_friction = %.17g\nrolling_damping = %.17g", kMuR, kEtaR);
  if (!dashpot) std::snprintf(material, sizeof material, "rolling_friction = %.17g", kMuR);
  t = Replace(t, "friction = 0.5", material);
  char lx_text[64];
  std::snprintf(lx_text, sizeof lx_text, "lx = %.17g", lx);
  t = Replace(t, "lx = 0.01", lx_text);
  char dt_text[160];
  std::snprintf(dt_text, sizeof dt_text, "dt = %.17g\nallow_unstable = true%s%s%s", dt,
                dashpot ? "\nrolling_dashpot = \"" : "", dashpot ? scheme.c_str() : "", dashpot ? "\"" : "");
  t = Replace(t, "dt = 1.0e-8", dt_text);
  return ParseSceneText(t, "implicit-dashpot.toml");
}

struct Mode {
  double inertia = 0.0, i_star = 0.0, k_r = 0.0, c_r = 0.0;
  double w2 = 0.0, g = 0.0;  // theta'' = -w2 theta - g theta'
};

// One contact of two equal grains (or a grain and a plate: i_star = I + m R^2, r_eff = R) at overlap kOverlap;
// `contacts` contacts per grain, each seeing `spin_factor` times the grain's spin.
Mode ModeOf(bool plate, double contacts, double spin_factor) {
  const double y_star = EffectiveYoungs(7e10, 0.3);
  const double m = 2500.0 * 4.0 / 3.0 * M_PI * kR * kR * kR;
  const double r_eff = plate ? kR : 0.5 * kR;
  Mode c;
  c.inertia = 0.4 * m * kR * kR;
  const double k_n = 4.0 / 3.0 * y_star * std::sqrt(r_eff * kOverlap);
  c.k_r = 2.25 * k_n * kMuR * kMuR * r_eff * r_eff;
  c.i_star = plate ? c.inertia + m * kR * kR : 0.5 * (c.inertia + m * kR * kR);
  c.c_r = 2.0 * kEtaR * std::sqrt(c.i_star * c.k_r);
  c.w2 = contacts * spin_factor * c.k_r / c.inertia;
  c.g = contacts * spin_factor * c.c_r / c.inertia;
  return c;
}

// A periodic chain of equal grains along x; spins alternate in sense about z (the fastest rolling
// mode) plus, with `mixed`, components along x (twisting: the dashpot must not act on it) and y.
Engine Chain(const std::string& scheme, double dt, bool mixed = false) {
  const double spacing = 2.0 * kR - kOverlap;
  const Scene s = RollingScene(scheme, dt, kGrains * spacing);
  std::vector<Eigen::Vector3d> x, v, w;
  for (int i = 0; i < kGrains; ++i) {
    x.emplace_back((i + 0.5) * spacing, 5e-3, 5e-3);
    v.emplace_back(0, 0, 0);
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    w.emplace_back(mixed ? 0.3 * kW0 * (i % 3) : 0.0, mixed ? 0.5 * kW0 * sign * (i % 4) / 3.0 : 0.0, sign * kW0);
  }
  return MakeEngine(s, x, v, kR, 0.0, 0.05, {}, w);
}

double ChainLimit() {
  const Mode c = ModeOf(false, 2.0, 2.0);
  return DampedModeStepLimit(c.w2, c.g);
}

double Amplitude(const Engine& e) {
  double amp = 0.0;
  for (int i = 0; i < e.state().particles.size(); ++i) amp = std::max(amp, e.state().particles.w.col(i).norm());
  return amp;
}

TEST(ImplicitDashpot, StableFarAboveTheExplicitLimit) {
  const double limit = ChainLimit();
  // (up to 4x: beyond, the chain's Hertz normal mode, balanced but seeded by round-off, is unstable)
  for (double f : {1.5, 2.5, 4.0}) {
    Engine e = Chain("implicit", f * limit);
    for (int k = 0; k < 400; ++k) e.Step();
    const double growth = Amplitude(e) / kW0;
    RecordProperty("growth_at_" + std::to_string(f), std::to_string(growth));
    EXPECT_LT(growth, 1.0) << "implicit dashpot at " << f << " x the explicit limit";
    // the explicit dashpot is unstable there (the test can tell the two apart)
    Engine x = Chain("explicit", f * limit);
    for (int k = 0; k < 400; ++k) x.Step();
    std::printf("%.2g x the explicit limit: growth over 400 steps implicit %.3g, explicit %.3g\n", f, growth,
                Amplitude(x) / kW0);
    EXPECT_GT(Amplitude(x) / kW0, 10.0) << "explicit dashpot at " << f << " x its limit";
  }
}

TEST(ImplicitDashpot, SpringLimitOfTheLinearModeIsTheClosedForm) {
  // the one-step map on (theta, half-step omega) with the damping on the new velocity:
  // theta' = theta + dt u, u' = (u - dt w2 theta') / (1 + g dt); its spectral radius crosses 1 at the limit
  auto radius = [](double w2, double g, double dt) {
    Eigen::Matrix2d m;
    const double d = 1.0 + g * dt;
    m << 1.0, dt, -dt * w2 / d, (1.0 - w2 * dt * dt) / d;
    return m.eigenvalues().cwiseAbs().maxCoeff();
  };
  for (double zeta : {0.0, 0.1, 1.0, 10.0}) {
    const double w2 = 4.0, g = 2.0 * zeta * 2.0;
    const double limit = ImplicitDampedModeStepLimit(w2, g);
    EXPECT_LE(radius(w2, g, 0.999 * limit), 1.0 + 1e-12) << zeta;
    EXPECT_GT(radius(w2, g, 1.001 * limit), 1.0) << zeta;
    EXPECT_GE(limit, 2.0 / std::sqrt(w2) * (1.0 - 1e-15)) << "the damping never lowers the spring's limit";
  }
  EXPECT_TRUE(std::isinf(ImplicitDampedModeStepLimit(0.0, 1.0))) << "a dashpot alone: no limit";
}

// The dashpot moments one step applies, against C_r times the rolling velocities they act on (the
// implicit scheme: at the spins w' the next kick gives; the others: at the half-step spins the force
// saw): -sum over grains of T_d . w over sum over contacts of C_r |P_n (w_i - w_j)|^2. T_d is the
// scheme's torque minus that of the same step from the same state without the dashpot (the springs
// see the same half-step spins in both).
double DampingFraction(const std::string& scheme, double dt) {
  Engine with = Chain(scheme, dt, true);
  for (int k = 0; k < 5; ++k) with.Step();
  const Scene spring_only = RollingScene(scheme, dt, with.scene().lx, false);
  EngineState start = with.state();
  WidenHistory(start, with.kernel().HistorySize(), 3);
  Engine without(spring_only, start);
  with.Step();
  without.Step();
  const Particles& p = with.state().particles;
  const Mode c = ModeOf(false, 1.0, 1.0);
  double applied = 0.0, asked = 0.0;
  // the chain's contacts: grain i with i + 1 (periodic), normal +x
  const Eigen::Vector3d n(1.0, 0.0, 0.0);
  std::vector<Eigen::Vector3d> w_next(kGrains), t_d(kGrains);
  for (int i = 0; i < kGrains; ++i) {
    t_d[i] = p.t.col(i) - without.state().particles.t.col(i);
    w_next[i] = p.w.col(i) + 0.5 * dt * p.t.col(i) / p.inertia[i];
  }
  // the explicit scheme's moments act on the half-step spins the force saw: w - dt/2 T/I
  std::vector<Eigen::Vector3d> w_half(kGrains);
  for (int i = 0; i < kGrains; ++i) w_half[i] = p.w.col(i) - 0.5 * dt * p.t.col(i) / p.inertia[i];
  const std::vector<Eigen::Vector3d>& w_used = scheme == "implicit" ? w_next : w_half;
  for (int i = 0; i < kGrains; ++i) {
    const int j = (i + 1) % kGrains;
    Eigen::Vector3d u = w_used[i] - w_used[j];
    u -= u.dot(n) * n;
    asked += c.c_r * u.squaredNorm();
  }
  // T_d summed against each grain's spin is minus the dashpot power sum C |u|^2
  for (int i = 0; i < kGrains; ++i) applied -= t_d[i].dot(w_used[i]);
  return applied / asked;
}

TEST(ImplicitDashpot, AppliesTheScenesDampingAtEveryStep) {
  const double limit = ChainLimit();
  const Mode c = ModeOf(false, 2.0, 1.0);
  for (double f : {0.1, 0.5, 2.0, 4.0}) {
    const double dt = f * limit;
    const double implicit = DampingFraction("implicit", dt);
    const double stable = DampingFraction("stable", dt);
    // the stable scheme's coefficient for the chain's I_s = I / 4 (two contacts per grain)
    const double expected_stable = StableDashpotCoefficient(c.c_r, 0.25 * c.inertia, dt) / c.c_r;
    RecordProperty("implicit_fraction_at_" + std::to_string(f), std::to_string(implicit));
    RecordProperty("stable_fraction_at_" + std::to_string(f), std::to_string(stable));
    std::printf("dt = %.3g x explicit limit: C_eff / C_r implicit %.9f, stable %.4f (expected %.4f)\n", f, implicit,
                stable, expected_stable);
    EXPECT_NEAR(implicit, 1.0, 1e-6) << f;
    EXPECT_NEAR(stable, expected_stable, 1e-6 + 1e-6 * std::abs(expected_stable)) << f;
  }
  EXPECT_NEAR(DampingFraction("explicit", 0.1 * limit), 1.0, 1e-9);
}

// One grain between two flat plates, touching both with the same overlap (the normal forces cancel),
// spinning about z: I theta'' = -2 k_r theta - 2 C_r theta' (plate contacts: I* = I + m R^2, R* = R).
Engine Sandwich(double dt) {
  const Scene s = RollingScene("implicit", dt, 0.01);
  const double y = kR - kOverlap;
  return MakeEngine(s, {Eigen::Vector3d(5e-3, y, 5e-3)}, {Eigen::Vector3d::Zero()}, kR, 0.0, 2.0 * y, {},
                    {Eigen::Vector3d(0.0, 0.0, kW0)});
}

TEST(ImplicitDashpot, OneGrainOnPlatesFollowsItsMapAndTheExactDecay) {
  const Mode c = ModeOf(true, 2.0, 1.0);
  // the exact spin (theta(0) = 0, omega(0) = kW0)
  const std::complex<double> root = std::sqrt(std::complex<double>(c.g * c.g - 4.0 * c.w2, 0.0));
  const std::complex<double> l1 = 0.5 * (-c.g + root), l2 = 0.5 * (-c.g - root);
  auto exact = [&](double t) { return std::real((l1 * std::exp(l1 * t) - l2 * std::exp(l2 * t)) / (l1 - l2)); };
  const double t_end = 2.0 / c.g;
  const double limit = DampedModeStepLimit(c.w2, c.g);
  std::vector<double> errors;
  for (double f : {0.4, 0.2, 0.1, 0.05}) {
    const double dt = t_end / std::round(t_end / (f * limit));
    Engine e = Sandwich(dt);
    // the scheme's map: u_{n+1} = (u_n - dt w2 theta_{n+1}) / (1 + g dt), theta_{n+1} = theta_n + dt u_n,
    // u the half-step spin; the engine's full-step spin is the mean of two half-step ones
    // the set-up evaluation's torque is the springs' first increment, -2 k_r dt kW0 (no dashpot)
    double theta = 0.0, u = kW0 * (1.0 - 0.5 * dt * dt * c.w2);
    double worst = 0.0;
    const int steps = static_cast<int>(std::lround(t_end / dt));
    for (int k = 0; k < steps; ++k) {
      e.Step();
      theta += dt * u;
      const double u_next = (u - dt * c.w2 * theta) / (1.0 + c.g * dt);
      const double full = 0.5 * (u + u_next);
      u = u_next;
      worst = std::max(worst, std::abs(e.state().particles.w(2, 0) - full) / kW0);
    }
    EXPECT_LT(worst, 1e-10) << "the engine follows the derived map at " << f << " x the explicit limit";
    errors.push_back(std::abs(e.state().particles.w(2, 0) / kW0 - exact(steps * dt)));
    std::printf("dt = %.3g of the explicit limit: spin %.6f, exact %.6f, worst departure from the map %.2g\n", f,
                e.state().particles.w(2, 0) / kW0, exact(steps * dt), worst);
  }
  for (std::size_t k = 1; k < errors.size(); ++k) {
    const double order = std::log2(errors[k - 1] / errors[k]);
    RecordProperty("order_" + std::to_string(k), std::to_string(order));
    std::printf("error %.4g -> %.4g: order %.3f\n", errors[k - 1], errors[k], order);
    // first order (the coarsest pair, at 0.4 and 0.2 of the explicit limit, is not yet asymptotic: 0.80)
    EXPECT_GT(order, k == 1 ? 0.7 : 0.9) << errors[k - 1] << " -> " << errors[k];
    EXPECT_LT(order, 1.3) << errors[k - 1] << " -> " << errors[k];
  }
  EXPECT_LT(errors.back(), 0.03) << "within 3 % of the initial spin at 0.05 of the explicit limit";
  // far above the explicit limit (6x: the Hertz normal mode stays below omega dt = 2) the spin decays
  Engine big = Sandwich(6.0 * limit);
  for (int k = 0; k < 100; ++k) {
    big.Step();
    EXPECT_LE(std::abs(big.state().particles.w(2, 0)), kW0) << "step " << k;
  }
  EXPECT_LT(std::abs(big.state().particles.w(2, 0)), 0.1 * kW0);
}

TEST(ImplicitDashpot, OnlyDissipates) {
  const double limit = ChainLimit();
  for (double f : {0.5, 4.0}) {
    Engine e = Chain("implicit", f * limit, true);
    StepRecord first;
    e.Step(&first);
    const double start = e.RotationalEnergy() + first.elastic_energy + e.state().dissipation.Total();
    double last = e.state().dissipation.rolling_viscous;
    for (int k = 0; k < 300; ++k) {
      StepRecord rec;
      e.Step(&rec);
      const double d = e.state().dissipation.rolling_viscous;
      ASSERT_GE(d, last) << "step " << k;
      last = d;
      // the mechanical energy plus what the ledger booked never exceeds what the chain started with
      const double held = e.RotationalEnergy() + e.TranslationalEnergy() + rec.elastic_energy +
                          e.state().dissipation.Total();
      EXPECT_LE(held, start * (1.0 + 1e-9)) << "step " << k << " at " << f << " x the explicit limit";
    }
    EXPECT_GT(last, 0.0);
    EXPECT_LT(e.RotationalEnergy(), 0.5 * start);
    EXPECT_GT(e.kernel().DashpotStats().solves, 0);
    EXPECT_EQ(e.kernel().DashpotStats().unconverged, 0);
  }
}

TEST(ImplicitDashpot, RestartContinuesBitForBit) {
  // the restart carries the torques of the last solve (the first half kick after it uses them) and
  // the contacts' records
  Engine a = Chain("implicit", 3.0 * ChainLimit(), true);
  for (int k = 0; k < 200; ++k) a.Step();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("gouge_implicit_" + std::to_string(::getpid()) + ".restart"))
          .string();
  RunProgress progress;
  progress.scene_hash = 42;
  WriteRestart(path, a.state(), progress);
  EngineState restored;
  RunProgress read;
  ReadRestart(path, 42, restored, read);
  std::filesystem::remove(path);
  Engine b(a.scene(), std::move(restored));
  for (int k = 0; k < 200; ++k) {
    a.Step();
    b.Step();
  }
  EXPECT_TRUE(a.state().particles.w == b.state().particles.w);
  EXPECT_TRUE(a.state().particles.t == b.state().particles.t);
  EXPECT_TRUE(a.state().particles.x == b.state().particles.x);
  EXPECT_TRUE(a.state().list.history() == b.state().list.history());
  EXPECT_EQ(a.state().dissipation.rolling_viscous, b.state().dissipation.rolling_viscous);
  EXPECT_GT(a.state().dissipation.rolling_viscous, 0.0);
}

TEST(ImplicitDashpot, CostsNothingWithoutTheDashpot) {
  // eta_r = 0: the scene's kernel has no dashpot part, so no record and no solve
  const Scene s = RollingScene("implicit", 1e-8, 0.01, false);
  Engine e = MakeEngine(s, {Eigen::Vector3d(5e-3, 5e-3, 5e-3)}, {Eigen::Vector3d::Zero()}, kR, 0.0, 0.05);
  EXPECT_EQ(e.kernel().HistorySize(), 3);
  e.Step();
  EXPECT_EQ(e.kernel().DashpotStats().solves, 0);
}

}  // namespace
}  // namespace gouge::dem
