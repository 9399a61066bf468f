// Time-step bounds of the explicit scheme for a scene (reported by `gouge check` and every run).
#pragma once

#include "dem/scene.h"

namespace gouge::dem {

/// A step above this fraction of the Rayleigh step is refused unless time.allow_unstable is set.
inline constexpr double kRayleighHardLimit = 1.0;
/// Random sequential insertion jams near 0.38 solid fraction; refuse scenes that ask for more than this.
inline constexpr double kMaxInsertionFraction = 0.35;

/// Rayleigh step of the smallest grain: pi r sqrt(rho / G) / (0.1631 nu + 0.8766), G = Y / (2 (1 + nu))
/// (the rule of LIGGGHTS' fix check/timestep/gran), s.
double RayleighTimeStep(double r_min, const Material& material);

struct StepBounds {
  double rayleigh = 0.0;             ///< s
  double expected_force = 0.0;       ///< mean contact force at the scene's largest normal stress, N
  double hertz_period = 0.0;         ///< 2 pi / omega_n of a small-grain pair at 3x the mean force, s
  double hertz_duration = 0.0;       ///< Hertz collision time of two small grains at the largest shear speed, s
  double rolling_spring_period = 0.0;  ///< 2 pi sqrt(I_rel / k_r) for a small-grain pair, s (0 if no rolling)
  double rolling_dashpot_limit = 0.0;  ///< explicit-dashpot limit of the checkerboard spin mode, s (0 if none)
  /// the scene uses the stable dashpot: no dashpot limit (rolling_dashpot_limit then holds what the
  /// explicit scheme's limit would be, for the report)
  bool rolling_dashpot_stable = false;
  /// the scene uses the implicit dashpot: no dashpot limit, and the spring's limit is raised by the damping
  bool rolling_dashpot_implicit = false;
  /// C_r dt / I_s of the checkerboard mode's contact, I_s = I / (2 Z) (the stable scheme's argument; 0 if none)
  double rolling_dashpot_x = 0.0;
  /// the damping the scheme applies over the damping the scene asks for (C_eff / C_r, so also
  /// eta_eff / eta_r) at that contact: 1 explicit and implicit, (1 - exp(-x)) / x stable (0 if no dashpot)
  double rolling_dashpot_fraction = 0.0;
  double rolling_spring_limit = 0.0;  ///< checkerboard mode of the spring alone (stable dashpot: with
                                      ///< its largest damping, g dt = 1), s (0 if no rolling)
  double kappa = 0.0;                ///< contact-stiffness number (Y / (P (1 - nu^2)))^(2/3)
  /// tangential-spring spin mode: neighbours of small grains spinning in the same sense (gears), each
  /// contact sliding 2 r w: I theta'' = -2 Z k_t r^2 theta, limit 2 / omega, s (0 without friction)
  double tangential_spin_limit = 0.0;
  /// time.rotation = "stable": no spin-mode limit (tangential_spin_limit and rolling_spring_limit
  /// then hold what the explicit update's would be, for the report)
  bool rotation_stable = false;
  /// translational contact modes (checkerboard of small grains, Z = 5 contacts at the tangent normal
  /// stiffness k_n): m x'' = -2 Z k_n x, omega_t = sqrt(2 Z k_n / m). Explicit rotation: 2 / omega_t;
  /// stable rotation: what the bound of dem/spin_inertia.h leaves, sqrt(4 - 2 c) / omega_t, s
  double translational_limit = 0.0;
  /// time.translation = "stable": no translational limit either (translational_limit then holds what the
  /// explicit velocity update's would be, within the stable rotation, for the report)
  bool translation_stable = false;
  /// stable translation: m_eff / m of that small grain (Z = 5 contacts, k_n + k_t each, 3x the mean force)
  double expected_mass_ratio = 1.0;
};

/// Same-sense ("gear") spin mode of a grain of spin inertia I with z contacts, each a tangential
/// spring k_t at lever l to an equal neighbour spinning alike (each contact slides 2 l w):
/// I theta'' = -2 z k_t l^2 theta, explicit limit 2 / omega0 = 2 / sqrt(2 z k_t l^2 / I), s.
/// Exact for a periodic chain of equal grains (z = 2); ComputeStepBounds uses z = 5, l = r.
double TangentialSpinStepLimit(double k_t, double lever, double inertia, double z);

/// Translational checkerboard mode of grains of mass m with z contacts of stiffness k (neighbours
/// moving in opposite senses): m x'' = -2 z k x. Explicit limit 2 / omega_t; with the stable rotation
/// the guaranteed bound sqrt(4 - 2 kSpinSafety) / omega_t = sqrt(3) / omega_t (stable_rotation true), s.
double TranslationalStepLimit(double k, double mass, double z, bool stable_rotation);

/// The bounds above for the scene's grains, material and largest normal stress.
StepBounds ComputeStepBounds(const Scene& scene);

/// Largest stable step of gouge's velocity-Verlet update for one linear damped mode
///   theta'' = -omega0_sq theta - gamma theta',
/// with the damping evaluated on the half-step velocity the force kernel sees (as the rolling
/// dashpot is): the spectral radius of the one-step map on (theta, omega, acceleration) stays <= 1
/// below it. Found by bisection; exact for the linear mode, s.
double DampedModeStepLimit(double omega0_sq, double gamma);

/// The same limit in closed form: the one-step map on (theta, half-step omega) has determinant
/// 1 - gamma dt and trace 2 - gamma dt - omega0^2 dt^2; Jury's conditions give
/// omega0^2 dt^2 + 2 gamma dt <= 4, i.e. dt <= (sqrt(gamma^2 + 4 omega0^2) - gamma) / omega0^2, s.
double DampedModeStepLimitClosedForm(double omega0_sq, double gamma);

/// The same mode with the damping on the end-of-step velocity (the implicit rolling dashpot): the map on
/// (theta, half-step omega) has determinant 1 / (1 + gamma dt) and trace 1 + (1 - omega0^2 dt^2) / (1 + gamma dt);
/// Jury's conditions give omega0^2 dt^2 <= 4 + 2 gamma dt, i.e.
/// dt <= (gamma + sqrt(gamma^2 + 4 omega0^2)) / omega0^2 (no limit without a spring), s.
double ImplicitDampedModeStepLimit(double omega0_sq, double gamma);

/// Spectral radius of gouge's one-step map for theta'' = -omega0_sq theta - gamma theta' at step dt.
double DampedModeGrowth(double omega0_sq, double gamma, double dt);

}  // namespace gouge::dem
