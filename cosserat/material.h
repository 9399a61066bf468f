// Cosserat elasto-plastic material point: elasticity (docs/theory/cosserat.md#elasticity), Drucker-Prager plasticity with
// Muehlhaus-Vardoulakis invariants (docs/theory/cosserat.md#plasticity), the scaled return map and its consistent tangent (docs/theory/cosserat.md#return-mapping-and-consistent-tangent).
// Pure functions on plain data, no PETSc, so that every piece is unit-testable in isolation.
#pragma once

#include <Eigen/Dense>

#include "common/mu_of_i.h"

namespace gouge::cosserat {

using Tensor = Eigen::Matrix3d;
/// 18x18 tangent d(sigma, mu)/d(gamma, kappa), components ordered sigma(row-major 9), mu(row-major 9).
using Tangent18 = Eigen::Matrix<double, 18, 18>;

/// Friction law mu_f(gamma^p_eq) of the yield surface (docs/theory/cosserat.md#plasticity).
enum class FrictionLaw { kExponential, kLinear };
/// Dilatancy law beta(gamma^p_eq) of the plastic potential (docs/theory/cosserat.md#plasticity).
enum class DilatancyLaw { kExponential, kConstant };

/// Material constants of one run; all SI.
struct Material {
  double K = 0;       ///< bulk modulus, Pa
  double G = 0;       ///< shear modulus, Pa
  double Gc = 0;      ///< Cosserat couple modulus, Pa (sigma^A = 2 Gc gamma^eA)
  double M0 = 0;      ///< bending prefactor, N (= Pa m^2); default G R^2
  double L1 = -4.0 / 3.0, L2 = 4.0, L3 = 4.0;  ///< bending tensor coefficients, -
  double R = 0;       ///< internal length, m; 0 = classical continuum (no couple stress)
  double h1 = 2.0 / 3.0, h2 = -1.0 / 6.0, h3 = 2.0 / 3.0, h4 = -1.0 / 6.0;  ///< invariant weights, -
  FrictionLaw friction_law = FrictionLaw::kExponential;  ///< which mu_f law
  double mu_peak = 0.6;   ///< exponential law: initial friction, -
  double mu_ss = 0.6;     ///< exponential law: residual friction, -
  double gamma_s = 1.0;   ///< exponential law: softening strain scale, -
  double mu0 = 0.6;       ///< linear law: initial friction, -
  double h_mu = 0;        ///< linear law: slope d mu_f / d gamma^p, -
  double mu_floor = 0;    ///< linear law: lower bound of mu_f, -
  DilatancyLaw dilatancy_law = DilatancyLaw::kExponential;  ///< which beta law
  double beta_peak = 0;   ///< dilatancy at gamma^p = 0, -
  double gamma_beta = 1;  ///< exponential dilatancy decay strain, -
  double cohesion = 0;    ///< cohesion c, Pa (constant)
  /// Viscoplastic friction (docs/theory/cosserat.md#rate-dependence): when on, the steady friction
  /// mu_ss of the friction law is replaced by mu(I) of the plastic rate, I = (dlambda/dt) d50 sqrt(rho_s/p).
  bool rate_law = false;
  MuOfI mu_of_i;          ///< the law
  double d50 = 0;         ///< grain diameter of I, m
  double rho_s = 0;       ///< grain density of I, kg/m^3
  /// Two mechanisms (docs/theory/cosserat.md#sliding-and-rolling-mechanisms): sliding F_s = tau_s - mu_f p - c
  /// on the stress part of tau, with the dilatancy; rolling F_r = tau_m - mu_rho p on its couple part,
  /// without dilatancy. Off: the single surface on the whole tau.
  bool two_mechanism = false;
  double mu_rho = 0;      ///< rolling friction, -

  /// True for R = 0: no couple stress, no curvature term, omega dropped.
  bool Classical() const { return R == 0.0; }
  /// 1D bending modulus M = mu_zy / kappa_zy = M0 (L2 + L3) / 2, N.
  double BendingModulus() const { return M0 * (L2 + L3) / 2.0; }
  /// Plastic-strain weights g1..g4 derived from h by duality (docs/theory/cosserat.md#plasticity).
  Eigen::Vector4d GWeights() const;
};

/// Committed (or trial) state of one integration point. Tensors are full 3x3 (docs/theory/cosserat.md#unknowns-and-kinematics).
struct PointState {
  Tensor sigma = Tensor::Zero();    ///< stress, Pa, force-first, tension positive
  Tensor mu = Tensor::Zero();       ///< couple stress, N/m
  Tensor gamma_p = Tensor::Zero();  ///< plastic Cosserat strain, -
  Tensor kappa_p = Tensor::Zero();  ///< plastic curvature, 1/m
  double gp_eq = 0;                 ///< equivalent plastic strain gamma^p_eq, - (two mechanisms: the sliding one)
  double gp_roll = 0;               ///< two mechanisms: accumulated rolling multiplier, -
};

/// Outcome of one return map; carries what the consistent tangent needs.
struct ReturnResult {
  PointState state;        ///< updated state
  bool plastic = false;    ///< the trial state violated the yield condition
  bool apex = false;       ///< no root with tau > 0: returned to the apex (failure flag in shear)
  int iterations = 0;      ///< scalar Newton/bisection iterations
  double dlambda = 0;      ///< plastic multiplier increment, -
  double x = 0;            ///< dlambda / tau, 1/Pa
  double tau = 0;          ///< generalised shear invariant at the end of the step, Pa
  double p = 0;            ///< pressure -tr(sigma)/3 at the end of the step, Pa
  double yield = 0;        ///< F at the end of the step, Pa (0 to round-off if plastic)
  Tensor groups[5];        ///< final group parts s^S, s^A, dev mu^S, sph mu, mu^A
  double a[5] = {0, 0, 0, 0, 0};  ///< invariant weights a_k (1/m^2 for couple groups)
  double b[5] = {0, 0, 0, 0, 0};  ///< b_k = a_k E_k
  double mu_f = 0, dmu_f = 0;     ///< friction and its slope at the end of the step
  double beta = 0, dbeta = 0;     ///< dilatancy and its slope at the end of the step
  double inertial = 0;            ///< inertial number of the step's plastic rate (rate law), -
  double dmu_ddl = 0, dmu_dp = 0; ///< rate-law parts of d mu_f / d dlambda (beyond dmu_f) and d mu_f / dp
  // Two mechanisms: the rolling return (groups 2..4 with the full weights).
  bool rolling = false;           ///< the rolling surface was active
  double x_r = 0, tau_m = 0, dlambda_r = 0;  ///< its multiplier over tau_m, tau_m at the end, its multiplier
  double a_r[5] = {0, 0, 0, 0, 0}, b_r[5] = {0, 0, 0, 0, 0};  ///< rolling weights and a_k E_k
};

/// Friction mu_f(gamma^p_eq) and its derivative; `imperfection` reduces the initial friction by that
/// relative amount (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection).
void Friction(const Material& m, double gp_eq, double imperfection, double* mu_f, double* dmu_f);
/// Dilatancy beta(gamma^p_eq) and its derivative.
void Dilatancy(const Material& m, double gp_eq, double* beta, double* dbeta);

/// sigma = C : gamma (docs/theory/cosserat.md#elasticity), Pa.
Tensor ElasticStress(const Material& m, const Tensor& gamma);
/// mu = B : kappa (docs/theory/cosserat.md#elasticity), N/m.
Tensor ElasticCouple(const Material& m, const Tensor& kappa);
/// Generalised shear invariant tau(sigma, mu) of 3.4, Pa.
double ShearInvariant(const Material& m, const Tensor& sigma, const Tensor& mu);
/// Yield function F = tau - mu_f p - c, Pa.
double YieldFunction(const Material& m, const Tensor& sigma, const Tensor& mu, double gp_eq,
                     double imperfection);
/// Elastic energy density sum_k |X_k|^2 / (2 E_k) of a stress state, J/m^3.
double ElasticEnergy(const Material& m, const Tensor& sigma, const Tensor& mu);

/// Friction at the end of a step of length dt (s) with plastic increment dlambda at pressure p: the
/// strain law Friction(), its steady value replaced by mu(I) when m.rate_law (then dt > 0). Returns
/// mu_f; *dmu_dgp its slope in gamma^p_eq, *dmu_ddl the rate part of d/d dlambda, *dmu_dp d/dp, *inertial I.
double RateFriction(const Material& m, double gp_eq, double dlambda, double p, double dt, double imperfection,
                    double* dmu_dgp, double* dmu_ddl, double* dmu_dp, double* inertial);

/// Backward-Euler return map (docs/theory/cosserat.md#return-mapping-and-consistent-tangent) from committed state `n` for strain increments (dgamma, dkappa)
/// over a step of dt seconds (used only by the rate law; with it, dt <= 0 returns the elastic trial: no time, no flow).
ReturnResult ReturnMap(const Material& m, const PointState& n, const Tensor& dgamma,
                       const Tensor& dkappa, double imperfection, double dt = 0.0);
/// Directional derivative of the map: (dsigma, dmu) for increments (dg, dk) of the strain increments.
void TangentApply(const Material& m, const ReturnResult& r, const Tensor& dg, const Tensor& dk,
                  Tensor* dsigma, Tensor* dmu);
/// The full 18x18 consistent tangent.
Tangent18 FullTangent(const Material& m, const ReturnResult& r);
/// The 4x4 block d(s_xy, s_yx, s_yy, mu_zy)/d(g_xy, g_yx, g_yy, k_zy) assembled in the 1D layer.
Eigen::Matrix4d LayerTangent(const Material& m, const ReturnResult& r);

}  // namespace gouge::cosserat
