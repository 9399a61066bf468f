// What every contact part sees: the contact frame, overlap, effective radius/mass/inertia and the
// relative velocities at the contact point. Built by the force loop, consumed by ContactLaw.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace gouge::dem {

struct ContactGeometry {
  Eigen::Vector3d n;      ///< unit normal from grain i towards its partner
  double delta = 0.0;     ///< overlap, m
  double r_eff = 0.0;     ///< R*: 1/R* = 1/R1 + 1/R2 (plate: R1), m
  double m_eff = 0.0;     ///< m*: 1/m* = 1/m1 + 1/m2 (plate: m1), kg
  double i_eff = 0.0;     ///< I*: 1/I* = 1/(I1 + m1 R1^2) + 1/(I2 + m2 R2^2) (plate: I1 + m1 R1^2), kg m^2
  double lever_i = 0.0;   ///< distance from i's centre to the contact point along n, m
  Eigen::Vector3d v_rel;  ///< velocity of i's contact point relative to the partner's, m/s
  Eigen::Vector3d w_rel;  ///< w_i - w_partner, rad/s (only filled when a part needs spin)
  double i_share = 0.0;   ///< 1/2 min(I_i / Z_i, I_j / Z_j) (plate: 1/2 I_i / Z_i), kg m^2; stable dashpot only
};

/// What a contact gives back to the loop: force and extra moment on i (the partner gets the opposite
/// force and moment; the lever-arm torques are formed by the loop from the tangential force).
struct ContactResult {
  Eigen::Vector3d force_i;     ///< total contact force on i, N
  Eigen::Vector3d tangential;  ///< tangential part of force_i (for the lever-arm torques), N
  Eigen::Vector3d moment_i;    ///< rolling moment on i, N m
  double normal_force = 0.0;   ///< signed normal force magnitude (positive = repulsive), N
  bool sliding = false;        ///< tangential spring at the Coulomb cap
  bool rolling_at_cap = false; ///< rolling spring at its plastic cap
  double spin_k_t = 0.0;       ///< stable rotation: tangential stiffness k_t + 2 gamma_t / dt, N/m
  double spin_k_r = 0.0;       ///< stable rotation: rolling stiffness k_r + 2 C_r / dt, N m/rad
  /// stable translation: dF_n/d delta + 2 gamma_n / dt + spin_k_t (the contact's translational stiffness), N/m
  double trans_k = 0.0;
  /// rolling dashpot below the cap (else 0): the scene's C_r and the coefficient the scheme applies
  /// (stable: C_eff), N m s/rad; summed by the recording steps for the effective damping
  double dashpot_asked = 0.0;
  double dashpot_applied = 0.0;
};

/// Energy dissipated inside contacts, accumulated every step (docs/theory/contact-law.md, "Energy ledger"), J.
struct DissipationLedger {
  double sliding = 0.0;
  double rolling_plastic = 0.0;
  double rolling_viscous = 0.0;
  double normal_viscous = 0.0;
  double tangential_viscous = 0.0;
  double Total() const { return sliding + rolling_plastic + rolling_viscous + normal_viscous + tangential_viscous; }
  DissipationLedger& operator+=(const DissipationLedger& o) {
    sliding += o.sliding;
    rolling_plastic += o.rolling_plastic;
    rolling_viscous += o.rolling_viscous;
    normal_viscous += o.normal_viscous;
    tangential_viscous += o.tangential_viscous;
    return *this;
  }
};

/// Rotates a history vector into the current tangent plane keeping its length (the spring turns with
/// the contact frame; LAMMPS does the same, LIGGGHTS only projects).
inline void RotateIntoPlane(Eigen::Vector3d& h, const Eigen::Vector3d& n) {
  const double before = h.squaredNorm();
  if (before == 0.0) return;
  h -= h.dot(n) * n;
  const double after = h.squaredNorm();
  if (after > 0.0) h *= std::sqrt(before / after);
}

}  // namespace gouge::dem
