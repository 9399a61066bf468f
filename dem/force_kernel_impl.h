// The force loop, one instantiation per contact law and per recording mode (STYLE.md section 3.6:
// sampling steps run a second instantiation of the same loop that also records). No allocation,
// no virtual call, no exception in the loop.
//
// Threads (OpenMP, EngineState-independent scratch kept in the kernel): with one thread the loop adds
// each pair's force to both grains as it goes. With T > 1 threads it runs in DEM-Engine's shape
// (STYLE.md 3.6): one pass over the half list's rows computes each contact into per-slot arrays, a
// second pass over grains sums each grain's contributions in exactly the order the one-thread loop
// adds them (the slots where it is the partner, by ascending row, then its own row), so the forces,
// torques and therefore the trajectory are bit-identical for every thread count. Dissipation is
// summed per row (per grain for plate contacts) and the partial sums are added in grain order, again
// the same for every thread count. Recording steps (rare) run the one-thread loop.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact/contact_law.h"
#include "dem/engine.h"
#include "dem/spin_inertia.h"

namespace gouge::dem {

// kStableRotation (time.rotation = "stable", dem/spin_inertia.h): the loop also sums each grain's
// rotational contact stiffness S_i and fills EngineState::inv_inertia_eff; false compiles as before.
template <class Law, bool kStableRotation = false>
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
  void SetThreads(int threads) override { threads_ = threads < 1 ? 1 : threads; }
  int threads() const override { return threads_; }

 private:
  static constexpr int kH = Law::kHistorySize;
  static constexpr bool kTorque = Law::kHasTangential || Law::kHasRolling;
  static constexpr int kPlateSlots = PlateContactSlots::kSlots;

  /// One pair's contribution: force on i (the partner gets minus it) and the torques on i and j.
  struct PairOut {
    Eigen::Vector3d f, ti, tj;
    double si, sj;  // stable rotation only: rotational stiffness on i and on j, N m/rad
  };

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
    if constexpr (kUpdate || kH == 0) {
      return law_.template Evaluate<kRecord>(g, dt_, history, out, ledger);
    } else {
      double scratch[kH];
      for (int k = 0; k < kH; ++k) scratch[k] = history[k];
      return law_.template Evaluate<kRecord>(g, dt_, scratch, out, ledger);
    }
  }

  /// Pair (i, j) on list slot `slot`: false if apart (its history is then cleared), else fills `po`.
  template <bool kRecord, bool kUpdate>
  bool Pair(const Particles& p, const PeriodicBox& box, int i, const Eigen::Vector3d& xi, double ri, int j,
            double* h, PairOut& po, DissipationLedger& ledger, StepRecord* rec) const {
    const Eigen::Vector3d d(PeriodicBox::MinImage(p.x(0, j) - xi.x(), box.lx), p.x(1, j) - xi.y(),
                            PeriodicBox::MinImage(p.x(2, j) - xi.z(), box.lz));
    const double rj = p.r[j];
    const double rsum = ri + rj;
    const double dist2 = d.squaredNorm();
    if (dist2 >= rsum * rsum) {
      if constexpr (kH > 0) {
        for (int k = 0; k < kH; ++k) h[k] = 0.0;  // separated: history starts afresh
      }
      return false;
    }
    ContactGeometry g;
    ContactResult out;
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
    if constexpr (Law::kNeedsInertiaShare) g.i_share = std::min(share_[i], share_[j]);
    const double energy = EvaluateOn<kRecord, kUpdate>(g, h, out, ledger);
    po.f = out.force_i;
    if constexpr (kTorque) {
      const Eigen::Vector3d lever_torque = g.n.cross(out.tangential);
      po.ti = g.lever_i * lever_torque + out.moment_i;
      po.tj = lever_j * lever_torque - out.moment_i;
    }
    if constexpr (kStableRotation) {
      po.si = out.spin_k_t * g.lever_i * g.lever_i + out.spin_k_r;
      po.sj = out.spin_k_t * lever_j * lever_j + out.spin_k_r;
    }
    Note<kRecord>(rec, out, energy, false);
    Append<kRecord>(rec, i, j, PartnerKind::kParticle, out, xi + g.lever_i * g.n, d);
    return true;
  }

  /// The plate contacts of grain i: adds to its force and torque, calls sink(plate, force_i) for each
  /// contact in order, adds the dissipation to `ledger`.
  template <bool kRecord, bool kUpdate, class Sink>
  void PlateGrain(EngineState& s, int i, DissipationLedger& ledger, StepRecord* rec, Sink&& sink) const {
    Particles& p = s.particles;
    auto& slots = s.plate_slots;
    bool touched[kPlateSlots] = {false, false, false, false};
    const double ri = p.r[i];
    const Eigen::Vector3d xi = p.x.col(i);
    ContactGeometry g;
    ContactResult out;
    for (int plate = 0; plate < 2; ++plate) {
      const PlateSurface& surface = plate == 0 ? bottom_ : top_;
      const PlateState& ps = plate == 0 ? s.bottom : s.top;
      surface.ForEachNear(xi.x(), xi.y(), ps.base_y, ps.x_offset, ri,
                          [&](int feature, const Eigen::Vector3d& nrm, double dist) {
        const std::int32_t key = plate * 65536 + feature;
        int slot = -1, free_slot = -1;
        for (int k = 0; k < kPlateSlots; ++k) {
          const std::int32_t sk = slots.key[i * kPlateSlots + k];
          if (sk == key) slot = k;
          if (sk < 0 && free_slot < 0 && !touched[k]) free_slot = k;
        }
        if (slot < 0) {
          slot = free_slot;
          if (slot < 0) return;  // more than kSlots simultaneous plate contacts: geometrically impossible
          slots.key[i * kPlateSlots + slot] = key;
          if constexpr (kH > 0) {
            for (int k = 0; k < kH; ++k) slots.history[(i * kPlateSlots + slot) * kH + k] = 0.0;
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
        if constexpr (Law::kNeedsInertiaShare) g.i_share = share_[i];
        double* h = slots.history.data() + (i * kPlateSlots + slot) * kH;
        const double energy = EvaluateOn<kRecord, kUpdate>(g, h, out, ledger);
        p.f.col(i) += out.force_i;
        if constexpr (kTorque) {
          p.t.col(i) += dist * nrm.cross(out.tangential) + out.moment_i;
        }
        if constexpr (kStableRotation) spin_[i] += out.spin_k_t * dist * dist + out.spin_k_r;
        sink(plate, out.force_i);
        Note<kRecord>(rec, out, energy, true);
        Append<kRecord>(rec, i, -1, plate == 0 ? PartnerKind::kBottomPlate : PartnerKind::kTopPlate, out,
                        xi + dist * nrm, dist * nrm);
      });
    }
    for (int k = 0; k < kPlateSlots; ++k) {
      if (!touched[k]) slots.key[i * kPlateSlots + k] = -1;  // separated
    }
  }

  template <bool kRecord, bool kUpdate>
  void Run(EngineState& s, StepRecord* rec) const {
    Particles& p = s.particles;
    p.f.setZero();
    p.t.setZero();
    s.bottom.force.setZero();
    s.top.force.setZero();
    DissipationLedger ledger;
    double plate_power = 0.0;
    if constexpr (Law::kNeedsInertiaShare) CountShares(s);
    if constexpr (kStableRotation) spin_.assign(static_cast<std::size_t>(p.size()), 0.0);
    if (kRecord || threads_ <= 1) {
      Serial<kRecord, kUpdate>(s, rec, ledger, plate_power);
    } else {
      Parallel<kUpdate>(s, ledger, plate_power);
    }
    if constexpr (kStableRotation) {
      s.inv_inertia_eff.resize(static_cast<std::size_t>(p.size()));
      for (int i = 0; i < p.size(); ++i) {
        s.inv_inertia_eff[i] = InverseEffectiveSpinInertia(p.inertia[i], spin_[i], dt_);
      }
    }
    if constexpr (kUpdate) {
      s.plate_work += plate_power * dt_;
      s.dissipation += ledger;
    }
  }

  // Stable rolling dashpot (rolling.h): each grain's spin-inertia share 1/2 I_i / Z_i from this step's
  // touching contacts (same test as Pair and PlateGrain), before the contacts are evaluated.
  void CountShares(const EngineState& s) const {
    const Particles& p = s.particles;
    const int n = p.size();
    const int* offsets = s.list.offsets().data();
    const int* partners = s.list.partners().data();
    contacts_.assign(static_cast<std::size_t>(n), 0);
    share_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
        const int j = partners[slot];
        const Eigen::Vector3d d(PeriodicBox::MinImage(p.x(0, j) - p.x(0, i), s.box.lx), p.x(1, j) - p.x(1, i),
                                PeriodicBox::MinImage(p.x(2, j) - p.x(2, i), s.box.lz));
        const double rsum = p.r[i] + p.r[j];
        if (d.squaredNorm() < rsum * rsum) {
          ++contacts_[i];
          ++contacts_[j];
        }
      }
    }
    for (int i : s.near_plates) {
      for (int plate = 0; plate < 2; ++plate) {
        const PlateState& ps = plate == 0 ? s.bottom : s.top;
        (plate == 0 ? bottom_ : top_).ForEachNear(p.x(0, i), p.x(1, i), ps.base_y, ps.x_offset, p.r[i],
                                                  [&](int, const Eigen::Vector3d&, double) { ++contacts_[i]; });
      }
    }
    for (int i = 0; i < n; ++i) share_[i] = 0.5 * p.inertia[i] / std::max(1, contacts_[i]);
  }

  template <bool kRecord, bool kUpdate>
  void Serial(EngineState& s, StepRecord* rec, DissipationLedger& ledger, double& plate_power) const {
    Particles& p = s.particles;
    const int n = p.size();
    const PeriodicBox box = s.box;
    const int* offsets = s.list.offsets().data();
    const int* partners = s.list.partners().data();
    double* hist = s.list.history().data();
    PairOut po;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d xi = p.x.col(i);
      const double ri = p.r[i];
      DissipationLedger row;
      for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
        const int j = partners[slot];
        if (!Pair<kRecord, kUpdate>(p, box, i, xi, ri, j, hist + slot * kH, po, row, rec)) continue;
        p.f.col(i) += po.f;
        p.f.col(j) -= po.f;
        if constexpr (kTorque) {
          p.t.col(i) += po.ti;
          p.t.col(j) += po.tj;
        }
        if constexpr (kStableRotation) {
          spin_[i] += po.si;
          spin_[j] += po.sj;
        }
      }
      ledger += row;
    }
    for (int i : s.near_plates) {
      DissipationLedger grain;
      PlateGrain<kRecord, kUpdate>(s, i, grain, rec, [&](int plate, const Eigen::Vector3d& f) {
        PlateState& ps = plate == 0 ? s.bottom : s.top;
        ps.force -= f;
        plate_power += f.dot(ps.velocity);
      });
      ledger += grain;
    }
  }

  template <bool kUpdate>
  void Parallel(EngineState& s, DissipationLedger& ledger, double& plate_power) const {
    Particles& p = s.particles;
    const int n = p.size();
    const PeriodicBox box = s.box;
    const int* offsets = s.list.offsets().data();
    const int* partners = s.list.partners().data();
    const int* rev_offsets = s.list.reverse_offsets().data();
    const int* rev_slots = s.list.reverse_slots().data();
    double* hist = s.list.history().data();
    const int n_slots = offsets[n];
    const int n_near = static_cast<int>(s.near_plates.size());
    // scratch, grown only (no allocation once the list has reached its size)
    if (slot_f_.cols() < n_slots) {
      const Eigen::Index cap = n_slots + n_slots / 4 + 64;
      slot_f_.resize(3, cap);
      if constexpr (kTorque) {
        slot_ti_.resize(3, cap);
        slot_tj_.resize(3, cap);
      }
      touch_.resize(static_cast<std::size_t>(cap));
      if constexpr (kStableRotation) slot_s_.resize(2 * static_cast<std::size_t>(cap));
    }
    if (static_cast<int>(row_ledger_.size()) < n) row_ledger_.resize(static_cast<std::size_t>(n));
    if (static_cast<int>(plate_count_.size()) < n_near) {
      plate_count_.resize(static_cast<std::size_t>(n_near));
      plate_ledger_.resize(static_cast<std::size_t>(n_near));
      plate_id_.resize(static_cast<std::size_t>(n_near) * kPlateSlots);
      plate_f_.resize(3, static_cast<Eigen::Index>(n_near) * kPlateSlots);
    }
    double* sf = slot_f_.data();
    double* sti = slot_ti_.data();
    double* stj = slot_tj_.data();
    std::uint8_t* touch = touch_.data();
    DissipationLedger* row_ledger = row_ledger_.data();
    [[maybe_unused]] double* ss = slot_s_.data();
    [[maybe_unused]] double* spin = spin_.data();

#pragma omp parallel num_threads(threads_)
    {
      PairOut po;
      // 1. every contact of the half list, into its slot
#pragma omp for schedule(static, 64)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d xi = p.x.col(i);
        const double ri = p.r[i];
        DissipationLedger row;
        for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
          const bool on = Pair<false, kUpdate>(p, box, i, xi, ri, partners[slot], hist + slot * kH, po, row, nullptr);
          touch[slot] = on ? 1 : 0;
          if (on) {
            Eigen::Map<Eigen::Vector3d>(sf + 3 * slot) = po.f;
            if constexpr (kTorque) {
              Eigen::Map<Eigen::Vector3d>(sti + 3 * slot) = po.ti;
              Eigen::Map<Eigen::Vector3d>(stj + 3 * slot) = po.tj;
            }
            if constexpr (kStableRotation) {
              ss[2 * slot] = po.si;
              ss[2 * slot + 1] = po.sj;
            }
          }
        }
        row_ledger[i] = row;
      }
      // 2. each grain sums its contacts in the one-thread loop's order: as partner, then as row owner
#pragma omp for schedule(static, 64)
      for (int k = 0; k < n; ++k) {
        Eigen::Vector3d f = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
        [[maybe_unused]] double sk = 0.0;
        for (int r = rev_offsets[k]; r < rev_offsets[k + 1]; ++r) {
          const int slot = rev_slots[r];
          if (!touch[slot]) continue;
          f -= Eigen::Map<const Eigen::Vector3d>(sf + 3 * slot);
          if constexpr (kTorque) t += Eigen::Map<const Eigen::Vector3d>(stj + 3 * slot);
          if constexpr (kStableRotation) sk += ss[2 * slot + 1];
        }
        for (int slot = offsets[k]; slot < offsets[k + 1]; ++slot) {
          if (!touch[slot]) continue;
          f += Eigen::Map<const Eigen::Vector3d>(sf + 3 * slot);
          if constexpr (kTorque) t += Eigen::Map<const Eigen::Vector3d>(sti + 3 * slot);
          if constexpr (kStableRotation) sk += ss[2 * slot];
        }
        p.f.col(k) = f;
        if constexpr (kTorque) p.t.col(k) = t;
        if constexpr (kStableRotation) spin[k] = sk;
      }
      // 3. plate contacts, each grain on its own; the plates' sums follow in grain order
#pragma omp for schedule(static, 16)
      for (int q = 0; q < n_near; ++q) {
        int count = 0;
        DissipationLedger grain;
        PlateGrain<false, kUpdate>(s, s.near_plates[q], grain, nullptr, [&](int plate, const Eigen::Vector3d& f) {
          plate_id_[q * kPlateSlots + count] = static_cast<std::int8_t>(plate);
          plate_f_.col(q * kPlateSlots + count) = f;
          ++count;
        });
        plate_count_[q] = count;
        plate_ledger_[q] = grain;
      }
    }
    for (int i = 0; i < n; ++i) ledger += row_ledger[i];
    for (int q = 0; q < n_near; ++q) {
      for (int c = 0; c < plate_count_[q]; ++c) {
        PlateState& ps = plate_id_[q * kPlateSlots + c] == 0 ? s.bottom : s.top;
        const Eigen::Vector3d f = plate_f_.col(q * kPlateSlots + c);
        ps.force -= f;
        plate_power += f.dot(ps.velocity);
      }
      ledger += plate_ledger_[q];
    }
  }

  Law law_;
  double dt_;
  const PlateSurface& bottom_;
  const PlateSurface& top_;
  std::string name_;
  int threads_ = 1;
  // scratch of the threaded path (per slot, per grain near a plate)
  mutable Eigen::Matrix3Xd slot_f_, slot_ti_, slot_tj_, plate_f_;
  mutable std::vector<std::uint8_t> touch_;
  mutable std::vector<DissipationLedger> row_ledger_, plate_ledger_;
  mutable std::vector<int> plate_count_;
  mutable std::vector<std::int8_t> plate_id_;
  // stable rolling dashpot only: touching contacts and spin-inertia share per grain
  mutable std::vector<int> contacts_;
  mutable std::vector<double> share_;
  // stable rotation only: rotational stiffness per grain, and per slot (on i, on j) for the threaded path
  mutable std::vector<double> spin_, slot_s_;
};

}  // namespace gouge::dem
