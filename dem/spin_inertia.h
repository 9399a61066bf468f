// The stable rotation update (time.rotation = "stable", docs/theory/time-integration.md, "The stable rotation").
//
// Every contact spring of stiffness k acting at a lever l on grain i's spin adds k l^2 to the grain's
// rotational stiffness sum S_i (tangential spring: k_t l_i^2; rolling spring: k_r; plates included; a
// dashpot C counts as 2 C / dt, since the damped mode's bound reads (k dt^2 + 2 C dt) / I <= 4). Bounding
// the Rayleigh quotient of M^-1 K contact by contact (each contact's share of a DOF weighted by its
// stiffness, as PFC's density scaling does) gives
//     dt^2 lambda_max <= dt^2 max over contacts (i, j) of (S^t_i / m_i + S^t_j / m_j + S_i / I_i + S_j / I_j),
// S^t the translational stiffness sums. Velocity Verlet is stable for dt^2 lambda_max <= 4. The stable
// update advances the spin with the inertia
//     I_eff,i = I_i + dt^2 S_i / c,     c = kSpinSafety = 1/2,
// so that dt^2 S_i / I_eff,i < c: the two rotational terms of any contact take at most 2c = 1 of the
// budget 4, whatever dt, and what remains is the translational bound dt^2 (S^t_i/m_i + S^t_j/m_j) <= 3.
// The change is relative O((omega0 dt)^2) (omega0^2 = S_i / I_i) and vanishes as dt -> 0; S_i is taken
// from the last force evaluation (it serves the second half kick of that step and the first of the next).
//
// The stable translation update (time.translation = "stable", docs/theory/time-integration.md, "The stable
// translation") is the
// translational twin, the per-grain density (mass) scaling of PFC-type quasi-static codes: each grain's
// velocity moves with
//     m_eff,i = m_i + dt^2 S^t_i / c_t,     c_t = kTranslationSafety = 1,
// S^t_i = sum over i's contacts (plates included) of the normal tangent stiffness dF_n/d delta plus the
// tangential spring k_t, each dashpot C counted as 2 C / dt. Then dt^2 S^t_i / m_eff,i < c_t and the two
// translational terms of any contact take less than 2 c_t = 2 of the budget: with the stable rotation's 1,
// 3 of 4 whatever dt. The remaining quarter is the margin for what S^t of the last evaluation misses: the
// Hertz stiffness grows with the overlap within a step, and a contact closing in a step is not in it.
#pragma once

namespace gouge::dem {

/// c of I_eff = I + dt^2 S / c: the share of the step's stability budget (4) left to one grain's spin, x 1/2.
inline constexpr double kSpinSafety = 0.5;

/// 1 / I_eff for a grain of spin inertia I whose contacts exert rotational stiffness S (N m/rad), 1/(kg m^2).
inline double InverseEffectiveSpinInertia(double inertia, double spin_stiffness, double dt) {
  return 1.0 / (inertia + dt * dt * spin_stiffness / kSpinSafety);
}

/// c_t of m_eff = m + dt^2 S_t / c_t: the share of the budget (4) left to one grain's translation, x 1/2.
inline constexpr double kTranslationSafety = 1.0;

/// 1 / m_eff for a grain of mass m whose contacts exert translational stiffness S_t (N/m), 1/kg.
inline double InverseEffectiveMass(double mass, double translational_stiffness, double dt) {
  return 1.0 / (mass + dt * dt * translational_stiffness / kTranslationSafety);
}

}  // namespace gouge::dem
