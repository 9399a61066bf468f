// Coarse-grained fields (docs/theory/homogenization.md#fields) on synthetic snapshots with closed-form answers.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "homogenize/balance_checks.h"
#include "homogenize/coarse_grain.h"
#include "synthetic.h"

namespace gouge::homogenize {
namespace {

using testing::AddGrain;
using testing::AddPairContact;
using testing::AddPlateContact;
using testing::EmptySnapshot;

ProfileGrid PointsGrid(std::initializer_list<double> ys) {
  ProfileGrid g;
  g.y.resize(static_cast<Eigen::Index>(ys.size()));
  Eigen::Index i = 0;
  for (double y : ys) g.y(i++) = y;
  g.near_plate.setConstant(g.y.size(), false);
  return g;
}

double MaxAbs(const Eigen::ArrayXXd& a) { return a.abs().maxCoeff(); }

// MercuryCG's CGParticleParticleUnitTest in 1D: two grains, one contact with a tangential force and a
// contact moment. With a Heaviside kernel wider than the segment, every weight is 1/V, V = 2cA.
TEST(CgFields, TwoGrainsGiveLoveWeberStressExactly) {
  dem::Snapshot s = EmptySnapshot(0.01, 0.008, 0.0, 0.01);
  const Eigen::Vector3d vp(0.1, -0.02, 0.03), vq(-0.05, 0.04, 0.0);
  const Eigen::Vector3d wp(1.0, -2.0, 3.0), wq(-4.0, 0.5, 2.0);
  const int p = AddGrain(s, {0.002, 0.004, 0.003}, 0.5e-3, 2650.0, vp, wp);
  const int q = AddGrain(s, {0.0025, 0.0048, 0.0031}, 0.45e-3, 2650.0, vq, wq);
  const Eigen::Vector3d f(0.3, -1.2, 0.1), m(1e-5, -2e-5, 3e-5);
  const double alpha = 0.6;
  AddPairContact(s, p, q, f, m, alpha);
  const Eigen::Vector3d l(0.5e-3, 0.8e-3, 0.1e-3);

  const double c = 5e-3;
  HeavisideKernel k(c / std::sqrt(3.0));
  CoarseGrain<YCoordinates, HeavisideKernel> cg(k, PointsGrid({0.0041, 0.0044, 0.0047}));
  const Profile pr = cg.Evaluate(s);
  const double vol = 2.0 * c * s.area();
  const double mp = s.particles.mass[p], mq = s.particles.mass[q];
  const double ip = s.particles.inertia[p], iq = s.particles.inertia[q];
  const Eigen::Vector3d lxf = l.cross(f);
  const Eigen::Vector3d dv = vp - vq;
  for (Eigen::Index g = 0; g < 3; ++g) {
    EXPECT_NEAR(pr.rho(g), (mp + mq) / vol, 1e-12 * (mp + mq) / vol);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(pr.micro_rotation_rate(i, g), (ip * wp(i) + iq * wq(i)) / (ip + iq), 1e-12);
      EXPECT_NEAR(pr.velocity(i, g), (mp * vp(i) + mq * vq(i)) / (mp + mq), 1e-14);
      for (int j = 0; j < 3; ++j) {
        // Love-Weber: f_i L_j / V. Couple stress (docs/theory/homogenization.md#fields): [m_i + (alpha - 1/2)(L x f)_i] L_j / V.
        EXPECT_NEAR(pr.sigma_c(Tij(i, j), g), f(i) * l(j) / vol, 1e-12 * 1.2 * 0.8e-3 / vol);
        EXPECT_NEAR(pr.mu_c(Tij(i, j), g), (m(i) + (alpha - 0.5) * lxf(i)) * l(j) / vol, 1e-12 * 1e-8 / vol);
        // Kinetic stress of two grains: -(m_p m_q / (m_p + m_q)) dv_i dv_j / V.
        const double sk = -(mp * mq / (mp + mq)) * dv(i) * dv(j) / vol;
        EXPECT_NEAR(pr.sigma_k(Tij(i, j), g), sk, 1e-12 * mp * 0.02 / vol);
      }
    }
  }

  // Gaussian at the segment midpoint: psi = erf(L_y / (2 sqrt2 w)) / (L_y erf(3 / sqrt2)).
  const double w = 0.4e-3;
  GaussianKernel gk(w);
  const double y_mid = 0.004 + 0.5 * l(1);
  CoarseGrain<YCoordinates, GaussianKernel> gcg(gk, PointsGrid({y_mid}));
  const Profile gp = gcg.Evaluate(s);
  const double psi = std::erf(l(1) / (2.0 * std::sqrt(2.0) * w)) / (l(1) * std::erf(3.0 / std::sqrt(2.0)));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double expect = f(i) * l(j) * psi / s.area();
      EXPECT_NEAR(gp.sigma_c(Tij(i, j), 0), expect, 1e-12 * 1.2 * 0.8e-3 * psi / s.area());
    }
  }
}

TEST(CgFields, FrictionlessNonRollingContactHasNoCoupleStress) {
  dem::Snapshot s = EmptySnapshot(0.01, 0.01, 0.0, 0.01);
  const int p = AddGrain(s, {0.002, 0.004, 0.003}, 0.5e-3);
  const int q = AddGrain(s, {0.0028, 0.0049, 0.0026}, 0.5e-3);
  const Eigen::Vector3d l = s.particles.x.col(q) - s.particles.x.col(p);
  AddPairContact(s, p, q, -3.0 * l.normalized(), Eigen::Vector3d::Zero(), 0.5);
  GaussianKernel k(0.5e-3);
  CoarseGrain<YCoordinates, GaussianKernel> cg(k, MakeProfileGrid(0.0, 0.01, 0.5e-3, 1.5e-3));
  const Profile pr = cg.Evaluate(s);
  const double sigma_scale = MaxAbs(pr.sigma_c);
  EXPECT_GT(sigma_scale, 0.0);
  // mu^c = (L x f) L (alpha psi - psi1) + m L psi = 0 when f is parallel to L and m = 0.
  EXPECT_LT(MaxAbs(pr.mu_c), 1e-15 * sigma_scale * l.norm());
  // And the stress of a central force is symmetric.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_LT(MaxAbs(pr.sigma_c.row(Tij(i, j)) - pr.sigma_c.row(Tij(j, i))), 1e-14 * sigma_scale);
    }
  }
}

TEST(CgFields, IsolatedGrainDensityAndSpinAtItsCentre) {
  dem::Snapshot s = EmptySnapshot(0.01, 0.01, 0.0, 0.02);
  const Eigen::Vector3d w(3.0, -1.0, 7.0);
  const int p = AddGrain(s, {0.002, 0.005, 0.003}, 0.5e-3, 2650.0, Eigen::Vector3d::Zero(), w);
  AddGrain(s, {0.002, 0.015, 0.003}, 0.5e-3);  // far beyond the cutoff
  const double width = 1e-3;
  GaussianKernel k(width);
  CoarseGrain<YCoordinates, GaussianKernel> cg(k, PointsGrid({0.005}));
  const Profile pr = cg.Evaluate(s);
  const double peak = 1.0 / (std::sqrt(2.0 * M_PI) * width * std::erf(3.0 / std::sqrt(2.0)));
  EXPECT_NEAR(pr.rho(0), s.particles.mass[p] * peak / s.area(), 1e-12 * pr.rho(0));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pr.micro_rotation_rate(i, 0), w(i), 1e-13);
  // Volume fraction: (4/3 pi r^3) phi(0) / A.
  EXPECT_NEAR(pr.nu(0), 4.0 / 3.0 * M_PI * 1.25e-10 * peak / s.area(), 1e-12 * pr.nu(0));
}

// C2, C3, C4 and the Love-Weber identity are identities of the coarse graining: they hold to round-off
// for any forces, here random ones (grains out of equilibrium), for each kernel.
template <class K>
void CheckIdentities(const dem::Snapshot& s, double w) {
  K k(w);
  CoarseGrain<YCoordinates, K> cg(k, DefaultGrid(s, k));
  const Profile pr = cg.Evaluate(s);
  const BalanceReport r = CheckBalances(s, pr);
  EXPECT_LT(r.momentum_error, 1e-12) << K::kName;
  EXPECT_LT(r.angular_error, 1e-12) << K::kName;
  EXPECT_LT(r.mass_error, 1e-13) << K::kName;
  EXPECT_LT(r.shear.identity_error, 1e-12) << K::kName;
  EXPECT_LT(r.normal.identity_error, 1e-12) << K::kName;
  // Not trivially zero: the right-hand sides are large.
  EXPECT_GT(MaxAbs(pr.momentum_scale), 1e3) << K::kName;
}

TEST(CgFields, BalanceIdentitiesHoldToRoundOffForAnyForces) {
  std::mt19937 rng(7);
  const dem::Snapshot s = testing::RandomContactNetwork(rng, 60, 4e-3, 3e-3, 0.0, 8e-3, 0.4e-3, 0.6e-3, 1.3e-3);
  ASSERT_GT(s.contacts.size(), 60u);
  CheckIdentities<GaussianKernel>(s, 0.5e-3);
  CheckIdentities<LucyKernel>(s, 0.5e-3);
  CheckIdentities<HeavisideKernel>(s, 0.5e-3);
  CheckIdentities<GaussianKernel>(s, 0.13e-3);  // narrower than the segments
}

// A packing whose contact forces and moments put every grain in exact force and torque balance: then
// d_y sigma^c_iy + t_i = 0 and d_y mu^c_iy + eps sigma^c + c_i = 0 pointwise, and C1 closes exactly.
TEST(CgFields, StaticPackingInExactBalance) {
  std::mt19937 rng(11);
  dem::Snapshot s = testing::RandomContactNetwork(rng, 50, 4e-3, 3e-3, 0.0, 7e-3, 0.4e-3, 0.6e-3, 1.4e-3);
  const double imbalance = testing::Equilibrate(s);
  ASSERT_LT(imbalance, 1e-12);
  GaussianKernel k(0.5e-3);
  CoarseGrain<YCoordinates, GaussianKernel> cg(k, DefaultGrid(s, k));
  const CosseratFields f = cg.Accumulate(s);
  const double t_scale = MaxAbs(f.plate_force);
  ASSERT_GT(t_scale, 1e3);
  EXPECT_LT(MaxAbs(f.force_density), 1e-10 * t_scale);  // the grains are in balance
  EXPECT_LT(MaxAbs(f.d_sigma_c_y + f.plate_force), 1e-10 * t_scale);
  const Profile pr = DeriveProfile(f, cg.grid(), k.width(), true);
  EXPECT_LT(MaxAbs(pr.angular_residual), 1e-10 * MaxAbs(pr.angular_scale));
  EXPECT_LT(MaxAbs(f.torque_density), 1e-9 * MaxAbs(pr.angular_scale));
  const BalanceReport r = CheckBalances(s, pr);
  for (const GlobalStressCheck* c : {&r.shear, &r.normal}) {
    // Exact layer integral: (1/H_c) int sigma^c_iy dy = F^top_i / A.
    EXPECT_NEAR(c->contact_mean, c->plate_traction, 1e-10 * std::abs(c->plate_traction));
    EXPECT_LT(std::abs(c->love_weber_remainder), 1e-10 * std::abs(c->plate_traction));
    // The grid integral of the profile (trapezoid, spacing w/4) agrees to quadrature accuracy.
    EXPECT_LT(std::abs(c->mismatch), 2e-3);
  }
}

// Analytic gradients (docs/theory/homogenization.md#fields) against central differences of the fields themselves. Lucy is C1,
// so its fields are differentiable everywhere; this also checks psi1 (closed form from Phi, Psi)
// against d_y(L_y psi1) = psi - phi(u - L_y).
TEST(CgFields, AnalyticGradientsMatchFiniteDifferences) {
  std::mt19937 rng(5);
  const dem::Snapshot s = testing::RandomContactNetwork(rng, 40, 4e-3, 3e-3, 0.0, 6e-3, 0.4e-3, 0.6e-3, 1.3e-3);
  LucyKernel k(0.6e-3);
  const double h = 1e-8;
  const ProfileGrid base = MakeProfileGrid(0.0, 6e-3, 0.6e-3, 0.0, 0.37e-3);
  auto shifted = [&](double dy) {
    ProfileGrid g = base;
    g.y += dy;
    return CoarseGrain<YCoordinates, LucyKernel>(k, g).Accumulate(s);
  };
  const CosseratFields f0 = shifted(0.0), fp = shifted(h), fm = shifted(-h);
  auto check = [&](const Eigen::ArrayXXd& analytic, const Eigen::ArrayXXd& plus, const Eigen::ArrayXXd& minus,
                   const char* what) {
    const Eigen::ArrayXXd fd = (plus - minus) / (2 * h);
    const double scale = MaxAbs(fd);
    ASSERT_GT(scale, 0.0) << what;
    EXPECT_LT(MaxAbs(analytic - fd), 1e-5 * scale) << what;
  };
  check(f0.d_rho.transpose(), fp.rho.transpose(), fm.rho.transpose(), "rho");
  check(f0.d_j, fp.j, fm.j, "j");
  check(f0.d_spin, fp.spin, fm.spin, "spin");
  Array3X sp(3, base.size()), sm(3, base.size()), mp(3, base.size()), mm(3, base.size());
  for (int i = 0; i < 3; ++i) {
    sp.row(i) = fp.sigma_c.row(Tij(i, 1));
    sm.row(i) = fm.sigma_c.row(Tij(i, 1));
    mp.row(i) = fp.mu_c.row(Tij(i, 1));
    mm.row(i) = fm.mu_c.row(Tij(i, 1));
  }
  check(f0.d_sigma_c_y, sp, sm, "sigma_c_iy");
  check(f0.d_mu_c_y, mp, mm, "mu_c_iy");
  // Total stress and couple stress, kinetic parts included (quotient rule on V).
  auto derive = [&](const CosseratFields& f, double dy) {
    ProfileGrid g = base;
    g.y += dy;
    return DeriveProfile(f, g, k.width(), true);
  };
  const Profile p0 = derive(f0, 0.0), pp = derive(fp, h), pm = derive(fm, -h);
  ASSERT_GT(MaxAbs(p0.sigma_k), 1e-3);  // the grains move: a kinetic part exists
  for (int i = 0; i < 3; ++i) {
    sp.row(i) = pp.sigma.row(Tij(i, 1));
    sm.row(i) = pm.sigma.row(Tij(i, 1));
    mp.row(i) = pp.mu.row(Tij(i, 1));
    mm.row(i) = pm.mu.row(Tij(i, 1));
  }
  check(p0.d_sigma_y, sp, sm, "sigma_iy");
  check(p0.d_mu_y, mp, mm, "mu_iy");
  Array3X kp(3, base.size()), km(3, base.size());
  for (int i = 0; i < 3; ++i) {
    kp.row(i) = pp.sigma_k.row(Tij(i, 1));
    km.row(i) = pm.sigma_k.row(Tij(i, 1));
  }
  check(p0.d_sigma_y - f0.d_sigma_c_y, kp, km, "sigma_k_iy");
}

// Rigid translation with a uniform spin: V = V0 and W = Omega exactly, zero strain rate, zero curvature,
// zero kinetic stress; the window fields give Delta U = V0 dt and Delta Theta = Omega dt.
TEST(CgFields, RigidMotionHasNoStrainRateNoCurvature) {
  std::mt19937 rng(3);
  dem::Snapshot s = testing::RandomContactNetwork(rng, 80, 4e-3, 3e-3, 0.0, 8e-3, 0.3e-3, 0.6e-3, 0.0);
  const Eigen::Vector3d v0(0.3, -0.01, 0.02), omega(5.0, -2.0, 40.0);
  const double dt = 1e-3;
  dem::Snapshot e = s;
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    s.particles.v.col(p) = v0;
    s.particles.w.col(p) = omega;
    e.particles.v.col(p) = v0;
    e.particles.w.col(p) = omega;
    e.particles.unwrapped_x.col(p) += v0 * dt;
    e.particles.x.col(p) += v0 * dt;
    e.particles.theta.col(p) += omega * dt;
  }
  GaussianKernel k(0.5e-3);
  CoarseGrain<YCoordinates, GaussianKernel> cg(k, MakeProfileGrid(1e-3, 7e-3, 0.5e-3, 0.0));
  const Profile pr = cg.Evaluate(s);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((pr.velocity.row(i) - v0(i)).abs().maxCoeff(), 1e-14);
    EXPECT_LT((pr.micro_rotation_rate.row(i) - omega(i)).abs().maxCoeff(), 1e-12);
    EXPECT_LT((pr.micro_rotation_rate_vol.row(i) - omega(i)).abs().maxCoeff(), 1e-12);
    EXPECT_LT((pr.relative_rotation_rate.row(i) - omega(i)).abs().maxCoeff(), 1e-9);
  }
  // Gradient scale: |V0| / w = 600 1/s; round-off only.
  EXPECT_LT(MaxAbs(pr.strain_rate), 1e-9);
  EXPECT_LT(MaxAbs(pr.velocity_gradient), 1e-9);
  EXPECT_LT(MaxAbs(pr.curvature_rate), 1e-6);  // scale |Omega| / w = 8e4
  EXPECT_LT(MaxAbs(pr.sigma_k), 1e-12);
  const WindowProfile wp = cg.EvaluateWindow(s, e);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((wp.delta_u.row(i) - v0(i) * dt).abs().maxCoeff(), 1e-16);
    EXPECT_LT((wp.delta_theta.row(i) - omega(i) * dt).abs().maxCoeff(), 1e-14);
  }
  EXPECT_LT(MaxAbs(wp.delta_macro_rotation), 1e-12);
  EXPECT_LT(MaxAbs(wp.d_delta_theta), 1e-9);
}

// Grains whose heights sample the layer finely (a lattice sheared off the y axis: grain k at
// y = (k + 1/2) delta, delta = w/40), so that the lattice sums reproduce the continuum integrals.
dem::Snapshot StaggeredLattice(int n, double delta, double lx, double lz) {
  dem::Snapshot s = EmptySnapshot(lx, lz, 0.0, n * delta);
  const double golden = 0.6180339887498949;
  for (int k = 0; k < n; ++k) {
    const double fx = std::fmod(k * golden, 1.0), fz = std::fmod(k * golden * golden, 1.0);
    AddGrain(s, {fx * lx, (k + 0.5) * delta, fz * lz}, 0.5e-3);
  }
  return s;
}

template <class K>
void CheckUniformShear(double w, double tol) {
  const double delta = w / 40.0, rate = 50.0;
  const int n = 1200;
  dem::Snapshot s = StaggeredLattice(n, delta, 4e-3, 4e-3);
  const double y_mid = 0.5 * n * delta;
  for (int p = 0; p < n; ++p) {
    // Simple shear V_x = -gamma_dot (y - y_mid) with grains spinning with the continuum, W_z = gamma_dot / 2.
    s.particles.v(0, p) = -rate * (s.particles.x(1, p) - y_mid);
    s.particles.w(2, p) = 0.5 * rate;
  }
  K k(w);
  // Bulk only: points farther than the cutoff from the lattice ends.
  const double margin = k.cutoff() + 2 * delta;
  CoarseGrain<YCoordinates, K> cg(k, MakeProfileGrid(margin, n * delta - margin, w, 0.0, 0.37 * w));
  const Profile pr = cg.Evaluate(s);
  const Eigen::ArrayXd exact_v = -rate * (pr.grid.y - y_mid);
  EXPECT_LT((pr.velocity.row(0).transpose() - exact_v).abs().maxCoeff(), tol * rate * w) << K::kName;
  EXPECT_LT((pr.shear_rate - rate).abs().maxCoeff(), tol * rate) << K::kName;
  EXPECT_LT((pr.strain_rate.row(Tij(0, 1)) + 0.5 * rate).abs().maxCoeff(), tol * rate) << K::kName;
  EXPECT_LT((pr.macro_rotation_rate.row(2) - 0.5 * rate).abs().maxCoeff(), tol * rate) << K::kName;
  EXPECT_LT(pr.relative_rotation_rate.row(2).abs().maxCoeff(), tol * rate) << K::kName;
  // Cosserat strain rate of a co-rotating flow is symmetric: gamma_xy = gamma_yx = -gamma_dot / 2.
  EXPECT_LT((pr.cosserat_strain_rate.row(Tij(0, 1)) + 0.5 * rate).abs().maxCoeff(), tol * rate) << K::kName;
  EXPECT_LT((pr.cosserat_strain_rate.row(Tij(1, 0)) + 0.5 * rate).abs().maxCoeff(), 1e-12 * rate) << K::kName;
  EXPECT_LT(pr.curvature_rate.abs().maxCoeff(), 1e-9 * rate / w) << K::kName;
  // Window version: displacements dt V and rotations dt W give Delta Omega_z = gamma_dot dt / 2 and no
  // relative rotation.
  const double dt = 1e-4;
  dem::Snapshot e = s;
  for (int p = 0; p < n; ++p) {
    e.particles.unwrapped_x.col(p) += dt * s.particles.v.col(p);
    e.particles.theta.col(p) += dt * s.particles.w.col(p);
  }
  const WindowProfile wp = cg.EvaluateWindow(s, e);
  EXPECT_LT((wp.delta_macro_rotation.row(2) - 0.5 * rate * dt).abs().maxCoeff(), tol * rate * dt) << K::kName;
  EXPECT_LT(wp.delta_relative_rotation.row(2).abs().maxCoeff(), tol * rate * dt) << K::kName;
}

TEST(CgFields, UniformShearGivesLinearVelocityAndExactStrainRate) {
  // Lucy is C1: its lattice sums converge as (delta/c)^4. The truncated Gaussian's jump at 3w leaves
  // O(delta phi(c)) and its gradients are divided by m1 = 1 - 2 c phi(c) (docs/theory/homogenization.md#fields).
  CheckUniformShear<LucyKernel>(0.5e-3, 1e-6);
  CheckUniformShear<GaussianKernel>(0.5e-3, 2e-3);
}

// Imposed rigid rotations of every grain give W = Omega exactly, whatever the radii (inertia weights);
// a spin that varies linearly in y gives the linear micro-rotation field and its curvature.
TEST(CgFields, ImposedRotationsGiveExactMicroRotation) {
  const double w = 0.5e-3, delta = w / 40;
  const int n = 1200;
  const double a = 30.0, b = 2e4;  // W_z = a + b (y - y_mid), rad/s
  const double y_mid = 0.5 * n * delta, dt = 2e-4;
  LucyKernel k(w);
  const double margin = k.cutoff() + 2 * delta;
  const ProfileGrid grid = MakeProfileGrid(margin, n * delta - margin, w, 0.0, 0.37 * w);
  CoarseGrain<YCoordinates, LucyKernel> cg(k, grid);

  // Polydisperse (radii 0.2-0.8 mm: inertia weights over three decades), uniform rotation rate.
  dem::Snapshot s = StaggeredLattice(n, delta, 4e-3, 4e-3);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ur(0.2e-3, 0.8e-3);
  const Eigen::Vector3d omega(-7.0, 11.0, 23.0);
  dem::Snapshot e = s;
  for (int p = 0; p < n; ++p) {
    const double r = ur(rng), m = 2650.0 * 4.0 / 3.0 * M_PI * r * r * r;
    for (dem::Snapshot* t : {&s, &e}) {
      t->particles.radius[p] = r;
      t->particles.mass[p] = m;
      t->particles.inertia[p] = 0.4 * m * r * r;
    }
    s.particles.w.col(p) = omega;
    e.particles.theta.col(p) = s.particles.theta.col(p) + dt * omega;
  }
  const Profile pr = cg.Evaluate(s);
  const WindowProfile wp = cg.EvaluateWindow(s, e);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT((pr.micro_rotation_rate.row(i) - omega(i)).abs().maxCoeff(), 1e-12);
    EXPECT_LT((pr.micro_rotation_rate_vol.row(i) - omega(i)).abs().maxCoeff(), 1e-12);
    EXPECT_LT((wp.delta_theta.row(i) - omega(i) * dt).abs().maxCoeff(), 1e-16);
    EXPECT_LT(pr.curvature_rate.row(Tij(i, 1)).abs().maxCoeff(), 1e-7);  // scale |omega|/w = 5e4
  }

  // Monodisperse, linear rotation rate: the lattice sums of Lucy reproduce it to (delta/c)^4.
  dem::Snapshot s2 = StaggeredLattice(n, delta, 4e-3, 4e-3);
  dem::Snapshot e2 = s2;
  for (int p = 0; p < n; ++p) {
    const double wz = a + b * (s2.particles.x(1, p) - y_mid);
    s2.particles.w(2, p) = wz;
    e2.particles.theta(2, p) = s2.particles.theta(2, p) + dt * wz;
  }
  const Profile p2 = cg.Evaluate(s2);
  const WindowProfile w2 = cg.EvaluateWindow(s2, e2);
  const Eigen::ArrayXd exact = a + b * (p2.grid.y - y_mid);
  EXPECT_LT((p2.micro_rotation_rate.row(2).transpose() - exact).abs().maxCoeff(), 1e-6 * b * w);
  EXPECT_LT((p2.curvature_rate.row(Tij(2, 1)) - b).abs().maxCoeff(), 1e-6 * b);
  EXPECT_LT((w2.delta_theta.row(2).transpose() - dt * exact).abs().maxCoeff(), 1e-6 * b * w * dt);
  EXPECT_LT((w2.d_delta_theta.row(2) - b * dt).abs().maxCoeff(), 1e-6 * b * dt);
}

// Simple cubic packing of equal grains, every contact carrying N = P d^2 normally (hydrostatic load):
// sigma = -P I. The vertical segments tile the layer, so sigma_yy = -P to round-off in the bulk;
// sigma_xx, sigma_zz come from horizontal contacts at the layer heights and carry the layering
// factor of docs/theory/homogenization.md#coarse-graining; their layer average is -P exactly.
template <class K>
void CheckHydrostatic(double w_over_d, double tol_xx) {
  const double d = 1e-3, pressure = 1e7, nf = pressure * d * d;
  const int nx = 4, ny = 10, nz = 3;
  dem::Snapshot s = EmptySnapshot(nx * d, nz * d, 0.0, ny * d);
  auto id = [&](int i, int j, int k) { return (j * nz + k) * nx + i; };
  for (int j = 0; j < ny; ++j) {
    for (int k = 0; k < nz; ++k) {
      for (int i = 0; i < nx; ++i) AddGrain(s, {(i + 0.5) * d, (j + 0.5) * d, (k + 0.5) * d}, 0.5 * d);
    }
  }
  const Eigen::Vector3d ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  for (int j = 0; j < ny; ++j) {
    for (int k = 0; k < nz; ++k) {
      for (int i = 0; i < nx; ++i) {
        const int p = id(i, j, k);
        AddPairContact(s, p, id((i + 1) % nx, j, k), -nf * ex);
        AddPairContact(s, p, id(i, j, (k + 1) % nz), -nf * ez);
        if (j + 1 < ny) AddPairContact(s, p, id(i, j + 1, k), -nf * ey);
        const Eigen::Vector3d x = s.particles.x.col(p);
        if (j == 0) AddPlateContact(s, p, dem::PartnerKind::kBottomPlate, x - 0.5 * d * ey, nf * ey);
        if (j == ny - 1) AddPlateContact(s, p, dem::PartnerKind::kTopPlate, x + 0.5 * d * ey, -nf * ey);
      }
    }
  }
  K k(w_over_d * d);
  CoarseGrain<YCoordinates, K> cg(k, DefaultGrid(s, k));
  const Profile pr = cg.Evaluate(s);
  const BalanceReport r = CheckBalances(s, pr);
  EXPECT_NEAR(r.normal.contact_mean, -pressure, 1e-12 * pressure);
  EXPECT_NEAR(r.normal.plate_traction, -pressure, 1e-12 * pressure);
  EXPECT_NEAR(r.shear.plate_traction, 0.0, 1e-12 * pressure);
  for (Eigen::Index g = 0; g < pr.size(); ++g) {
    const double y = pr.grid.y(g);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (i != j) {
          EXPECT_LT(std::abs(pr.sigma(Tij(i, j), g)), 1e-12 * pressure);
        }
      }
    }
    if (y < k.cutoff() || y > ny * d - k.cutoff()) continue;  // the kernel reaches past a plate
    EXPECT_NEAR(pr.sigma(Tij(1, 1), g), -pressure, 1e-12 * pressure) << K::kName << " y=" << y;
    // Hand sum over the layers: sigma_xx(y) = -(N d / (d^2 d)) d sum_j phi(y - y_j) = -P d sum_j phi.
    double layers = 0.0;
    for (int j = 0; j < ny; ++j) layers += k.phi(y - (j + 0.5) * d);
    EXPECT_NEAR(pr.sigma(Tij(0, 0), g), -pressure * d * layers, 1e-12 * pressure);
    EXPECT_NEAR(pr.sigma(Tij(0, 0), g), -pressure, tol_xx * pressure) << K::kName << " y=" << y;
    EXPECT_NEAR(pr.sigma(Tij(2, 2), g), -pressure, tol_xx * pressure) << K::kName << " y=" << y;
  }
  EXPECT_LT(MaxAbs(pr.mu), 1e-12 * pressure * d);
  // Layer averages over [0, ny d]: exact for all three diagonal components (each kernel integrates to one
  // on the grid to quadrature accuracy; sigma_yy is also exact pointwise).
  const Eigen::ArrayXd sxx = pr.sigma.row(Tij(0, 0)).transpose();
  EXPECT_NEAR(Integrate(pr.grid.y, sxx) / (ny * d), -pressure, 1e-3 * pressure) << K::kName;
}

TEST(CgFields, HydrostaticPackingGivesMinusPIdentity) {
  // Layering factor at layer spacing d: 2 exp(-2 pi^2 w^2 / d^2) = 1.4 % at w = d/2 (docs/theory/homogenization.md#coarse-graining),
  // 5e-9 at w = d; the truncated Gaussian adds O(phi(c) d) = 0.4 % from its jump at 3w.
  // At w = d/2 the cutoff 3w = 1.5 d falls exactly on layers, which the truncated Gaussian drops:
  // the sum is then 2 d phi(d/2) = 0.9704 between layers (hand value below).
  CheckHydrostatic<GaussianKernel>(0.5, 0.03);
  CheckHydrostatic<GaussianKernel>(1.1, 6e-3);
  CheckHydrostatic<LucyKernel>(1.0, 2e-3);
  CheckHydrostatic<LucyKernel>(0.5, 0.02);
}

// Widths (docs/theory/homogenization.md#coarse-graining): a layered packing (layer spacing d) shows its layering with relative amplitude
// 2 exp(-2 pi^2 w^2/d^2): 58 % at w = d/4, 1.4 % at w = d/2, nil at w = d. Profiles are smooth for
// w >= d/2 and resolve the grain scale below.
TEST(CgFields, LayeringAmplitudeFollowsTheKernelTransfer) {
  const double d = 1e-3;
  const int nx = 3, ny = 20;
  dem::Snapshot s = EmptySnapshot(nx * d, d, 0.0, ny * d);
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) AddGrain(s, {(i + 0.5) * d, (j + 0.5) * d, 0.5 * d}, 0.5 * d);
  }
  for (double w_over_d : {0.25, 0.5, 1.0}) {
    GaussianKernel k(w_over_d * d);
    CoarseGrain<YCoordinates, GaussianKernel> cg(k, MakeProfileGrid(6 * d, 14 * d, k.width(), 0.0, d / 40));
    const Profile pr = cg.Evaluate(s);
    const double mean = s.particles.mass[0] * nx / (s.area() * d);
    const double amp = (pr.rho.maxCoeff() - pr.rho.minCoeff()) / (2 * mean);
    const double expect = 2.0 * std::exp(-2.0 * M_PI * M_PI * w_over_d * w_over_d);
    // Truncation at 3w: a layer crossing the cutoff moves the lattice sum by d phi(c) (0.9 % at
    // w = d/2, where 3w = 1.5 d is commensurate with the layers; 0.44 % at w = d).
    const double jump = d * k.phi(k.cutoff() * (1 - 1e-12));
    EXPECT_NEAR(amp, expect, 0.05 * expect + jump) << "w/d = " << w_over_d;
    if (w_over_d >= 0.5) {
      EXPECT_LT(amp, 0.025);  // smooth: layering below 2.5 % of the mean
    }
    if (w_over_d < 0.5) {
      EXPECT_GT(amp, 0.4);
    }
  }
}

// Convergence in w: an erf velocity band of standard deviation s is seen with s_w^2 = s^2 + var_w
// (docs/theory/homogenization.md#coarse-graining), so the profile converges to the imposed one as w shrinks, with error O(w^2).
TEST(CgFields, ShearBandProfileConvergesAsWidthShrinks) {
  const double d = 1e-3, sb = 2.5 * d, dv = 0.1, delta = d / 200;
  const int n = 6000;
  dem::Snapshot s = StaggeredLattice(n, delta, 4e-3, 4e-3);
  const double yc = 0.5 * n * delta;
  for (int p = 0; p < n; ++p) {
    s.particles.v(0, p) = 0.5 * dv * (1.0 - std::erf((s.particles.x(1, p) - yc) / (std::sqrt(2.0) * sb)));
  }
  double previous = 1e9;
  for (double w_over_d : {2.0, 1.0, 0.5, 0.25}) {
    LucyKernel k(w_over_d * d);
    CoarseGrain<YCoordinates, LucyKernel> cg(k, MakeProfileGrid(yc - 6 * d, yc + 6 * d, k.width(), 0.0, d / 10));
    const Profile pr = cg.Evaluate(s);
    const double sw = std::sqrt(sb * sb + k.width() * k.width());
    double err_true = 0.0, err_widened = 0.0;
    for (Eigen::Index g = 0; g < pr.size(); ++g) {
      const double y = pr.grid.y(g);
      const double v_true = 0.5 * dv * (1.0 - std::erf((y - yc) / (std::sqrt(2.0) * sb)));
      const double v_wide = 0.5 * dv * (1.0 - std::erf((y - yc) / (std::sqrt(2.0) * sw)));
      err_true = std::max(err_true, std::abs(pr.velocity(0, g) - v_true));
      err_widened = std::max(err_widened, std::abs(pr.velocity(0, g) - v_wide));
    }
    // The smoothed band is the widened erf (Lucy is not Gaussian: a small kurtosis term remains).
    EXPECT_LT(err_widened, 0.1 * err_true) << "w/d = " << w_over_d;
    // Error against the imposed profile falls with w, roughly as w^2.
    EXPECT_LT(err_true, previous) << "w/d = " << w_over_d;
    if (previous < 1e8) {
      EXPECT_GT(previous / err_true, 3.0);
    }
    previous = err_true;
  }
  EXPECT_LT(previous, 0.01 * dv);
}

}  // namespace
}  // namespace gouge::homogenize
