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
// the same for every thread count. Recording steps (rare) run the one-thread loop. The threaded
// evaluation is split in three parts (TeamPrologue, TeamPasses, TeamEpilogue) so that Engine::StepInTeam
// can run it inside the step's one parallel region (ComputeInTeam), with the per-grain loops in the
// same contiguous blocks as the engine's kicks.
//
// Batches (issue 6, dem/contact/contact_batch.h): outside recording steps both paths walk the rows,
// gather the touching pairs into batches of kBatchCap lanes, evaluate geometry and law over a whole
// batch in one vectorised loop, and hand the results back in list order (Rows/Flush): the one-thread
// path adds them to the grains as it goes, the threaded path stores them per slot. The batch loop
// performs the scalar law's operations, so forces, torques, history and dissipation are bit for bit
// those of the one-contact loop (Pair), which the recording steps still run.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact/contact_batch.h"
#include "dem/contact/contact_law.h"
#include "dem/engine.h"
#include "dem/spin_inertia.h"

namespace gouge::dem {

// kStableRotation (time.rotation = "stable", dem/spin_inertia.h): the loop also sums each grain's
// rotational contact stiffness S_i and fills EngineState::inv_inertia_eff, and (time.translation =
// "stable", which needs the stable rotation) the translational one S^t_i into EngineState::inv_mass_eff;
// false compiles as before.
// Those kernels run the one-contact loop (Pair, PlateGrain), on one thread or in the team passes.
template <class Law, bool kStableRotation = false>
class ForceKernelImpl final : public ForceKernel {
 public:
  ForceKernelImpl(Law law, double dt, const PlateSurface& bottom, const PlateSurface& top, std::string name)
      : law_(law), dt_(dt), bottom_(bottom), top_(top), name_(std::move(name)), loop_(ChoosePairLoop()) {}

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
  void ComputeInTeam(EngineState& s) const override {
#pragma omp single
    TeamPrologue(s);
    TeamPasses<true>(s);
#pragma omp single
    TeamEpilogue<true>(s);
  }

 private:
  static constexpr int kH = Law::kHistorySize;
  static constexpr bool kTorque = Law::kHasTangential || Law::kHasRolling;
  static constexpr int kPlateSlots = PlateContactSlots::kSlots;
  static constexpr bool kNeedsVRel = Law::kHasTangential || Law::kHasDamping;
  static constexpr int kRowBlock = 64;    ///< rows per block of the threaded pair pass
  static constexpr int kPlateBlock = 16;  ///< near grains per block of the threaded plate pass

  /// One pair's contribution: force on i (the partner gets minus it) and the torques on i and j.
  struct PairOut {
    Eigen::Vector3d f, ti, tj;
    double si, sj;  // stable rotation only: rotational stiffness on i and on j, N m/rad
    double st;      // stable rotation only: translational stiffness of the contact (both grains), N/m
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
      po.st = out.trans_k;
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
      // every point of a plate's surface lies on the gap's side of its tips' level: a sphere clear of
      // that level by more than its radius (and a margin far above the round-off of the facet
      // distances) touches nothing on that plate, and ForEachNear would report nothing
      const double clear = plate == 0 ? xi.y() - surface.TipHeight(ps.base_y) : surface.TipHeight(ps.base_y) - xi.y();
      if (clear > ri * (1.0 + 1e-9)) continue;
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
        if constexpr (kStableRotation) {
          spin_[i] += out.spin_k_t * dist * dist + out.spin_k_r;
          trans_[i] += out.trans_k;
        }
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
    if (!kRecord && threads_ > 1) {
      TeamPrologue(s);
#pragma omp parallel num_threads(threads_)
      TeamPasses<kUpdate>(s);
      TeamEpilogue<kUpdate>(s);
      return;
    }
    Particles& p = s.particles;
    p.f.setZero();
    p.t.setZero();
    s.bottom.force.setZero();
    s.top.force.setZero();
    DissipationLedger ledger;
    double plate_power = 0.0;
    if constexpr (Law::kNeedsInertiaShare) CountShares(s);
    if constexpr (Law::kNeedsSpin) RollInertia(p);
    if constexpr (kStableRotation) {
      spin_.assign(static_cast<std::size_t>(p.size()), 0.0);
      trans_.assign(static_cast<std::size_t>(p.size()), 0.0);
    }
    if (kRecord || loop_ == PairLoop::kScalar || kStableRotation) {
      Serial<kRecord, kUpdate>(s, rec, ledger, plate_power);
    } else {
      SerialBatched<kUpdate>(s, ledger, plate_power);
    }
    if constexpr (kStableRotation) EffectiveSpinInertia(s);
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
          trans_[i] += po.st;
          trans_[j] += po.st;
        }
      }
      ledger += row;
    }
    SerialPlates<kRecord, kUpdate>(s, rec, ledger, plate_power);
  }

  template <bool kRecord, bool kUpdate>
  void SerialPlates(EngineState& s, StepRecord* rec, DissipationLedger& ledger, double& plate_power) const {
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

  // ---- batched pair loop (contact_batch.h) ----

  /// Adds contact k's dissipation to `l` in the scalar law's order (only the terms the law has).
  static void AddDissipation(DissipationLedger& l, const ContactBatch& b, int k) {
    if constexpr (Law::kHasDamping) l.normal_viscous += b.e_normal_viscous[k];
    if constexpr (Law::kHasTangential) {
      l.sliding += b.e_sliding[k];
      if constexpr (Law::kHasDamping) l.tangential_viscous += b.e_tangential_viscous[k];
    }
    if constexpr (Law::kHasRolling) {
      l.rolling_plastic += b.e_rolling_plastic[k];
      if constexpr (Law::RollingPartType::kDashpot) l.rolling_viscous += b.e_rolling_viscous[k];
    }
  }

  /// One thread: each contact is added to both grains as it comes, the dissipation per row (summed
  /// over the rows afterwards, as the threaded path does).
  struct SerialSink {
    Particles& p;
    DissipationLedger* row_ledger;
    void Row(int i) { row_ledger[i] = DissipationLedger{}; }
    void Listed(int, bool) {}
    void Contact(const ContactBatch& b, int k) {
      const int i = b.i[k], j = b.j[k];
      p.f(0, i) += b.fx[k];
      p.f(1, i) += b.fy[k];
      p.f(2, i) += b.fz[k];
      p.f(0, j) -= b.fx[k];
      p.f(1, j) -= b.fy[k];
      p.f(2, j) -= b.fz[k];
      if constexpr (kTorque) {
        p.t(0, i) += b.tix[k];
        p.t(1, i) += b.tiy[k];
        p.t(2, i) += b.tiz[k];
        p.t(0, j) += b.tjx[k];
        p.t(1, j) += b.tjy[k];
        p.t(2, j) += b.tjz[k];
      }
      AddDissipation(row_ledger[i], b, k);
    }
  };

  /// Threads: each contact into its slot, the dissipation into its row's ledger.
  struct SlotSink {
    double* sf;
    double* sti;
    double* stj;
    std::uint8_t* touch;
    DissipationLedger* row_ledger;
    void Row(int i) { row_ledger[i] = DissipationLedger{}; }
    void Listed(int slot, bool touching) { touch[slot] = touching ? 1 : 0; }
    void Contact(const ContactBatch& b, int k) {
      const int slot = b.slot[k];
      touch[slot] = 1;
      sf[3 * slot] = b.fx[k];
      sf[3 * slot + 1] = b.fy[k];
      sf[3 * slot + 2] = b.fz[k];
      if constexpr (kTorque) {
        sti[3 * slot] = b.tix[k];
        sti[3 * slot + 1] = b.tiy[k];
        sti[3 * slot + 2] = b.tiz[k];
        stj[3 * slot] = b.tjx[k];
        stj[3 * slot + 1] = b.tjy[k];
        stj[3 * slot + 2] = b.tjz[k];
      }
      AddDissipation(row_ledger[b.i[k]], b, k);
    }
  };

  /// Lane k's updated springs back to its history slot (kUpdate; the set-up pass keeps them).
  template <bool kUpdate>
  static void StoreHistory(double* hist, const ContactBatch& b, int k) {
    if constexpr (kUpdate && kH > 0) {
      double* h = hist + b.slot[k] * kH;
      if constexpr (Law::kHasTangential) {
        for (int q = 0; q < 3; ++q) h[Law::kTangentialOffset + q] = b.h[q][k];
      }
      if constexpr (Law::kHasRolling) {
        for (int q = 0; q < 3; ++q) h[Law::kRollingOffset + q] = b.h[3 + q][k];
      }
    }
  }

  /// Evaluates the gathered batch (pair lanes, or plate lanes if kPlate), stores the history (kUpdate)
  /// and hands each contact to the sink in order (sink.Contact, or sink.Plate).
  template <bool kUpdate, bool kPlate, class Sink>
  void Flush(double* hist, ContactBatch& b, Sink& sink) const {
#if defined(__x86_64__) && defined(__GNUC__)
    if (loop_ == PairLoop::kAvx2) {
      if constexpr (kPlate) EvaluatePlateBatchAvx2(law_, dt_, b); else EvaluateBatchAvx2(law_, dt_, b);
    } else {
      if constexpr (kPlate) EvaluatePlateBatchBaseline(law_, dt_, b); else EvaluateBatchBaseline(law_, dt_, b);
    }
#else
    if constexpr (kPlate) EvaluatePlateBatchBaseline(law_, dt_, b); else EvaluateBatchBaseline(law_, dt_, b);
#endif
    for (int k = 0; k < b.count; ++k) {
      StoreHistory<kUpdate>(hist, b, k);
      if constexpr (kPlate) {
        sink.Plate(b, k);
      } else {
        sink.Contact(b, k);
      }
    }
    b.count = 0;
  }

  /// The pairs of rows [begin, end): apart pairs clear their history, touching ones are gathered into
  /// `b` and reach sink.Contact in list order; sink.Row(i) at the start of each row, sink.Listed(slot,
  /// touching) for every listed pair. (Tried: writing every listed pair to the next lane and keeping only
  /// the touching ones, without a branch: 1.03x on the (0.5, 0.5) packing, 0.86x on (0.5, 0), where
  /// most listed pairs are apart.)
  template <bool kUpdate, class Sink>
  void Rows(const Particles& p, const PeriodicBox& box, const int* offsets, const int* partners, double* hist,
            int begin, int end, ContactBatch& b, Sink& sink) const {
    b.count = 0;
    const double* x = p.x.data();
    const double* v = p.v.data();
    const double* w = p.w.data();
    const double* r = p.r.data();
    for (int i = begin; i < end; ++i) {
      sink.Row(i);
      const double xi0 = x[3 * i], xi1 = x[3 * i + 1], xi2 = x[3 * i + 2];
      const double ri = r[i];
      for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
        const int j = partners[slot];
        const double dx = PeriodicBox::MinImage(x[3 * j] - xi0, box.lx);
        const double dy = x[3 * j + 1] - xi1;
        const double dz = PeriodicBox::MinImage(x[3 * j + 2] - xi2, box.lz);
        const double rj = r[j];
        const double rsum = ri + rj;
        const double dist2 = (dx * dx + dy * dy) + dz * dz;
        const bool touching = dist2 < rsum * rsum;
        sink.Listed(slot, touching);
        if (!touching) {
          if constexpr (kH > 0) {
            for (int q = 0; q < kH; ++q) hist[slot * kH + q] = 0.0;  // separated: history starts afresh
          }
          continue;
        }
        const int k = b.count++;
        b.slot[k] = slot;
        b.i[k] = i;
        b.j[k] = j;
        b.dx[k] = dx;
        b.dy[k] = dy;
        b.dz[k] = dz;
        b.dist2[k] = dist2;
        b.ri[k] = ri;
        b.rj[k] = rj;
        if constexpr (kNeedsVRel) {
          b.dvx[k] = v[3 * i] - v[3 * j];
          b.dvy[k] = v[3 * i + 1] - v[3 * j + 1];
          b.dvz[k] = v[3 * i + 2] - v[3 * j + 2];
        }
        if constexpr (kNeedsVRel || Law::kNeedsSpin) {
          b.wix[k] = w[3 * i];
          b.wiy[k] = w[3 * i + 1];
          b.wiz[k] = w[3 * i + 2];
          b.wjx[k] = w[3 * j];
          b.wjy[k] = w[3 * j + 1];
          b.wjz[k] = w[3 * j + 2];
        }
        if constexpr (Law::kHasDamping) {
          b.mi[k] = p.m[i];
          b.mj[k] = p.m[j];
        }
        if constexpr (Law::kNeedsSpin) {
          b.ii[k] = roll_inertia_[i];
          b.ij[k] = roll_inertia_[j];
        }
        if constexpr (Law::kNeedsInertiaShare) b.share[k] = std::min(share_[i], share_[j]);
        if constexpr (kH > 0) {
          const double* h = hist + slot * kH;
          if constexpr (Law::kHasTangential) {
            for (int q = 0; q < 3; ++q) b.h[q][k] = h[Law::kTangentialOffset + q];
          }
          if constexpr (Law::kHasRolling) {
            for (int q = 0; q < 3; ++q) b.h[3 + q][k] = h[Law::kRollingOffset + q];
          }
        }
        if (b.count == kBatchCap) Flush<kUpdate, false>(hist, b, sink);
      }
    }
    if (b.count > 0) Flush<kUpdate, false>(hist, b, sink);
  }

  // ---- batched plate contacts ----

  /// One thread: each plate contact is added to its grain and plate as it comes, the dissipation per grain.
  struct SerialPlateSink {
    EngineState& s;
    DissipationLedger* grain_ledger;
    double& plate_power;
    void Grain(int q) { grain_ledger[q] = DissipationLedger{}; }
    void Plate(const ContactBatch& b, int k) {
      const int q = b.i[k], i = s.near_plates[q];
      Particles& p = s.particles;
      p.f(0, i) += b.fx[k];
      p.f(1, i) += b.fy[k];
      p.f(2, i) += b.fz[k];
      if constexpr (kTorque) {
        p.t(0, i) += b.tix[k];
        p.t(1, i) += b.tiy[k];
        p.t(2, i) += b.tiz[k];
      }
      PlateState& ps = b.j[k] == 0 ? s.bottom : s.top;
      const Eigen::Vector3d f(b.fx[k], b.fy[k], b.fz[k]);
      ps.force -= f;
      plate_power += f.dot(ps.velocity);
      AddDissipation(grain_ledger[q], b, k);
    }
  };

  /// Threads: the grain's own force and torque at once, the plate's share stored per contact.
  struct SlotPlateSink {
    EngineState& s;
    int* count;
    std::int8_t* plate_id;
    double* plate_f;
    DissipationLedger* grain_ledger;
    void Grain(int q) {
      count[q] = 0;
      grain_ledger[q] = DissipationLedger{};
    }
    void Plate(const ContactBatch& b, int k) {
      const int q = b.i[k], i = s.near_plates[q];
      Particles& p = s.particles;
      p.f(0, i) += b.fx[k];
      p.f(1, i) += b.fy[k];
      p.f(2, i) += b.fz[k];
      if constexpr (kTorque) {
        p.t(0, i) += b.tix[k];
        p.t(1, i) += b.tiy[k];
        p.t(2, i) += b.tiz[k];
      }
      const int c = q * kPlateSlots + count[q]++;
      plate_id[c] = static_cast<std::int8_t>(b.j[k]);
      plate_f[3 * c] = b.fx[k];
      plate_f[3 * c + 1] = b.fy[k];
      plate_f[3 * c + 2] = b.fz[k];
      AddDissipation(grain_ledger[q], b, k);
    }
  };

  /// The plate contacts of near grains q in [q_begin, q_end): PlateGrain's slot bookkeeping, the law in
  /// batches. Plate lanes: i holds q, j the plate (0 bottom, 1 top), slot the history slot.
  template <bool kUpdate, class Sink>
  void PlateRows(EngineState& s, int q_begin, int q_end, ContactBatch& b, Sink& sink) const {
    Particles& p = s.particles;
    auto& slots = s.plate_slots;
    double* hist = slots.history.data();
    b.count = 0;
    for (int q = q_begin; q < q_end; ++q) {
      const int i = s.near_plates[q];
      sink.Grain(q);
      bool touched[kPlateSlots] = {false, false, false, false};
      const double ri = p.r[i];
      const Eigen::Vector3d xi = p.x.col(i);
      for (int plate = 0; plate < 2; ++plate) {
        const PlateSurface& surface = plate == 0 ? bottom_ : top_;
        const PlateState& ps = plate == 0 ? s.bottom : s.top;
        const double clear = plate == 0 ? xi.y() - surface.TipHeight(ps.base_y) : surface.TipHeight(ps.base_y) - xi.y();
        if (clear > ri * (1.0 + 1e-9)) continue;  // as in PlateGrain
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
              for (int k = 0; k < kH; ++k) hist[(i * kPlateSlots + slot) * kH + k] = 0.0;
            }
          }
          touched[slot] = true;
          const int k = b.count++;
          b.slot[k] = i * kPlateSlots + slot;
          b.i[k] = q;
          b.j[k] = plate;
          b.dx[k] = nrm.x();
          b.dy[k] = nrm.y();
          b.dz[k] = nrm.z();
          b.dist2[k] = dist;
          b.ri[k] = ri;
          b.dvx[k] = p.v(0, i);
          b.dvy[k] = p.v(1, i);
          b.dvz[k] = p.v(2, i);
          b.wix[k] = p.w(0, i);
          b.wiy[k] = p.w(1, i);
          b.wiz[k] = p.w(2, i);
          b.wjx[k] = ps.velocity.x();
          b.wjy[k] = ps.velocity.y();
          b.wjz[k] = ps.velocity.z();
          b.mi[k] = p.m[i];
          if constexpr (Law::kNeedsSpin) b.ii[k] = roll_inertia_[i];
          if constexpr (Law::kNeedsInertiaShare) b.share[k] = share_[i];
          if constexpr (kH > 0) {
            const double* h = hist + (i * kPlateSlots + slot) * kH;
            if constexpr (Law::kHasTangential) {
              for (int c = 0; c < 3; ++c) b.h[c][k] = h[Law::kTangentialOffset + c];
            }
            if constexpr (Law::kHasRolling) {
              for (int c = 0; c < 3; ++c) b.h[3 + c][k] = h[Law::kRollingOffset + c];
            }
          }
          if (b.count == kBatchCap) Flush<kUpdate, true>(hist, b, sink);
        });
      }
      for (int k = 0; k < kPlateSlots; ++k) {
        if (!touched[k]) slots.key[i * kPlateSlots + k] = -1;  // separated
      }
    }
    if (b.count > 0) Flush<kUpdate, true>(hist, b, sink);
  }

  void SizePlateScratch(int n_near) const {
    if (static_cast<int>(plate_count_.size()) < n_near) {
      plate_count_.resize(static_cast<std::size_t>(n_near));
      plate_ledger_.resize(static_cast<std::size_t>(n_near));
      plate_id_.resize(static_cast<std::size_t>(n_near) * kPlateSlots);
      plate_f_.resize(3, static_cast<Eigen::Index>(n_near) * kPlateSlots);
    }
  }

  template <bool kUpdate>
  void SerialBatched(EngineState& s, DissipationLedger& ledger, double& plate_power) const {
    Particles& p = s.particles;
    const int n = p.size();
    if (static_cast<int>(row_ledger_.size()) < n) row_ledger_.resize(static_cast<std::size_t>(n));
    ContactBatch batch;
    SerialSink sink{p, row_ledger_.data()};
    Rows<kUpdate>(p, s.box, s.list.offsets().data(), s.list.partners().data(), s.list.history().data(), 0, n,
                  batch, sink);
    for (int i = 0; i < n; ++i) ledger += row_ledger_[i];
    const int n_near = static_cast<int>(s.near_plates.size());
    SizePlateScratch(n_near);
    SerialPlateSink plates{s, plate_ledger_.data(), plate_power};
    PlateRows<kUpdate>(s, 0, n_near, batch, plates);
    for (int q = 0; q < n_near; ++q) ledger += plate_ledger_[q];
  }

  // The threaded evaluation in three parts, so that Engine::StepInTeam runs it inside the step's one
  // parallel region (ComputeInTeam) and Run inside a region of its own.
  // Part 1, one thread: plate forces zeroed, spin shares counted, scratch grown.
  void TeamPrologue(EngineState& s) const {
    const Particles& p = s.particles;
    const int n = p.size();
    s.bottom.force.setZero();
    s.top.force.setZero();
    if constexpr (Law::kNeedsInertiaShare) CountShares(s);
    if constexpr (Law::kNeedsSpin) roll_inertia_.resize(static_cast<std::size_t>(n));
    const int n_slots = s.list.offsets()[n];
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
      if constexpr (kStableRotation) slot_s_.resize(3 * static_cast<std::size_t>(cap));
    }
    if (static_cast<int>(row_ledger_.size()) < n) row_ledger_.resize(static_cast<std::size_t>(n));
    SizePlateScratch(n_near);
    if constexpr (kStableRotation) {
      spin_.resize(static_cast<std::size_t>(n));
      trans_.resize(static_cast<std::size_t>(n));
    }
  }

  // Part 2, every thread of the team: work-sharing loops only, each ending in a barrier. Contiguous
  // blocks (schedule(static)): grains are in cell order, so a thread's block is a region of the layer,
  // only rows at its edge read another thread's grains, and the thread that evaluates a grain's rows
  // also sums and (in Engine::StepInTeam) integrates it.
  template <bool kUpdate>
  void TeamPasses(EngineState& s) const {
    Particles& p = s.particles;
    const int n = p.size();
    const PeriodicBox box = s.box;
    const int* offsets = s.list.offsets().data();
    const int* partners = s.list.partners().data();
    const int* rev_offsets = s.list.reverse_offsets().data();
    const int* rev_slots = s.list.reverse_slots().data();
    double* hist = s.list.history().data();
    const int n_near = static_cast<int>(s.near_plates.size());
    double* sf = slot_f_.data();
    double* sti = slot_ti_.data();
    double* stj = slot_tj_.data();
    std::uint8_t* touch = touch_.data();
    DissipationLedger* row_ledger = row_ledger_.data();
    const int n_blocks = (n + kRowBlock - 1) / kRowBlock;
    const int n_plate_blocks = (n_near + kPlateBlock - 1) / kPlateBlock;
    if constexpr (Law::kNeedsSpin) {
#pragma omp for schedule(static)
      for (int i = 0; i < n; ++i) roll_inertia_[i] = p.inertia[i] + p.m[i] * p.r[i] * p.r[i];
    }
    [[maybe_unused]] double* ss = slot_s_.data();
    [[maybe_unused]] double* spin = spin_.data();
    [[maybe_unused]] double* trans = trans_.data();
    ContactBatch batch;
    if constexpr (kStableRotation) {
      // 1. every contact of the half list, into its slot: the one-contact loop, with the stiffness
      PairOut po;
#pragma omp for schedule(static)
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
            ss[3 * slot] = po.si;
            ss[3 * slot + 1] = po.sj;
            ss[3 * slot + 2] = po.st;
          }
        }
        row_ledger[i] = row;
      }
    } else {
      // 1. every contact of the half list, into its slot (blocks of kRowBlock rows, in batches)
      SlotSink sink{sf, sti, stj, touch, row_ledger};
#pragma omp for schedule(static)
      for (int blk = 0; blk < n_blocks; ++blk) {
        const int begin = blk * kRowBlock;
        Rows<kUpdate>(p, box, offsets, partners, hist, begin, std::min(n, begin + kRowBlock), batch, sink);
      }
    }
    // 2. each grain sums its contacts in the one-thread loop's order: as partner, then as row owner
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d f = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
      [[maybe_unused]] double sk = 0.0, tk = 0.0;
      for (int r = rev_offsets[k]; r < rev_offsets[k + 1]; ++r) {
        const int slot = rev_slots[r];
        if (!touch[slot]) continue;
        f -= Eigen::Map<const Eigen::Vector3d>(sf + 3 * slot);
        if constexpr (kTorque) t += Eigen::Map<const Eigen::Vector3d>(stj + 3 * slot);
        if constexpr (kStableRotation) {
          sk += ss[3 * slot + 1];
          tk += ss[3 * slot + 2];
        }
      }
      for (int slot = offsets[k]; slot < offsets[k + 1]; ++slot) {
        if (!touch[slot]) continue;
        f += Eigen::Map<const Eigen::Vector3d>(sf + 3 * slot);
        if constexpr (kTorque) t += Eigen::Map<const Eigen::Vector3d>(sti + 3 * slot);
        if constexpr (kStableRotation) {
          sk += ss[3 * slot];
          tk += ss[3 * slot + 2];
        }
      }
      p.f.col(k) = f;
      p.t.col(k) = t;  // zero for a law without torques
      if constexpr (kStableRotation) {
        spin[k] = sk;
        trans[k] = tk;
      }
    }
    // 3. plate contacts, each grain on its own (blocks of kPlateBlock near grains, in batches); the
    // plates' sums follow in grain order
    // (contiguous too: near_plates is in grain order, so a thread's plate grains are mostly its own)
    if constexpr (kStableRotation) {
#pragma omp for schedule(static)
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
    } else {
      SlotPlateSink plates{s, plate_count_.data(), plate_id_.data(), plate_f_.data(), plate_ledger_.data()};
#pragma omp for schedule(static)
      for (int blk = 0; blk < n_plate_blocks; ++blk) {
        const int begin = blk * kPlateBlock;
        PlateRows<kUpdate>(s, begin, std::min(n_near, begin + kPlateBlock), batch, plates);
      }
    }
  }

  // Part 3, one thread: dissipation and plate forces summed in grain order, as the one-thread loop does.
  template <bool kUpdate>
  void TeamEpilogue(EngineState& s) const {
    const int n = s.particles.size();
    const int n_near = static_cast<int>(s.near_plates.size());
    const DissipationLedger* row_ledger = row_ledger_.data();
    DissipationLedger ledger;
    double plate_power = 0.0;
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
    if constexpr (kStableRotation) EffectiveSpinInertia(s);
    if constexpr (kUpdate) {
      s.plate_work += plate_power * dt_;
      s.dissipation += ledger;
    }
  }

  // stable rotation: 1 / I_eff per grain from this evaluation's stiffness sums (spin_inertia.h), and
  // 1 / m_eff for the stable translation (Engine uses it only when the scene asks for it)
  void EffectiveSpinInertia(EngineState& s) const {
    const Particles& p = s.particles;
    s.inv_inertia_eff.resize(static_cast<std::size_t>(p.size()));
    s.inv_mass_eff.resize(static_cast<std::size_t>(p.size()));
    for (int i = 0; i < p.size(); ++i) {
      s.inv_inertia_eff[i] = InverseEffectiveSpinInertia(p.inertia[i], spin_[i], dt_);
      s.inv_mass_eff[i] = InverseEffectiveMass(p.m[i], trans_[i], dt_);
    }
  }

  void RollInertia(const Particles& p) const {
    const int n = p.size();
    roll_inertia_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) roll_inertia_[i] = p.inertia[i] + p.m[i] * p.r[i] * p.r[i];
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
  // rolling laws only: I + m r^2 per grain, this step
  mutable std::vector<double> roll_inertia_;
  PairLoop loop_ = PairLoop::kBaseline;  ///< the pair loop outside recording steps (contact_batch.h)
  // stable rotation only: rotational and translational stiffness per grain, and per slot (on i, on j,
  // translational) for the threaded path
  mutable std::vector<double> spin_, trans_, slot_s_;
};

}  // namespace gouge::dem
