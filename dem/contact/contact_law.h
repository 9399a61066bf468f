// The contact law, composed at compile time from one part per family (docs/theory/contact-law.md):
//   ContactLaw<Normal, Damping, Tangential, Rolling>
// Each disabled family is an empty `No*` part; every optional step is guarded by `if constexpr`, so a
// law without a term neither stores its history nor computes it. The history layout is derived from
// the parts: [tangential xi (3) | rolling M^k (3)], offsets as prefix sums of kHistorySize.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <concepts>

#include "dem/contact/damping.h"
#include "dem/contact/geometry.h"
#include "dem/contact/normal.h"
#include "dem/contact/rolling.h"
#include "dem/contact/tangential.h"

namespace gouge::dem {

/// The contract every part fulfils: an activity flag and a history size known at compile time.
template <class P>
concept ContactPart = requires {
  { P::kActive } -> std::convertible_to<bool>;
  { P::kHistorySize } -> std::convertible_to<int>;
};

template <class P>
concept RollingPart = ContactPart<P> && requires {
  { P::kDashpot } -> std::convertible_to<bool>;
  { P::kStableDashpot } -> std::convertible_to<bool>;
  { P::kImplicitDashpot } -> std::convertible_to<bool>;
};

template <ContactPart Normal, ContactPart Damping, ContactPart Tangential, RollingPart Rolling>
class ContactLaw {
 public:
  using NormalPart = Normal;
  using DampingPart = Damping;
  using TangentialPart = Tangential;
  using RollingPartType = Rolling;

  static constexpr int kTangentialOffset = Normal::kHistorySize + Damping::kHistorySize;
  static constexpr int kRollingOffset = kTangentialOffset + Tangential::kHistorySize;
  static constexpr int kHistorySize = kRollingOffset + Rolling::kHistorySize;
  static constexpr bool kNeedsSpin = Rolling::kActive;
  static constexpr bool kHasTangential = Tangential::kActive;
  static constexpr bool kHasRolling = Rolling::kActive;
  static constexpr bool kHasDamping = Damping::kActive;
  /// the force loop must count each grain's contacts and fill ContactGeometry::i_share
  static constexpr bool kNeedsInertiaShare = Rolling::kStableDashpot;
  /// the kernel solves for the rolling dashpot after the contact pass (dem/implicit_dashpot.h)
  static constexpr bool kImplicitDashpot = Rolling::kImplicitDashpot;
  /// implicit dashpot only: where a contact's record (C_r, n) starts in its history
  static constexpr int kDashpotRecordOffset = kRollingOffset + (Rolling::kActive ? 3 : 0);

  ContactLaw(Normal normal, Damping damping, Tangential tangential, Rolling rolling)
      : normal_(normal), damping_(damping), tangential_(tangential), rolling_(rolling) {}

  /// Evaluates one touching contact: reads and updates `history` (kHistorySize doubles), fills `out`,
  /// adds this step's dissipation to `ledger`. If kRecord, also returns the stored elastic energy.
  template <bool kRecord>
  double Evaluate(const ContactGeometry& g, double dt, double* history, ContactResult& out,
                  DissipationLedger& ledger) const {
    const Eigen::Vector3d& n = g.n;
    const auto normal = normal_.Evaluate(g.delta, g.r_eff);
    const double v_n = g.v_rel.dot(n);  // approach speed (n points from i to the partner)
    double f_n = normal.force;
    double energy = 0.0;
    if constexpr (kRecord) energy += Normal::Energy(normal, g.delta);

    [[maybe_unused]] double gamma_n = 0.0, gamma_t = 0.0;
    if constexpr (Damping::kActive) {
      gamma_n = damping_.GammaN(normal.sqrt_rd, g.m_eff);
      f_n += gamma_n * v_n;
      ledger.normal_viscous += gamma_n * v_n * v_n * dt;
    }
    out.normal_force = f_n;
    out.force_i = -f_n * n;
    out.tangential.setZero();
    out.moment_i.setZero();
    out.sliding = false;
    out.rolling_at_cap = false;
    out.dashpot_asked = 0.0;
    out.dashpot_applied = 0.0;

    if constexpr (Tangential::kActive) {
      Eigen::Map<Eigen::Vector3d> xi(history + kTangentialOffset);
      const Eigen::Vector3d v_t = g.v_rel - v_n * n;
      Eigen::Vector3d xi_v = xi;
      RotateIntoPlane(xi_v, n);
      xi_v += v_t * dt;
      const double k_t = tangential_.Stiffness(normal.sqrt_rd);
      out.spin_k_t = k_t;  // read only by the stable-rotation kernels (else a dead store)
      const double spring = k_t * xi_v.norm();
      const double cap = tangential_.mu * std::abs(f_n);
      if (spring > cap) {
        // Coulomb slip: rescale the spring to the cap; the slip k_t-excess is dissipated
        // (docs/theory/contact-law.md, "Tangential force: Mindlin spring and Coulomb friction")
        const double scale = spring > 0.0 ? cap / spring : 0.0;
        ledger.sliding += cap * (spring - cap) / k_t;
        xi_v *= scale;
        out.tangential = -k_t * xi_v;
        out.sliding = true;
      } else {
        out.tangential = -k_t * xi_v;
        if constexpr (Damping::kActive) {
          gamma_t = damping_.GammaT(normal.sqrt_rd, g.m_eff);
          out.tangential -= gamma_t * v_t;
          out.spin_k_t += 2.0 * gamma_t / dt;
          ledger.tangential_viscous += gamma_t * v_t.squaredNorm() * dt;
        }
      }
      xi = xi_v;
      out.force_i += out.tangential;
      if constexpr (kRecord) energy += 0.5 * k_t * xi_v.squaredNorm();
    }

    // read only by the stable-rotation kernels, for the stable translation (else a dead store): the
    // Hertz tangent stiffness dF_n/d delta = 3/2 k_n, the normal dashpot as 2 gamma_n / dt, the tangential part
    out.trans_k = 1.5 * normal.k_n + 2.0 * gamma_n / dt;
    if constexpr (Tangential::kActive) out.trans_k += out.spin_k_t;

    if constexpr (Rolling::kActive) {
      Eigen::Map<Eigen::Vector3d> mk(history + kRollingOffset);
      const Eigen::Vector3d w_r = g.w_rel - g.w_rel.dot(n) * n;
      Eigen::Vector3d m = mk;
      RotateIntoPlane(m, n);
      const double k_r = rolling_.Stiffness(normal.k_n, g.r_eff);
      out.spin_k_r = k_r;
      m -= k_r * dt * w_r;
      const double m_max = rolling_.mu_r * g.r_eff * std::abs(f_n);
      const double m_mag = m.norm();
      if (m_mag > m_max) {
        // plastic rolling: spring held at the cap, dashpot off (EPSD "full mobilisation")
        ledger.rolling_plastic += m_max * (m_mag - m_max) / k_r;
        m *= m_max / m_mag;
        out.moment_i = m;
        out.rolling_at_cap = true;
        if constexpr (Rolling::kImplicitDashpot) RecordDashpot(history, 0.0, n);  // dashpot off
      } else {
        out.moment_i = m;
        if constexpr (Rolling::kImplicitDashpot) {
          // recorded for the spin solve, which applies and books it (dem/implicit_dashpot.h)
          const double c_r = rolling_.DashpotCoefficient(g.i_eff, k_r);
          RecordDashpot(history, c_r, n);
          out.dashpot_asked = c_r;
          out.dashpot_applied = c_r;
        } else if constexpr (Rolling::kDashpot) {
          const double c_asked = rolling_.DashpotCoefficient(g.i_eff, k_r);
          double c_r = c_asked;
          if constexpr (Rolling::kStableDashpot) c_r = StableDashpotCoefficient(c_r, g.i_share, dt);
          out.moment_i -= c_r * w_r;
          out.spin_k_r += 2.0 * c_r / dt;
          ledger.rolling_viscous += c_r * w_r.squaredNorm() * dt;
          out.dashpot_asked = c_asked;  // read by the recording steps only (else dead stores)
          out.dashpot_applied = c_r;
        }
      }
      mk = m;
      if constexpr (kRecord) energy += k_r > 0.0 ? 0.5 * m.squaredNorm() / k_r : 0.0;
    }
    return energy;
  }

  const Normal& normal() const { return normal_; }
  const Damping& damping() const { return damping_; }
  const Tangential& tangential() const { return tangential_; }
  const Rolling& rolling() const { return rolling_; }

 private:
  /// implicit dashpot: the contact's record for the spin solve (C_r or 0, and n; as the batch lanes write it)
  static void RecordDashpot(double* history, double c_r, const Eigen::Vector3d& n) {
    double* record = history + kDashpotRecordOffset;
    record[0] = c_r;
    record[1] = n.x();
    record[2] = n.y();
    record[3] = n.z();
  }

  Normal normal_;
  Damping damping_;
  Tangential tangential_;
  Rolling rolling_;
};

// A part that is off costs nothing: a frictionless, non-rolling law stores no history at all.
static_assert(ContactLaw<HertzNormal, NoDamping, NoTangential, NoRolling>::kHistorySize == 0);
static_assert(ContactLaw<HertzNormal, NoDamping, MindlinTangential, NoRolling>::kHistorySize == 3);
static_assert(ContactLaw<HertzNormal, NoDamping, MindlinTangential, EpsdRolling<true>>::kHistorySize == 6);
static_assert(!ContactLaw<HertzNormal, NoDamping, MindlinTangential, EpsdRolling<true>>::kNeedsInertiaShare);
static_assert(ContactLaw<HertzNormal, NoDamping, MindlinTangential,
                         EpsdRolling<true, DashpotUpdate::kStable>>::kNeedsInertiaShare);
static_assert(ContactLaw<HertzNormal, NoDamping, MindlinTangential,
                         EpsdRolling<true, DashpotUpdate::kImplicit>>::kHistorySize == 10);

}  // namespace gouge::dem
