#include "dem/time_step.h"

#include <algorithm>
#include <Eigen/Dense>

#include <cmath>
#include <limits>

#include "common/constants.h"
#include "dem/contact/effective.h"
#include "dem/contact/rolling.h"
#include "dem/spin_inertia.h"

namespace gouge::dem {

double RayleighTimeStep(double r_min, const Material& m) {
  const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * r_min * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

StepBounds ComputeStepBounds(const Scene& s) {
  StepBounds b;
  b.rayleigh = RayleighTimeStep(s.r_min(), s.material);
  double p_max = 0.0, v_max = 0.0;
  for (const auto& st : s.stages) {
    p_max = std::max(p_max, st.normal_stress);
    v_max = std::max(v_max, st.velocity);
  }
  const double nu = s.material.poisson_ratio;
  b.kappa = p_max > 0.0 ? std::pow(s.material.youngs_modulus / (p_max * (1.0 - nu * nu)), 2.0 / 3.0) : 0.0;

  // Mean contact force from the Love-Weber stress of a packing, p = Z phi f / (pi d^2), with Z = 5
  // contacts per grain and the packed solid fraction for the small grains (they carry the least mass,
  // so their pair has the fastest oscillation).
  const double r = s.r_min(), d = 2.0 * r;
  const double z = 5.0, phi = kPackedSolidFraction;
  b.expected_force = M_PI * d * d * p_max / (z * phi);
  const double y_star = EffectiveYoungs(s.material.youngs_modulus, nu);
  const double mass = s.material.density * 4.0 / 3.0 * M_PI * r * r * r;
  const double m_eff = 0.5 * mass, r_eff = 0.5 * r;
  // Hertz: f = (4/3) Y* sqrt(R*) delta^(3/2); tangent stiffness 2 Y* sqrt(R* delta)
  const double f_peak = 3.0 * b.expected_force;
  const double delta = f_peak > 0.0 ? std::pow(f_peak / (4.0 / 3.0 * y_star * std::sqrt(r_eff)), 2.0 / 3.0) : 0.0;
  const double k_tangent = 2.0 * y_star * std::sqrt(r_eff * delta);
  b.hertz_period = k_tangent > 0.0 ? 2.0 * M_PI * std::sqrt(m_eff / k_tangent) : 0.0;
  // collision duration 2.87 (m*^2 / (R* Y*^2 v))^(1/5) at the largest plate speed (LIGGGHTS dt_H)
  const double v = std::max(v_max, 1e-6);
  b.hertz_duration = 2.87 * std::pow(m_eff * m_eff / (r_eff * y_star * y_star * v), 0.2);

  if (s.effects.tangential_friction && delta > 0.0) {
    const double k_t = 8.0 * EffectiveShear(s.material.youngs_modulus, nu) * std::sqrt(r_eff * delta);
    b.tangential_spin_limit = TangentialSpinStepLimit(k_t, r, 0.4 * mass * r * r, z);
    b.rotation_stable = s.rotation_scheme == RotationScheme::kStable;
  }
  if (delta > 0.0) b.translational_limit = TranslationalStepLimit(k_tangent, mass, z, b.rotation_stable);
  b.translation_stable = s.translation_scheme == TranslationScheme::kStable;
  if (b.translation_stable && delta > 0.0) {
    const double k_t = 8.0 * EffectiveShear(s.material.youngs_modulus, nu) * std::sqrt(r_eff * delta);
    b.expected_mass_ratio = 1.0 / (mass * InverseEffectiveMass(mass, z * (k_tangent + k_t), s.dt));
  }

  if (s.effects.rolling_resistance && delta > 0.0) {
    const double k_n = 4.0 / 3.0 * y_star * std::sqrt(r_eff * delta);
    const double k_r = 2.25 * k_n * std::pow(s.material.rolling_friction * r_eff, 2);
    const double inertia = 0.4 * mass * r * r;
    const double i_rel = 0.5 * inertia;  // relative spin of two equal grains
    b.rolling_spring_period = 2.0 * M_PI * std::sqrt(i_rel / k_r);
    if (s.effects.rolling_damping) {
      // The fastest rolling mode: neighbours spinning in opposite senses (a checkerboard), so each of
      // a grain's Z contacts sees twice its spin: I theta'' = -2 Z k_r theta - 2 Z C_r theta'.
      const double i_star = 0.5 * (inertia + mass * r * r);
      const double c_r = 2.0 * s.material.rolling_damping * std::sqrt(i_star * k_r);
      b.rolling_dashpot_limit = DampedModeStepLimit(2.0 * z * k_r / inertia, 2.0 * z * c_r / inertia);
      b.rolling_dashpot_stable = s.rolling_dashpot_scheme == RollingDashpotScheme::kStable;
      b.rolling_dashpot_implicit = s.rolling_dashpot_scheme == RollingDashpotScheme::kImplicit;
      // the stable scheme's argument at this contact: I_s = I / (2 Z) (rolling.h)
      b.rolling_dashpot_x = c_r * s.dt / (0.5 * inertia / z);
      b.rolling_dashpot_fraction =
          b.rolling_dashpot_stable ? StableDashpotCoefficient(c_r, 0.5 * inertia / z, s.dt) / c_r : 1.0;
      if (b.rolling_dashpot_implicit) {
        b.rolling_spring_limit = ImplicitDampedModeStepLimit(2.0 * z * k_r / inertia, 2.0 * z * c_r / inertia);
      }
    }
    // the spring's own checkerboard limit: omega0 dt <= 2 undamped (the explicit dashpot's combined
    // limit is rolling_dashpot_limit); with the stable dashpot at its
    // strongest (every grain's damping-map row at 1/2, so g dt <= 1 in every mode) omega0 dt <= sqrt(2)
    const double w2 = 2.0 * z * k_r / inertia;
    if (!b.rolling_dashpot_implicit) b.rolling_spring_limit = (b.rolling_dashpot_stable ? std::sqrt(2.0) : 2.0) / std::sqrt(w2);
  }
  return b;
}

double TangentialSpinStepLimit(double k_t, double lever, double inertia, double z) {
  return 2.0 / std::sqrt(2.0 * z * k_t * lever * lever / inertia);
}

double TranslationalStepLimit(double k, double mass, double z, bool stable_rotation) {
  const double omega_t = std::sqrt(2.0 * z * k / mass);
  return (stable_rotation ? std::sqrt(4.0 - 2.0 * kSpinSafety) : 2.0) / omega_t;
}

namespace {
double StepGrowth(double w2, double g, double dt);
}  // namespace

double ImplicitDampedModeStepLimit(double omega0_sq, double gamma) {
  if (!(omega0_sq > 0.0)) return std::numeric_limits<double>::infinity();
  // (g + sqrt(g^2 + 4 w0^2)) / w0^2 = 4 / (sqrt(g^2 + 4 w0^2) - g), written without the cancellation
  return (gamma + std::hypot(gamma, 2.0 * std::sqrt(omega0_sq))) / omega0_sq;
}

double DampedModeGrowth(double omega0_sq, double gamma, double dt) { return StepGrowth(omega0_sq, gamma, dt); }

double DampedModeStepLimitClosedForm(double omega0_sq, double gamma) {
  if (omega0_sq <= 0.0) return gamma > 0.0 ? 2.0 / gamma : 0.0;
  // (sqrt(g^2 + 4 w0^2) - g) / w0^2 written without the cancellation and the overflow of g^2
  return 4.0 / (std::hypot(gamma, 2.0 * std::sqrt(omega0_sq)) + gamma);
}

namespace {
// spectral radius of the one-step map of gouge's update for theta'' = -w2 theta - g theta'
double StepGrowth(double w2, double g, double dt) {
  // state (theta, omega, a); omega_h = omega + dt/2 a; theta' = theta + dt omega_h;
  // a' = -w2 theta' - g omega_h; omega' = omega_h + dt/2 a'
  Eigen::Matrix3d m;
  const double h = 0.5 * dt;
  // rows: theta', omega', a' as linear functions of (theta, omega, a)
  const Eigen::RowVector3d omega_h(0.0, 1.0, h);
  const Eigen::RowVector3d theta_new = Eigen::RowVector3d(1.0, 0.0, 0.0) + dt * omega_h;
  const Eigen::RowVector3d a_new = -w2 * theta_new - g * omega_h;
  m.row(0) = theta_new;
  m.row(1) = omega_h + h * a_new;
  m.row(2) = a_new;
  // Eigen's real Schur iteration does not end on a matrix with an inf or NaN entry
  if (!m.allFinite()) return std::numeric_limits<double>::infinity();
  return m.eigenvalues().cwiseAbs().maxCoeff();
}
}  // namespace

double DampedModeStepLimit(double omega0_sq, double gamma) {
  // in units of 1/omega0, so that the map's entries are of order one; the radius grows through 1
  // once and for all at the limit: bisect on a bracket
  // no finite positive frequency or no finite damping (under- or overflow of the scene's numbers):
  // no bracket to bisect; the closed form gives the answer or NaN, which the scene check refuses
  if (!(omega0_sq > 0.0 && std::isfinite(omega0_sq) && gamma >= 0.0 && std::isfinite(gamma))) {
    return DampedModeStepLimitClosedForm(omega0_sq, gamma);
  }
  const double w0 = std::sqrt(omega0_sq), g = gamma / w0;
  if (!std::isfinite(g)) return DampedModeStepLimitClosedForm(omega0_sq, gamma);
  double lo = 0.0, hi = 1.0;
  // the limit in units of 1/omega0 is at most 2 (undamped) and shrinks with g: the doubling ends
  // within a few steps; the cap only guards against a growth that never passes 1
  for (int k = 0; k < 64 && StepGrowth(1.0, g, hi) <= 1.0 + 1e-9; ++k) hi *= 2.0;
  for (int k = 0; k < 200 && hi - lo > 1e-13 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (StepGrowth(1.0, g, mid) <= 1.0 + 1e-9 ? lo : hi) = mid;
  }
  return lo / w0;
}

}  // namespace gouge::dem
