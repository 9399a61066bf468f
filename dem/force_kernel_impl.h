// The force loop, one instantiation per contact law and per recording mode (STYLE.md section 3.6:
// sampling steps run a second instantiation of the same loop that also records). No allocation,
// no virtual call, no exception in the loop.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <string>

#include "dem/contact/contact_law.h"
#include "dem/engine.h"

namespace gouge::dem {

template <class Law>
class ForceKernelImpl final : public ForceKernel {
 public:
  ForceKernelImpl(Law law, double dt, const PlateSurface& bottom, const PlateSurface& top, std::string name)
      : law_(law), dt_(dt), bottom_(bottom), top_(top), name_(std::move(name)) {}

  void Compute(EngineState& s, StepRecord* record, bool update_history) const override {
    if (!update_history) {
      Run<false, false>(s, nullptr);
    } else if (record != nullptr) {
      Run<true, true>(s, record);
    } else {
      Run<false, true>(s, nullptr);
    }
  }
  int HistorySize() const override { return Law::kHistorySize; }
  std::string Name() const override { return name_; }

 private:
  template <bool kRecord>
  static void Note(StepRecord* rec, const ContactResult& out, double energy, bool plate) {
    if constexpr (kRecord) {
      (plate ? rec->plate_contacts : rec->particle_contacts)++;
      rec->sliding += out.sliding ? 1 : 0;
      rec->rolling_at_cap += out.rolling_at_cap ? 1 : 0;
      rec->elastic_energy += energy;
    }
  }

  template <bool kRecord>
  static void Append(StepRecord* rec, int p, int q, PartnerKind kind, const ContactResult& out,
                     const Eigen::Vector3d& point, const Eigen::Vector3d& branch) {
    if constexpr (kRecord) {
      ContactSnapshot* c = rec->contacts;
      if (c == nullptr) return;
      const auto k = static_cast<Eigen::Index>(c->p.size());
      c->p.push_back(p);
      c->q.push_back(q);
      c->partner.push_back(kind);
      if (k >= c->force.cols()) {  // grow geometrically; Engine::MakeSnapshot trims to the count
        for (auto* m : {&c->force, &c->moment, &c->point, &c->branch}) m->conservativeResize(3, 2 * k + 64);
      }
      c->force.col(k) = out.force_i;
      c->moment.col(k) = out.moment_i;
      c->point.col(k) = point;
      c->branch.col(k) = branch;
      c->normal_force.push_back(out.normal_force);
      c->sliding.push_back(out.sliding ? 1 : 0);
      c->rolling_at_cap.push_back(out.rolling_at_cap ? 1 : 0);
    }
  }

  // Evaluates the law on the stored history, or (set-up) on a copy of it that is thrown away.
  template <bool kRecord, bool kUpdate>
  double EvaluateOn(const ContactGeometry& g, double* history, ContactResult& out, DissipationLedger& ledger) const {
    if constexpr (kUpdate || Law::kHistorySize == 0) {
      return law_.template Evaluate<kRecord>(g, dt_, history, out, ledger);
    } else {
      double scratch[Law::kHistorySize];
      for (int k = 0; k < Law::kHistorySize; ++k) scratch[k] = history[k];
      return law_.template Evaluate<kRecord>(g, dt_, scratch, out, ledger);
    }
  }

  template <bool kRecord, bool kUpdate>
  void Run(EngineState& s, StepRecord* rec) const {
    Particles& p = s.particles;
    const int n = p.size();
    p.f.setZero();
    p.t.setZero();
    s.bottom.force.setZero();
    s.top.force.setZero();
    const PeriodicBox box = s.box;
    const auto& offsets = s.list.offsets();
    const auto& partners = s.list.partners();
    double* hist = s.list.history().data();
    constexpr int kH = Law::kHistorySize;
    DissipationLedger ledger;
    ContactGeometry g;
    ContactResult out;

    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d xi = p.x.col(i);
      const double ri = p.r[i];
      for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
        const int j = partners[slot];
        const Eigen::Vector3d d(PeriodicBox::MinImage(p.x(0, j) - xi.x(), box.lx), p.x(1, j) - xi.y(),
                                PeriodicBox::MinImage(p.x(2, j) - xi.z(), box.lz));
        const double rj = p.r[j];
        const double rsum = ri + rj;
        const double dist2 = d.squaredNorm();
        if (dist2 >= rsum * rsum) {
          if constexpr (kH > 0) {
            for (int k = 0; k < kH; ++k) hist[slot * kH + k] = 0.0;  // separated: history starts afresh
          }
          continue;
        }
        const double dist = std::sqrt(dist2);
        g.n = d / dist;
        g.delta = rsum - dist;
        g.r_eff = ri * rj / rsum;
        if constexpr (Law::kHasDamping) g.m_eff = p.m[i] * p.m[j] / (p.m[i] + p.m[j]);
        g.lever_i = ri - 0.5 * g.delta;
        const double lever_j = rj - 0.5 * g.delta;
        g.v_rel = p.v.col(i) - p.v.col(j) + (g.lever_i * p.w.col(i) + lever_j * p.w.col(j)).cross(g.n);
        if constexpr (Law::kNeedsSpin) {
          g.w_rel = p.w.col(i) - p.w.col(j);
          const double ii = p.inertia[i] + p.m[i] * ri * ri, ij = p.inertia[j] + p.m[j] * rj * rj;
          g.i_eff = ii * ij / (ii + ij);
        }
        const double energy = EvaluateOn<kRecord, kUpdate>(g, hist + slot * kH, out, ledger);
        p.f.col(i) += out.force_i;
        p.f.col(j) -= out.force_i;
        if constexpr (Law::kHasTangential || Law::kHasRolling) {
          const Eigen::Vector3d lever_torque = g.n.cross(out.tangential);
          p.t.col(i) += g.lever_i * lever_torque + out.moment_i;
          p.t.col(j) += lever_j * lever_torque - out.moment_i;
        }
        Note<kRecord>(rec, out, energy, false);
        Append<kRecord>(rec, i, j, PartnerKind::kParticle, out, xi + g.lever_i * g.n, d);
      }
    }

    // plate contacts of the grains near a plate
    double plate_power = 0.0;
    auto& slots = s.plate_slots;
    for (int i : s.near_plates) {
      bool touched[PlateContactSlots::kSlots] = {false, false, false, false};
      const double ri = p.r[i];
      const Eigen::Vector3d xi = p.x.col(i);
      for (int plate = 0; plate < 2; ++plate) {
        const PlateSurface& surface = plate == 0 ? bottom_ : top_;
        PlateState& ps = plate == 0 ? s.bottom : s.top;
        surface.ForEachNear(xi.x(), xi.y(), ps.base_y, ps.x_offset, ri,
                            [&](int feature, const Eigen::Vector3d& nrm, double dist) {
          const std::int32_t key = plate * 65536 + feature;
          int slot = -1, free_slot = -1;
          for (int k = 0; k < PlateContactSlots::kSlots; ++k) {
            const std::int32_t sk = slots.key[i * PlateContactSlots::kSlots + k];
            if (sk == key) slot = k;
            if (sk < 0 && free_slot < 0 && !touched[k]) free_slot = k;
          }
          if (slot < 0) {
            slot = free_slot;
            if (slot < 0) return;  // more than kSlots simultaneous plate contacts: geometrically impossible
            slots.key[i * PlateContactSlots::kSlots + slot] = key;
            if constexpr (kH > 0) {
              for (int k = 0; k < kH; ++k) slots.history[(i * PlateContactSlots::kSlots + slot) * kH + k] = 0.0;
            }
          }
          touched[slot] = true;
          g.n = nrm;
          g.delta = ri - dist;
          g.r_eff = ri;
          g.m_eff = p.m[i];
          g.lever_i = dist;
          g.v_rel = p.v.col(i) + dist * p.w.col(i).cross(nrm) - ps.velocity;
          if constexpr (Law::kNeedsSpin) {
            g.w_rel = p.w.col(i);
            g.i_eff = p.inertia[i] + p.m[i] * ri * ri;
          }
          double* h = slots.history.data() + (i * PlateContactSlots::kSlots + slot) * kH;
          const double energy = EvaluateOn<kRecord, kUpdate>(g, h, out, ledger);
          p.f.col(i) += out.force_i;
          if constexpr (Law::kHasTangential || Law::kHasRolling) {
            p.t.col(i) += dist * nrm.cross(out.tangential) + out.moment_i;
          }
          ps.force -= out.force_i;
          plate_power += out.force_i.dot(ps.velocity);
          Note<kRecord>(rec, out, energy, true);
          Append<kRecord>(rec, i, -1, plate == 0 ? PartnerKind::kBottomPlate : PartnerKind::kTopPlate, out,
                          xi + dist * nrm, dist * nrm);
        });
      }
      for (int k = 0; k < PlateContactSlots::kSlots; ++k) {
        if (!touched[k]) slots.key[i * PlateContactSlots::kSlots + k] = -1;  // separated
      }
    }
    if constexpr (kUpdate) {
      s.plate_work += plate_power * dt_;
      s.dissipation += ledger;
    }
  }

  Law law_;
  double dt_;
  const PlateSurface& bottom_;
  const PlateSurface& top_;
  std::string name_;
};

}  // namespace gouge::dem
