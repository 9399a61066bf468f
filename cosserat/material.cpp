#include "cosserat/material.h"

#include <algorithm>
#include <cmath>

namespace gouge::cosserat {

namespace {

constexpr double kThird = 1.0 / 3.0;
constexpr int kMaxScalarIterations = 200;

Tensor Sym(const Tensor& t) { return 0.5 * (t + t.transpose()); }
Tensor Skew(const Tensor& t) { return 0.5 * (t - t.transpose()); }
Tensor Dev(const Tensor& t) { return t - kThird * t.trace() * Tensor::Identity(); }
double Dot(const Tensor& a, const Tensor& b) { return (a.array() * b.array()).sum(); }

// Group moduli E_k of 3.5: s^S (2G), s^A (2Gc), dev mu^S (M0 L2), sph mu (M0 (3 L1 + L2)), mu^A (M0 L3).
void GroupModuli(const Material& m, double e[5]) {
  e[0] = 2.0 * m.G;
  e[1] = 2.0 * m.Gc;
  e[2] = m.M0 * m.L2;
  e[3] = m.M0 * (3.0 * m.L1 + m.L2);
  e[4] = m.M0 * m.L3;
}

// Invariant weights a_k of 3.5; the couple groups carry 1/R^2 and vanish in the classical limit.
void GroupWeights(const Material& m, double a[5]) {
  a[0] = m.h1 + m.h2;
  a[1] = m.h1 - m.h2;
  if (m.Classical()) {
    a[2] = a[3] = a[4] = 0.0;
  } else {
    const double inv_r2 = 1.0 / (m.R * m.R);
    a[2] = (m.h3 + m.h4) * inv_r2;
    a[3] = (m.h3 + m.h4) * inv_r2;
    a[4] = (m.h3 - m.h4) * inv_r2;
  }
}

void SplitGroups(const Tensor& sigma, const Tensor& mu, Tensor x[5]) {
  x[0] = Dev(Sym(sigma));
  x[1] = Skew(sigma);
  x[2] = Dev(Sym(mu));
  x[3] = kThird * mu.trace() * Tensor::Identity();
  x[4] = Skew(mu);
}

// The scalar problem r(x) of 3.5 evaluated at x, with its derivative.
struct ScalarEval {
  double tau, dtau, dlambda, ddlambda, p, r, dr, mu_f, dmu_f, beta, dbeta, inertial, dmu_ddl, dmu_dp;
};

}  // namespace

Eigen::Vector4d Material::GWeights() const {
  // Duality (docs/theory/cosserat.md#plasticity): (g1 + g2)(h1 + h2) = 1 and (g1 - g2)(h1 - h2) = 1, same for 3, 4.
  const double s12 = 1.0 / (h1 + h2), d12 = 1.0 / (h1 - h2);
  const double s34 = 1.0 / (h3 + h4), d34 = 1.0 / (h3 - h4);
  return {0.5 * (s12 + d12), 0.5 * (s12 - d12), 0.5 * (s34 + d34), 0.5 * (s34 - d34)};
}

void Friction(const Material& m, double gp_eq, double imperfection, double* mu_f, double* dmu_f) {
  switch (m.friction_law) {
    case FrictionLaw::kExponential: {
      // mu_f = mu_ss + (mu_peak - mu_ss) exp(-gp / gamma_s) (docs/theory/cosserat.md#plasticity); the imperfection lowers mu_peak.
      const double peak = m.mu_peak * (1.0 - imperfection);
      const double e = std::exp(-gp_eq / m.gamma_s);
      *mu_f = m.mu_ss + (peak - m.mu_ss) * e;
      *dmu_f = -(peak - m.mu_ss) * e / m.gamma_s;
      return;
    }
    case FrictionLaw::kLinear: {
      const double v = m.mu0 * (1.0 - imperfection) + m.h_mu * gp_eq;
      if (v > m.mu_floor) {
        *mu_f = v;
        *dmu_f = m.h_mu;
      } else {
        *mu_f = m.mu_floor;
        *dmu_f = 0.0;
      }
      return;
    }
  }
  *mu_f = m.mu_ss;
  *dmu_f = 0.0;
}

double RateFriction(const Material& m, double gp_eq, double dlambda, double p, double dt, double imperfection,
                    double* dmu_dgp, double* dmu_ddl, double* dmu_dp, double* inertial) {
  double mu_f = 0;
  Friction(m, gp_eq, imperfection, &mu_f, dmu_dgp);
  *dmu_ddl = *dmu_dp = *inertial = 0;
  if (!m.rate_law) return mu_f;
  if (!(dt > 0)) return mu_f - m.mu_ss + m.mu_of_i.Value(0.0, nullptr);  // no duration: the quasi-static surface
  // I = (dlambda / dt) d50 sqrt(rho_s / p): linear in dlambda, so dI/d dlambda = I / dlambda stays
  // finite at the onset of flow; a non-positive p (tension) is held at a small positive value.
  const double pp = std::max(p, 1e-12 * std::max(m.K, 1.0));
  const double k = m.d50 * std::sqrt(m.rho_s / pp) / dt;
  const double i = std::max(dlambda, 0.0) * k;
  double dmu_di = 0;
  const double mu_i = m.mu_of_i.Value(i, &dmu_di);
  *inertial = i;
  *dmu_ddl = dmu_di * k;
  *dmu_dp = p >= pp ? -0.5 * dmu_di * i / pp : 0.0;
  return mu_f - m.mu_ss + mu_i;
}

void Dilatancy(const Material& m, double gp_eq, double* beta, double* dbeta) {
  switch (m.dilatancy_law) {
    case DilatancyLaw::kExponential: {
      const double e = std::exp(-gp_eq / m.gamma_beta);
      *beta = m.beta_peak * e;
      *dbeta = -m.beta_peak * e / m.gamma_beta;
      return;
    }
    case DilatancyLaw::kConstant:
      *beta = m.beta_peak;
      *dbeta = 0.0;
      return;
  }
  *beta = 0.0;
  *dbeta = 0.0;
}

Tensor ElasticStress(const Material& m, const Tensor& gamma) {
  return m.K * gamma.trace() * Tensor::Identity() + 2.0 * m.G * Dev(Sym(gamma)) +
         2.0 * m.Gc * Skew(gamma);
}

Tensor ElasticCouple(const Material& m, const Tensor& kappa) {
  return m.M0 * (m.L1 * kappa.trace() * Tensor::Identity() + m.L2 * Sym(kappa) + m.L3 * Skew(kappa));
}

double ShearInvariant(const Material& m, const Tensor& sigma, const Tensor& mu) {
  // Written with h directly (docs/theory/cosserat.md#plasticity), not with the group split, so that it checks the split.
  const Tensor s = Dev(sigma);
  double t2 = m.h1 * Dot(s, s) + m.h2 * Dot(s, s.transpose());
  if (!m.Classical()) t2 += (m.h3 * Dot(mu, mu) + m.h4 * Dot(mu, mu.transpose())) / (m.R * m.R);
  return std::sqrt(std::max(t2, 0.0));
}

double YieldFunction(const Material& m, const Tensor& sigma, const Tensor& mu, double gp_eq,
                     double imperfection) {
  double mu_f, dmu_f;
  Friction(m, gp_eq, imperfection, &mu_f, &dmu_f);
  const double p = -kThird * sigma.trace();
  return ShearInvariant(m, sigma, mu) - mu_f * p - m.cohesion;
}

double ElasticEnergy(const Material& m, const Tensor& sigma, const Tensor& mu) {
  Tensor x[5];
  SplitGroups(sigma, mu, x);
  double e[5];
  GroupModuli(m, e);
  const Tensor sph = kThird * sigma.trace() * Tensor::Identity();
  double w = m.K > 0 ? Dot(sph, sph) / (2.0 * 3.0 * m.K) : 0.0;
  for (int k = 0; k < 5; ++k) {
    if (e[k] > 0) w += Dot(x[k], x[k]) / (2.0 * e[k]);
  }
  return w;
}

namespace {

// Rolling return of the two-mechanism form (docs/theory/cosserat.md#sliding-and-rolling-mechanisms), after the
// sliding one has fixed p: the couple groups X_k (k = 2..4) scale as X_k^tr / (1 + b_k x_r) until
// tau_m(x_r) = mu_rho p. tau_m is convex and decreasing in x_r, so Newton from 0 rises monotonically to the root.
void RollingReturn(const Material& m, const PointState& n, ReturnResult* r) {
  if (m.Classical()) return;
  double nrm2[5] = {0, 0, 0, 0, 0}, t2 = 0;
  for (int k = 2; k < 5; ++k) {
    nrm2[k] = Dot(r->groups[k], r->groups[k]);
    t2 += r->a_r[k] * nrm2[k];
  }
  r->tau_m = std::sqrt(std::max(t2, 0.0));
  const double limit = m.mu_rho * r->p;
  if (!(r->tau_m > limit) || !(limit > 0)) return;
  // groups without stiffness (b = 0, e.g. the spherical couple of the default bending tensor) do not
  // shrink: if they alone exceed the limit there is no root, flagged like the apex
  double floor2 = 0;
  for (int k = 2; k < 5; ++k) {
    if (!(r->b_r[k] > 0)) floor2 += r->a_r[k] * nrm2[k];
  }
  if (std::sqrt(floor2) >= limit) {
    r->apex = true;
    return;
  }
  r->rolling = true;
  double x = 0, tau = r->tau_m;
  for (int it = 0; it < kMaxScalarIterations; ++it) {
    double s2 = 0, ds = 0;  // tau_m^2 and sum a b |X|^2 / (1 + b x)^3
    for (int k = 2; k < 5; ++k) {
      const double q = 1.0 + r->b_r[k] * x;
      s2 += r->a_r[k] * nrm2[k] / (q * q);
      ds += r->a_r[k] * r->b_r[k] * nrm2[k] / (q * q * q);
    }
    tau = std::sqrt(s2);
    const double g = tau - limit;
    if (std::abs(g) <= 1e-14 * limit || ds <= 0) break;
    x -= g / (-ds / tau);
  }
  r->x_r = x;
  r->tau_m = tau;
  r->dlambda_r = x * tau;
  for (int k = 2; k < 5; ++k) r->groups[k] /= (1.0 + r->b_r[k] * x);
  const Tensor mu_new = r->groups[2] + r->groups[3] + r->groups[4];
  r->state.mu = mu_new;
  r->state.kappa_p = n.kappa_p + r->dlambda_r * (m.h3 * mu_new + m.h4 * mu_new.transpose()) / (m.R * m.R * tau);
  r->state.gp_roll = n.gp_roll + r->dlambda_r;
}

}  // namespace

ReturnResult ReturnMap(const Material& m, const PointState& n, const Tensor& dgamma,
                       const Tensor& dkappa, double imperfection, double dt) {
  ReturnResult res;
  GroupWeights(m, res.a);
  double e[5];
  GroupModuli(m, e);
  if (m.two_mechanism) {
    // the sliding surface sees the stress groups only; the couple groups go to the rolling surface
    for (int k = 2; k < 5; ++k) {
      res.a_r[k] = res.a[k];
      res.b_r[k] = res.a[k] * e[k];
      res.a[k] = 0.0;
    }
  }
  for (int k = 0; k < 5; ++k) res.b[k] = res.a[k] * e[k];

  // Elastic predictor.
  const Tensor sigma_tr = n.sigma + ElasticStress(m, dgamma);
  const Tensor mu_tr = m.Classical() ? Tensor(Tensor::Zero()) : Tensor(n.mu + ElasticCouple(m, dkappa));
  Tensor xtr[5];
  SplitGroups(sigma_tr, mu_tr, xtr);
  double nrm2[5];
  for (int k = 0; k < 5; ++k) nrm2[k] = Dot(xtr[k], xtr[k]);
  const double p_tr = -kThird * sigma_tr.trace();

  double tau_tr2 = 0;
  for (int k = 0; k < 5; ++k) tau_tr2 += res.a[k] * nrm2[k];
  const double tau_tr = std::sqrt(std::max(tau_tr2, 0.0));
  // the yield surface at zero plastic rate (with the rate law: mu(I -> 0))
  res.mu_f = RateFriction(m, n.gp_eq, 0.0, p_tr, dt, imperfection, &res.dmu_f, &res.dmu_ddl, &res.dmu_dp, &res.inertial);
  Dilatancy(m, n.gp_eq, &res.beta, &res.dbeta);
  const double f_tr = tau_tr - res.mu_f * p_tr - m.cohesion;

  res.state = n;
  res.state.sigma = sigma_tr;
  res.state.mu = mu_tr;
  for (int k = 0; k < 5; ++k) res.groups[k] = xtr[k];
  res.tau = tau_tr;
  res.p = p_tr;
  res.yield = f_tr;
  // With the rate law a step without duration is no plastic step: the forces of a committed solution
  // are evaluated so (a return at zero rate would relax the stress to mu(0)).
  if (f_tr <= 0.0 || (m.rate_law && !(dt > 0))) {
    if (m.two_mechanism && !(m.rate_law && !(dt > 0))) RollingReturn(m, n, &res);
    return res;
  }
  res.plastic = true;

  auto eval = [&](double x) {
    ScalarEval s{};
    double t2 = 0, dt2 = 0, dd = 0;  // tau^2, -tau tau', sum a |X|^2 / (1 + b x)^3
    for (int k = 0; k < 5; ++k) {
      const double q = 1.0 + res.b[k] * x;
      t2 += res.a[k] * nrm2[k] / (q * q);
      dt2 += res.a[k] * res.b[k] * nrm2[k] / (q * q * q);
      dd += res.a[k] * nrm2[k] / (q * q * q);
    }
    s.tau = std::sqrt(std::max(t2, 0.0));
    s.dtau = s.tau > 0 ? -dt2 / s.tau : 0.0;
    s.dlambda = x * s.tau;
    s.ddlambda = s.tau > 0 ? dd / s.tau : 0.0;  // = tau + x tau' (positive)
    const double gp = n.gp_eq + s.dlambda;
    Dilatancy(m, gp, &s.beta, &s.dbeta);
    s.p = p_tr + m.K * s.beta * s.dlambda;
    s.mu_f = RateFriction(m, gp, s.dlambda, s.p, dt, imperfection, &s.dmu_f, &s.dmu_ddl, &s.dmu_dp, &s.inertial);
    const double dp = m.K * (s.beta + s.dbeta * s.dlambda) * s.ddlambda;
    s.r = s.tau - s.mu_f * s.p - m.cohesion;
    s.dr = s.dtau - (s.dmu_f + s.dmu_ddl) * s.p * s.ddlambda - (s.mu_f + s.dmu_dp * s.p) * dp;
    return s;
  };

  // Bracket the root: r(0) = F_tr > 0; grow the upper end until r < 0 or the apex is evident.
  double b_max = 0;
  for (int k = 0; k < 5; ++k) b_max = std::max(b_max, res.b[k]);
  if (b_max <= 0) b_max = 1.0 / std::max(m.G, 1.0);
  double lo = 0.0, hi = 1.0 / b_max;
  ScalarEval s_hi = eval(hi);
  int grow = 0;
  while (s_hi.r > 0 && grow < 80) {
    lo = hi;
    hi *= 4.0;
    s_hi = eval(hi);
    ++grow;
  }
  const double scale = tau_tr + std::abs(res.mu_f * p_tr) + std::abs(m.cohesion);
  if (s_hi.r > 0) {
    // Apex (e.g. tension): no root with tau > 0. Volumetric return to s = 0, mu = 0 (docs/theory/cosserat.md#return-mapping-and-consistent-tangent).
    res.apex = true;
    const double p_apex = res.mu_f > 0 ? -m.cohesion / res.mu_f : 0.0;
    res.state.sigma = -p_apex * Tensor::Identity();
    res.state.mu.setZero();
    for (int k = 0; k < 5; ++k) res.groups[k].setZero();
    res.dlambda = s_hi.dlambda;
    res.x = hi;
    res.tau = 0;
    res.p = p_apex;
    res.yield = 0;
    res.state.gp_eq = n.gp_eq + res.dlambda;
    return res;
  }

  // Safeguarded Newton on x in [lo, hi].
  double x = lo;
  ScalarEval s = eval(x);
  int it = 0;
  for (; it < kMaxScalarIterations; ++it) {
    if (std::abs(s.r) <= 1e-14 * scale) break;
    if (s.r > 0) lo = x; else hi = x;
    double xn = (s.dr < 0) ? x - s.r / s.dr : 0.5 * (lo + hi);
    if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);
    if (hi - lo <= 1e-16 * hi) break;
    x = xn;
    s = eval(x);
  }
  res.iterations = it;
  res.x = x;
  res.tau = s.tau;
  res.dlambda = s.dlambda;
  res.p = s.p;
  res.mu_f = s.mu_f;
  res.dmu_f = s.dmu_f;
  res.beta = s.beta;
  res.dbeta = s.dbeta;
  res.inertial = s.inertial;
  res.dmu_ddl = s.dmu_ddl;
  res.dmu_dp = s.dmu_dp;
  res.yield = s.r;
  for (int k = 0; k < 5; ++k) res.groups[k] = xtr[k] / (1.0 + res.b[k] * x);
  const Tensor s_dev = res.groups[0] + res.groups[1];
  res.state.sigma = s_dev - res.p * Tensor::Identity();
  res.state.mu = res.groups[2] + res.groups[3] + res.groups[4];
  // Flow rule (docs/theory/cosserat.md#plasticity): dgamma^p = dlambda [(h1 s + h2 s^T)/tau + beta I/3], dkappa^p likewise.
  if (res.tau > 0) {
    res.state.gamma_p = n.gamma_p + res.dlambda * ((m.h1 * s_dev + m.h2 * s_dev.transpose()) / res.tau +
                                                   kThird * res.beta * Tensor::Identity());
    if (!m.Classical() && !m.two_mechanism) {
      const Tensor& mu_new = res.state.mu;
      res.state.kappa_p =
          n.kappa_p + res.dlambda * (m.h3 * mu_new + m.h4 * mu_new.transpose()) / (m.R * m.R * res.tau);
    }
  }
  res.state.gp_eq = n.gp_eq + res.dlambda;
  if (m.two_mechanism) RollingReturn(m, n, &res);
  return res;
}

namespace {

// d mu of the rolling return for trial couple increment dmu_tr and pressure increment dp:
// dX_k = (dX_k^tr - b_k X_k dx_r) / (1 + b_k x_r) with dx_r from d tau_m = mu_rho dp.
void RollingTangent(const ReturnResult& r, const Tensor& dmu_tr, double dp, double mu_rho, Tensor* dmu) {
  Tensor x_tr[5];
  SplitGroups(Tensor::Zero(), dmu_tr, x_tr);
  double a1 = 0, a2 = 0;
  for (int k = 2; k < 5; ++k) {
    const double q = 1.0 + r.b_r[k] * r.x_r;
    a1 += r.a_r[k] * Dot(r.groups[k], x_tr[k]) / q;
    a2 += r.a_r[k] * r.b_r[k] * Dot(r.groups[k], r.groups[k]) / q;
  }
  a1 /= r.tau_m;
  a2 /= r.tau_m;
  const double dx = a2 > 0 ? (a1 - mu_rho * dp) / a2 : 0.0;
  Tensor out = Tensor::Zero();
  for (int k = 2; k < 5; ++k) out += (x_tr[k] - r.b_r[k] * r.groups[k] * dx) / (1.0 + r.b_r[k] * r.x_r);
  *dmu = out;
}

}  // namespace

void TangentApply(const Material& m, const ReturnResult& r, const Tensor& dg, const Tensor& dk,
                  Tensor* dsigma, Tensor* dmu) {
  const Tensor dsig_tr = ElasticStress(m, dg);
  const Tensor dmu_tr = m.Classical() ? Tensor(Tensor::Zero()) : ElasticCouple(m, dk);
  if (!r.plastic) {
    *dsigma = dsig_tr;
    *dmu = dmu_tr;
    if (r.rolling) RollingTangent(r, dmu_tr, -kThird * dsig_tr.trace(), m.mu_rho, dmu);
    return;
  }
  if (r.apex) {
    // Failure flag; a small elastic tangent keeps the Newton matrix regular.
    *dsigma = 1e-6 * dsig_tr;
    *dmu = 1e-6 * dmu_tr;
    return;
  }
  Tensor dxtr[5];
  SplitGroups(dsig_tr, dmu_tr, dxtr);
  const double dp_tr = -kThird * dsig_tr.trace();
  const double x = r.x, tau = r.tau;
  double a1 = 0, a2 = 0;
  for (int k = 0; k < 5; ++k) {
    const double q = 1.0 + r.b[k] * x;
    a1 += r.a[k] * Dot(r.groups[k], dxtr[k]) / q;
    a2 += r.a[k] * r.b[k] * Dot(r.groups[k], r.groups[k]) / q;
  }
  a1 /= tau;
  a2 /= tau;
  // dr = 0 with dtau = A1 - A2 dx, dlambda' = tau dx + x dtau, dp = dp_tr + K (beta + beta' dl) dl';
  // mu_f depends on dlambda through gamma^p_eq (dmu_f) and the rate (dmu_ddl), and on p (dmu_dp).
  const double kb = m.K * (r.beta + r.dbeta * r.dlambda);
  const double c2 = r.mu_f + r.dmu_dp * r.p;
  const double q = (r.dmu_f + r.dmu_ddl) * r.p + c2 * kb;
  const double dx = ((1.0 - q * x) * a1 - c2 * dp_tr) / ((1.0 - q * x) * a2 + q * tau);
  const double dtau = a1 - a2 * dx;
  const double ddl = tau * dx + x * dtau;
  const double dp = dp_tr + kb * ddl;
  Tensor dx_k[5];
  for (int k = 0; k < 5; ++k) dx_k[k] = (dxtr[k] - r.b[k] * r.groups[k] * dx) / (1.0 + r.b[k] * x);
  *dsigma = dx_k[0] + dx_k[1] - dp * Tensor::Identity();
  *dmu = dx_k[2] + dx_k[3] + dx_k[4];
  if (r.rolling) RollingTangent(r, dmu_tr, dp, m.mu_rho, dmu);
}

Tangent18 FullTangent(const Material& m, const ReturnResult& r) {
  Tangent18 t;
  for (int c = 0; c < 18; ++c) {
    Tensor dg = Tensor::Zero(), dk = Tensor::Zero();
    if (c < 9) dg(c / 3, c % 3) = 1.0; else dk((c - 9) / 3, (c - 9) % 3) = 1.0;
    Tensor ds, dm;
    TangentApply(m, r, dg, dk, &ds, &dm);
    for (int i = 0; i < 9; ++i) {
      t(i, c) = ds(i / 3, i % 3);
      t(9 + i, c) = dm(i / 3, i % 3);
    }
  }
  return t;
}

Eigen::Matrix4d LayerTangent(const Material& m, const ReturnResult& r) {
  // Components (x=0, y=1, z=2): sigma_xy, sigma_yx, sigma_yy, mu_zy against gamma_xy, gamma_yx,
  // gamma_yy, kappa_zy (docs/theory/cosserat.md#unknowns-and-kinematics).
  Eigen::Matrix4d t;
  for (int c = 0; c < 4; ++c) {
    Tensor dg = Tensor::Zero(), dk = Tensor::Zero();
    if (c == 0) dg(0, 1) = 1.0;
    if (c == 1) dg(1, 0) = 1.0;
    if (c == 2) dg(1, 1) = 1.0;
    if (c == 3) dk(2, 1) = 1.0;
    Tensor ds, dm;
    TangentApply(m, r, dg, dk, &ds, &dm);
    t(0, c) = ds(0, 1);
    t(1, c) = ds(1, 0);
    t(2, c) = ds(1, 1);
    t(3, c) = dm(2, 1);
  }
  return t;
}

}  // namespace gouge::cosserat
