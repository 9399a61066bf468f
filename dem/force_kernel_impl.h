// The force loop, one instantiation per contact law and per recording mode (sampling
// steps run a second instantiation of the same loop that also records). No allocation,
// no virtual call, no exception in the loop.
//
// Threads (OpenMP, EngineState-independent scratch kept in the kernel): with one thread the loop adds
// each pair's force to both grains as it goes. With T > 1 threads each thread owns a contiguous block
// of grains (cell order, so a region of the layer), runs the same loop over its own rows and adds each
// contact straight to both grains, except to grains that an earlier block's rows also reach: those
// contributions wait in the thread's list and are added by the grain's owner once every block is done,
// in thread order. Every grain then receives its contributions in the one-thread loop's order, so the
// forces, torques and therefore the trajectory are bit-identical for every thread count (TeamPasses).
// Dissipation is summed per row (per grain for plate contacts) and the partial sums are added in grain
// order, again the same for every thread count, carried from block to block (ChainLink). What one core
// writes each step and another reads costs a trip between the cores per cache line (a few hundred ns on a
// 2-core cloud host: bench/core_latency.cpp, run by bench/threads.sh): partners beyond a block are read from packed ghost copies their owner writes once per
// evaluation, and a block's contributions to grains it reaches first are summed per ghost, not queued per
// contact (SetGhosts, TeamTarget). Recording steps (rare)
// run the one-thread loop. The threaded evaluation is split in three parts (TeamPrologue, TeamPasses,
// TeamEpilogue) so that Engine::StepInTeam can run it inside the step's one parallel region (ComputeInTeam), with the
// per-grain loops in the same contiguous blocks as the engine's kicks.
//
// Batches (dem/contact/contact_batch.h): outside recording steps both paths walk the rows,
// gather the touching pairs into batches of kBatchCap lanes, evaluate geometry and law over a whole
// batch in one vectorised loop, and hand the results back in list order (Rows/Flush): the one-thread
// path adds them to the grains as it goes, the threaded path through its team target. The batch loop
// performs the scalar law's operations, so forces, torques, history and dissipation are bit for bit
// those of the one-contact loop (Pair), which the recording steps still run.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <atomic>
#include <climits>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "dem/contact/contact_batch.h"
#include "dem/contact/contact_law.h"
#include "dem/engine.h"
#include "dem/implicit_dashpot.h"
#include "dem/spin_inertia.h"
#include "dem/team_handshake.h"

namespace gouge::dem {

// kStableRotation (time.rotation = "stable", dem/spin_inertia.h): the loop also sums each grain's
// rotational contact stiffness S_i and fills EngineState::inv_inertia_eff, and (time.translation =
// "stable", which needs the stable rotation) the translational one S^t_i into EngineState::inv_mass_eff;
// false compiles the loop without those sums.
// Those kernels run the one-contact loop (Pair, PlateGrain), on one thread or in the team passes.
template <class Law, bool kStableRotation = false>
class ForceKernelImpl final : public ForceKernel {
 public:
  /// stable_translation (time.translation = "stable", stable-rotation kernels only): also sum each
  /// grain's translational stiffness and fill EngineState::inv_mass_eff; else neither is computed.
  ForceKernelImpl(Law law, double dt, const PlateSurface& bottom, const PlateSurface& top, std::string name,
                  bool stable_translation = false)
      : law_(law), dt_(dt), bottom_(bottom), top_(top), name_(std::move(name)),
        translation_(kStableRotation && stable_translation), loop_(ChoosePairLoop()),
        two_pass_rows_(ChoosePairScan(kH)) {}

  std::string LoopDescription() const override {
    if (kStableRotation) return "one-contact loop (the stable rotation's kernels run no batches)";
    if (loop_ == PairLoop::kScalar) return PairLoopName(loop_);
    std::string scan = two_pass_rows_ == 0 ? "two-pass scan"
                       : two_pass_rows_ == INT_MAX
                           ? "branch scan"
                           : "branch scan, two-pass from " + std::to_string(two_pass_rows_) + " rows per thread";
    return std::string(PairLoopName(loop_)) + ", " + scan;
  }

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
  std::string TeamProfile() const override {
    std::string out;
    for (std::size_t t = 0; t < busy_.size(); ++t) {
      const BusyTime& b = busy_[t];
      if (b.passes == 0) continue;
      char line[200];
      const double us = 1e6 / static_cast<double>(b.passes);
      std::snprintf(line, sizeof line,
                    "%sthread %zu: zero+copies %.1f, wait %.1f, rows %.1f, wait %.1f, additions %.1f",
                    out.empty() ? "" : "; ", t, us * b.phase[0], us * b.phase[1], us * b.phase[2],
                    us * b.phase[3], us * b.phase[4]);
      out += line;
    }
    // the copies the blocks read of each other's grains each step: what crosses between the cores
    if (!out.empty() && !ghost_grain_.empty()) out += "; ghost copies " + std::to_string(ghost_grain_.size());
    return out;
  }
  // Inside Engine::StepInTeam's region: one thread prepares, then (once the engine has ordered that
  // before the others) every thread runs the passes. No barrier after them: the last thread writes the
  // plates' forces and the ledger (TeamEpilogue), which nothing reads before the region ends (the
  // engine's kick loop, which follows, reads only each thread's own grains) or AwaitTeamSums returns.
  void PrepareTeam(EngineState& s, int team) const override { TeamPrologue(s, team); }
  void ComputeInTeam(EngineState& s) const override {
    TeamPasses<true>(s);
    if constexpr (Law::kImplicitDashpot) {
      // every block's torques (and the epilogue's ledger) complete before the one-thread solve,
      // which then ends in the single's barrier: the kicks that follow read the solved torques
#pragma omp barrier
#pragma omp single
      SolveDashpot(s);
    }
  }
  DashpotSolveStats DashpotStats() const override { return dashpot_.stats(); }
  void AwaitTeamSums(const EngineState&) const override {
    SpinUntil([&] { return sums_pass_.stamp.load(std::memory_order_acquire) == pass_; });
  }
  // The ghost copies of block t for the coming pass, written while thread 0 decides the rebuild and
  // prepares the passes (thread 1 waited for that with nothing to do, then wrote them on its way to its
  // rows: 3-9 us per step, cross-core stores into lines the reader holds). If the list stays, TeamPasses
  // does not write them again; a rebuild finds the ghosts anew and drops these (SetGhosts).
  std::int64_t EarlyGhostsTicket(const EngineState& s, int t) const override {
    if constexpr (kStableRotation) {
      return -1;
    } else {
      const bool current = GhostsCurrent(s) && t + 1 < static_cast<int>(ghost_begin_.size());
      return current ? pass_ + 1 : -1;  // the pass PrepareTeam starts next
    }
  }
  void FillEarlyGhosts(const EngineState& s, int t, std::int64_t ticket) const override {
    if constexpr (!kStableRotation) {
      if (ticket < 0) return;
      FillGhosts(s.particles, t, ticket);
      early_ghosts_[static_cast<std::size_t>(t)].pass = ticket;
    }
  }

 private:
  static constexpr int kH = Law::kHistorySize;
  static constexpr bool kTorque = Law::kHasTangential || Law::kHasRolling;
  static constexpr int kPlateSlots = PlateContactSlots::kSlots;
  static constexpr bool kNeedsVRel = Law::kHasTangential || Law::kHasDamping;
  // I + m r^2 per grain (roll_inertia_) enters only the rolling dashpot's coefficient (through i_eff):
  // a rolling spring without dashpot, the (0.5, 0) case, neither fills nor gathers it
  static constexpr bool kNeedsRollInertia = Law::RollingPartType::kDashpot;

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
      if (out.dashpot_asked > 0.0) {
        ++rec->dashpot_contacts;
        rec->dashpot_asked += out.dashpot_asked;
        rec->dashpot_applied += out.dashpot_applied;
      }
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

  /// The plate contacts of near grain q (grain near_plates[q]): adds to its force and torque, calls
  /// sink(plate, force_i) for each contact in order, adds the dissipation to `ledger`.
  template <bool kRecord, bool kUpdate, class Sink>
  void PlateGrain(EngineState& s, int q, DissipationLedger& ledger, StepRecord* rec, Sink&& sink) const {
    Particles& p = s.particles;
    auto& slots = s.plate_slots;
    const int i = s.near_plates[q];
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
          const std::int32_t sk = slots.key[q * kPlateSlots + k];
          if (sk == key) slot = k;
          if (sk < 0 && free_slot < 0 && !touched[k]) free_slot = k;
        }
        if (slot < 0) {
          slot = free_slot;
          if (slot < 0) return;  // more than kSlots simultaneous plate contacts: geometrically impossible
          slots.key[q * kPlateSlots + slot] = key;
          if constexpr (kH > 0) {
            for (int k = 0; k < kH; ++k) slots.history[(q * kPlateSlots + slot) * kH + k] = 0.0;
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
        double* h = slots.history.data() + (q * kPlateSlots + slot) * kH;
        const double energy = EvaluateOn<kRecord, kUpdate>(g, h, out, ledger);
        p.f.col(i) += out.force_i;
        if constexpr (kTorque) {
          p.t.col(i) += dist * nrm.cross(out.tangential) + out.moment_i;
        }
        if constexpr (kStableRotation) {
          spin_[i] += out.spin_k_t * dist * dist + out.spin_k_r;
          if (translation_) trans_[i] += out.trans_k;
        }
        sink(plate, out.force_i);
        Note<kRecord>(rec, out, energy, true);
        Append<kRecord>(rec, i, -1, plate == 0 ? PartnerKind::kBottomPlate : PartnerKind::kTopPlate, out,
                        xi + dist * nrm, dist * nrm);
      });
    }
    for (int k = 0; k < kPlateSlots; ++k) {
      if (!touched[k]) slots.key[q * kPlateSlots + k] = -1;  // separated
    }
  }

  template <bool kRecord, bool kUpdate>
  void Run(EngineState& s, StepRecord* rec) const {
    if (!kRecord && threads_ > 1) {
      TeamPrologue(s, threads_);
#pragma omp parallel num_threads(threads_)
      TeamPasses<kUpdate>(s);
      if constexpr (Law::kImplicitDashpot && kUpdate) SolveDashpot(s);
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
    if constexpr (kNeedsRollInertia) RollInertia(p);
    if constexpr (kStableRotation) {
      spin_.assign(static_cast<std::size_t>(p.size()), 0.0);
      if (translation_) trans_.assign(static_cast<std::size_t>(p.size()), 0.0);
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
    // the set-up evaluation (no update) keeps no records: the dashpot acts from the first step
    if constexpr (Law::kImplicitDashpot && kUpdate) SolveDashpot(s);
  }

  // time.rolling_dashpot = "implicit": the spin solve over this evaluation's records, after every other
  // torque (dem/implicit_dashpot.h); one thread, so the same for every thread count
  void SolveDashpot(EngineState& s) const {
    dashpot_.Solve(s, dt_, kH, Law::kDashpotRecordOffset,
                   kStableRotation ? s.inv_inertia_eff : s.particles.inv_inertia);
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
          if (translation_) {
            trans_[i] += po.st;
            trans_[j] += po.st;
          }
        }
      }
      ledger += row;
    }
    SerialPlates<kRecord, kUpdate>(s, rec, ledger, plate_power);
  }

  template <bool kRecord, bool kUpdate>
  void SerialPlates(EngineState& s, StepRecord* rec, DissipationLedger& ledger, double& plate_power) const {
    for (int q = 0; q < static_cast<int>(s.near_plates.size()); ++q) {
      DissipationLedger grain;
      PlateGrain<kRecord, kUpdate>(s, q, grain, rec, [&](int plate, const Eigen::Vector3d& f) {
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
      // the implicit dashpot's dissipation is booked by its solve
      if constexpr (Law::RollingPartType::kDashpot && !Law::kImplicitDashpot) l.rolling_viscous += b.e_rolling_viscous[k];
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

  /// A contribution the threaded passes add to a grain only once the grain's earlier contributors are
  /// done (TeamPasses): force, torque and (stable rotation) rotational and translational stiffness.
  struct DeferredForce {
    int grain;
    double f[3], t[3];
  };
  struct DeferredStiff : DeferredForce {
    double s, st;
  };
  using Deferred = std::conditional_t<kStableRotation, DeferredStiff, DeferredForce>;
  /// A sum carried through the team in block order (TeamPasses, step 4): each thread adds its own grains'
  /// terms to the previous block's link and stores its own, so the total is the one-thread loop's sum
  /// bit for bit, and no thread reads another's rows (one thread summing every row's ledger and every
  /// plate contact would pull the other block's lines across the cores each step).
  struct alignas(64) ChainLink {
    DissipationLedger ledger;
    Eigen::Vector3d bottom = Eigen::Vector3d::Zero(), top = Eigen::Vector3d::Zero();
    double power = 0.0;
    std::atomic<std::int64_t> stamp{-1};  ///< the pass (pass_) whose sums this link holds
  };
  /// One thread's deferred contributions, in the order they came (padded: threads push at once).
  struct alignas(64) DeferredList {
    std::vector<Deferred> items;
  };

  /// Where a thread's contributions go: straight into the grain when the grain is the thread's own and
  /// no earlier thread adds to it (its first row, NeighborList::first_row, is in this thread's block),
  /// else to the deferred list, which the grain's owner adds after the pass, thread by thread. Either
  /// way a grain receives its contributions in the one-thread loop's order, so every thread count gives
  /// its bits; and no thread writes another's grains during the pass (no cache line of forces is
  /// shared between two cores).
  /// A grain beyond the block whose first row is in the block (the block reaches it first: no earlier
  /// thread adds to it) gets its contributions summed in its ghost's accumulator (ghost_sum_), which
  /// its owner adds first: the one-thread sum's first terms, in their order, in one record per grain
  /// instead of one deferred item per contact.
  struct TeamTarget {
    Particles& p;
    double* spin;   // stable rotation only
    double* trans;  // stable rotation only
    const int* first_row;
    int begin, end;
    std::vector<Deferred>& later;
    const int* ghost_of;  // ghosts' accumulators (null: every contribution beyond the block is deferred)
    double* ghost_sum;
    /// sign +1: f as it is; -1: f taken from the grain (the partner's side of a pair)
    template <int kSign>
    [[gnu::always_inline]] void Add(int g, double fx, double fy, double fz, double tx, double ty, double tz,
                                    [[maybe_unused]] double sk, [[maybe_unused]] double st) {
      // (the first block, begin 0: no earlier thread, so no load of first_row)
      if (g < end && (begin == 0 || first_row[g] >= begin)) {
        if constexpr (kSign > 0) {
          p.f(0, g) += fx;
          p.f(1, g) += fy;
          p.f(2, g) += fz;
        } else {
          p.f(0, g) -= fx;
          p.f(1, g) -= fy;
          p.f(2, g) -= fz;
        }
        if constexpr (kTorque) {
          p.t(0, g) += tx;
          p.t(1, g) += ty;
          p.t(2, g) += tz;
        }
        if constexpr (kStableRotation) {
          spin[g] += sk;
          if (trans != nullptr) trans[g] += st;
        }
      } else if (!kStableRotation && ghost_sum != nullptr && first_row[g] >= begin) {
        // the grain's force starts at +0, and so does its accumulator: the same operations in order
        double* a = ghost_sum + kGhostSumStride * ghost_of[g];
        if constexpr (kSign > 0) {
          a[0] += fx;
          a[1] += fy;
          a[2] += fz;
        } else {
          a[0] -= fx;
          a[1] -= fy;
          a[2] -= fz;
        }
        a[3] += tx;
        a[4] += ty;
        a[5] += tz;
      } else if constexpr (kStableRotation) {
        // a - b and a + (-b) are the same IEEE operation, so the deferred sum keeps the bits
        Defer(Deferred{{g, {kSign * fx, kSign * fy, kSign * fz}, {tx, ty, tz}}, sk, st});
      } else {
        Defer(Deferred{g, {kSign * fx, kSign * fy, kSign * fz}, {tx, ty, tz}});
      }
    }
    // out of line: the rare case, kept out of the contact loop that Add is inlined into
    [[gnu::noinline]] void Defer(const Deferred& d) { later.push_back(d); }
  };

  /// Threads: each batched contact to its two grains through the team target, the dissipation per row.
  struct TeamSink {
    TeamTarget& to;
    DissipationLedger* row_ledger;
    void Row(int i) { row_ledger[i] = DissipationLedger{}; }
    void Listed(int, bool) {}
    [[gnu::always_inline]] void Contact(const ContactBatch& b, int k) {
      if constexpr (kTorque) {
        to.template Add<1>(b.i[k], b.fx[k], b.fy[k], b.fz[k], b.tix[k], b.tiy[k], b.tiz[k], 0.0, 0.0);
        to.template Add<-1>(b.j[k], b.fx[k], b.fy[k], b.fz[k], b.tjx[k], b.tjy[k], b.tjz[k], 0.0, 0.0);
      } else {
        to.template Add<1>(b.i[k], b.fx[k], b.fy[k], b.fz[k], 0.0, 0.0, 0.0, 0.0, 0.0);
        to.template Add<-1>(b.j[k], b.fx[k], b.fy[k], b.fz[k], 0.0, 0.0, 0.0, 0.0, 0.0);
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
      if constexpr (Law::kImplicitDashpot) {
        for (int q = 0; q < 4; ++q) h[Law::kDashpotRecordOffset + q] = b.dash[q][k];
      }
    }
  }

  /// Evaluates the gathered batch (pair lanes, or plate lanes if kPlate), stores the history (kUpdate)
  /// and hands each contact to the sink in order (sink.Contact, or sink.Plate).
  template <bool kUpdate, bool kPlate, class Sink>
  void Flush(double* hist, ContactBatch& b, Sink& sink) const {
#if defined(__x86_64__) && defined(__GNUC__)
    if (loop_ == PairLoop::kAvx512) {
      if constexpr (kPlate) EvaluatePlateBatchAvx512(law_, dt_, b); else EvaluateBatchAvx512(law_, dt_, b);
    } else if (loop_ == PairLoop::kAvx2) {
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

  /// Separation j - i of a listed pair (minimum image in x and z) and its squared length.
  struct PairSeparation {
    double dx, dy, dz, dist2;
  };
  static PairSeparation Separation(const double* xj, const PeriodicBox& box, const double* xi) {
    PairSeparation g;
    g.dx = PeriodicBox::MinImage(xj[0] - xi[0], box.lx);
    g.dy = xj[1] - xi[1];
    g.dz = PeriodicBox::MinImage(xj[2] - xi[2], box.lz);
    g.dist2 = (g.dx * g.dx + g.dy * g.dy) + g.dz * g.dz;
    return g;
  }
  /// Lane k of a pair batch: the pair's slot, names, separation and radii.
  static void SetPairLane(ContactBatch& b, int k, int slot, int i, int j, const PairSeparation& g, double ri,
                          double rj) {
    b.slot[k] = slot;
    b.i[k] = i;
    b.j[k] = j;
    b.dx[k] = g.dx;
    b.dy[k] = g.dy;
    b.dz[k] = g.dz;
    b.dist2[k] = g.dist2;
    b.ri[k] = ri;
    b.rj[k] = rj;
  }

  /// The pairs of rows [begin, end): apart pairs clear their history, touching ones are gathered into
  /// `b` and reach sink.Contact in list order; sink.Row(i) at the start of each row, sink.Listed(slot,
  /// touching) for every listed pair. The branch scan while those rows' grains fit the core's L2
  /// cache, the two-pass scan beyond (ChoosePairScan); both give the same numbers, bit for bit.
  /// kGhosts (threads, a block before the last): the position, velocity and spin of a partner beyond the
  /// block are read from its ghost copy (ghost_, SetGhosts, FillGhosts), not from the arrays its owner
  /// writes every step; same values, so the same bits.
  template <bool kUpdate, bool kGhosts = false, class Sink>
  void Rows(const Particles& p, const PeriodicBox& box, const int* offsets, const int* partners, double* hist,
            int begin, int end, ContactBatch& b, Sink& sink) const {
    if (end - begin >= two_pass_rows_) {
      Scan<kUpdate, true, kGhosts>(p, box, offsets, partners, hist, begin, end, b, sink);
    } else {
      Scan<kUpdate, false, kGhosts>(p, box, offsets, partners, hist, begin, end, b, sink);
    }
  }

  /// The scan of Rows. Branch scan (kTwoPass false): an apart pair clears its history at once, a
  /// touching one fills the next lane, inputs and all. Two-pass scan: every listed pair's slot, grains
  /// and geometry go to the next free lane and the lane count advances by `touching`, with no branch on
  /// it; the apart pairs' slots are noted and cleared later; once 64 pairs touch, the gather fetches the
  /// rest of their inputs (velocities, spins, masses, history) and the batch is evaluated. The branch on
  /// "touching" mispredicts for a third or more of the listed pairs and waits for the partner's
  /// position: a few cycles while the state sits in the L2 cache, but at 10,000 grains and more each
  /// mispredict waits for a load from farther out, one after the other; without the branch the loads
  /// of many rows are in flight at once. The two-pass scan pays the lanes' stores for every apart pair,
  /// which costs more than the mispredicts within the L2 (bench/README.md, bench/pair_scan.sh).
  template <bool kUpdate, bool kTwoPass, bool kGhosts, class Sink>
  void Scan(const Particles& p, const PeriodicBox& box, const int* offsets, const int* partners, double* hist,
            int begin, int end, ContactBatch& b, Sink& sink) const {
    b.count = 0;
    const double* x = p.x.data();
    const double* r = p.r.data();
    int apart[kBatchCap];  // two-pass: slots of apart pairs whose history is still to clear
    int n_apart = 0;
    for (int i = begin; i < end; ++i) {
      sink.Row(i);
      const double xi[3] = {x[3 * i], x[3 * i + 1], x[3 * i + 2]};
      const double ri = r[i];
      for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
        const int j = partners[slot];
        const PairSeparation g = Separation(PartnerData<kGhosts>(x, j, end, 0), box, xi);
        const double rj = r[j];
        const double rsum = ri + rj;
        const bool touching = g.dist2 < rsum * rsum;
        sink.Listed(slot, touching);
        if constexpr (kTwoPass) {
          const int k = b.count;  // < kBatchCap: a full batch is evaluated at once below
          SetPairLane(b, k, slot, i, j, g, ri, rj);
          b.count = k + static_cast<int>(touching);
          apart[n_apart] = slot;
          n_apart += static_cast<int>(!touching);
          if (b.count == kBatchCap) {
            GatherInputs<kGhosts>(p, hist, b, end);
            Flush<kUpdate, false>(hist, b, sink);
          }
          if (n_apart == kBatchCap) ClearHistory(hist, apart, n_apart);
        } else {
          if (!touching) {
            ClearSlot(hist, slot);  // separated: history starts afresh
            continue;
          }
          const int k = b.count++;
          SetPairLane(b, k, slot, i, j, g, ri, rj);
          GatherLane<kGhosts>(p, hist, b, k, end);
          if (b.count == kBatchCap) Flush<kUpdate, false>(hist, b, sink);
        }
      }
    }
    if constexpr (kTwoPass) {
      if (b.count > 0) GatherInputs<kGhosts>(p, hist, b, end);
    }
    if (b.count > 0) Flush<kUpdate, false>(hist, b, sink);
    if constexpr (kTwoPass) ClearHistory(hist, apart, n_apart);
  }

  /// Partner j's position (part 0), velocity (1) or spin (2): from grain arrays, or from its ghost copy
  /// if kGhosts and j lies beyond the block (rows [.., end)).
  template <bool kGhosts>
  const double* PartnerData(const double* array, int j, int end, int part) const {
    if constexpr (kGhosts) {
      if (j >= end) {
        double* c = ghost_.data() + kGhostStride * ghost_of_[j];
        if (part == 0) AwaitGhost(c);
        return c + 3 * part;
      }
    }
    return array + 3 * j;
  }

  /// The inputs of lane k of a pair batch besides its geometry (the branch scan's code, lane by lane).
  template <bool kGhosts>
  void GatherLane(const Particles& p, const double* hist, ContactBatch& b, int k, int end) const {
    const int i = b.i[k], j = b.j[k];
    const double* v = p.v.data();
    const double* w = p.w.data();
    if constexpr (kNeedsVRel) {
      const double* vj = PartnerData<kGhosts>(v, j, end, 1);
      b.dvx[k] = v[3 * i] - vj[0];
      b.dvy[k] = v[3 * i + 1] - vj[1];
      b.dvz[k] = v[3 * i + 2] - vj[2];
    }
    if constexpr (kNeedsVRel || Law::kNeedsSpin) {
      const double* wj = PartnerData<kGhosts>(w, j, end, 2);
      b.wix[k] = w[3 * i];
      b.wiy[k] = w[3 * i + 1];
      b.wiz[k] = w[3 * i + 2];
      b.wjx[k] = wj[0];
      b.wjy[k] = wj[1];
      b.wjz[k] = wj[2];
    }
    if constexpr (Law::kHasDamping) {
      b.mi[k] = p.m[i];
      b.mj[k] = p.m[j];
    }
    if constexpr (kNeedsRollInertia) {
      b.ii[k] = roll_inertia_[i];
      b.ij[k] = roll_inertia_[j];
    }
    if constexpr (Law::kNeedsInertiaShare) b.share[k] = std::min(share_[i], share_[j]);
    if constexpr (kH > 0) {
      const double* h = hist + b.slot[k] * kH;
      if constexpr (Law::kHasTangential) {
        for (int q = 0; q < 3; ++q) b.h[q][k] = h[Law::kTangentialOffset + q];
      }
      if constexpr (Law::kHasRolling) {
        for (int q = 0; q < 3; ++q) b.h[3 + q][k] = h[Law::kRollingOffset + q];
      }
    }
  }

  /// The two-pass scan's second pass: every address is known, so the loads of all lanes can be in
  /// flight at once.
  template <bool kGhosts>
  void GatherInputs(const Particles& p, const double* hist, ContactBatch& b, int end) const {
    for (int k = 0; k < b.count; ++k) GatherLane<kGhosts>(p, hist, b, k, end);
  }

  /// An apart pair: its history starts afresh the next time it touches.
  static void ClearSlot(double* hist, int slot) {
    if constexpr (kH > 0) {
      for (int q = 0; q < kH; ++q) hist[slot * kH + q] = 0.0;
    }
  }
  static void ClearHistory(double* hist, const int* slots, int& count) {
    for (int a = 0; a < count; ++a) ClearSlot(hist, slots[a]);
    count = 0;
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

  /// Every near grain (PlateRows' default choice).
  struct AllNearGrains {
    bool operator()(int) const { return true; }
  };

  /// The plate contacts of near grains q in [q_begin, q_end) whose grain `take` accepts: PlateGrain's
  /// slot bookkeeping, the law in batches. Plate lanes: i holds q, j the plate (0 bottom, 1 top), slot
  /// the history slot.
  template <bool kUpdate, class Sink, class Take = AllNearGrains>
  void PlateRows(EngineState& s, int q_begin, int q_end, ContactBatch& b, Sink& sink, Take take = {}) const {
    Particles& p = s.particles;
    auto& slots = s.plate_slots;
    double* hist = slots.history.data();
    b.count = 0;
    for (int q = q_begin; q < q_end; ++q) {
      if (kH > 0 && q + kPlatePrefetch < q_end) {
        // the slots' history a few grains ahead (3 lines per grain): at 40,000 grains its first load
        // was half of this loop's time (perf), the hardware prefetcher not following these reads of
        // one or two of each grain's lines between the plate geometry
        const double* ahead = hist + static_cast<std::ptrdiff_t>(q + kPlatePrefetch) * kPlateSlots * kH;
        for (int c = 0; c < kPlateSlots * kH; c += 8) __builtin_prefetch(ahead + c, 1, 3);
      }
      const int i = s.near_plates[q];
      if (!take(i)) continue;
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
            const std::int32_t sk = slots.key[q * kPlateSlots + k];
            if (sk == key) slot = k;
            if (sk < 0 && free_slot < 0 && !touched[k]) free_slot = k;
          }
          if (slot < 0) {
            slot = free_slot;
            if (slot < 0) return;  // more than kSlots simultaneous plate contacts: geometrically impossible
            slots.key[q * kPlateSlots + slot] = key;
            if constexpr (kH > 0) {
              for (int k = 0; k < kH; ++k) hist[(q * kPlateSlots + slot) * kH + k] = 0.0;
            }
          }
          touched[slot] = true;
          const int k = b.count++;
          b.slot[k] = q * kPlateSlots + slot;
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
          if constexpr (kNeedsRollInertia) b.ii[k] = roll_inertia_[i];
          if constexpr (Law::kNeedsInertiaShare) b.share[k] = share_[i];
          if constexpr (kH > 0) {
            const double* h = hist + (q * kPlateSlots + slot) * kH;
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
        if (!touched[k]) slots.key[q * kPlateSlots + k] = -1;  // separated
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
  void TeamPrologue(EngineState& s, int team) const {
    const int n = s.particles.size();
    s.bottom.force.setZero();
    s.top.force.setZero();
    if constexpr (Law::kNeedsInertiaShare) CountShares(s);
    if constexpr (kNeedsRollInertia) roll_inertia_.resize(static_cast<std::size_t>(n));
    // scratch, grown only (no allocation once the run has reached its size)
    if (static_cast<int>(row_ledger_.size()) < n) row_ledger_.resize(static_cast<std::size_t>(n));
    SizePlateScratch(static_cast<int>(s.near_plates.size()));
    if (static_cast<int>(deferred_.size()) < threads_) deferred_.resize(static_cast<std::size_t>(threads_));
    SizeChains(team);
    ++pass_;
    // The rows wait for each ghost copy on its own (AwaitGhost), not for a barrier. The zeroing pass
    // also writes I + m r^2 of own grains, which other blocks read as partners', but only in the first
    // pass after a rebuild (a re-sort changes it): then a barrier orders it before the rows.
    zero_barrier_ = kStableRotation || s.list.builds() != zero_barrier_build_;
    zero_barrier_build_ = s.list.builds();
    BalanceBlocks(team, s.list.builds());
    SetBlocks(s, team);
    if constexpr (!kStableRotation) SetGhosts(s);
    if constexpr (kStableRotation) {
      spin_.resize(static_cast<std::size_t>(n));
      if (translation_) trans_.resize(static_cast<std::size_t>(n));
      s.inv_inertia_eff.resize(static_cast<std::size_t>(n));
      if (translation_) s.inv_mass_eff.resize(static_cast<std::size_t>(n));
    }
  }

  /// The team's grain blocks (EngineState::team_blocks): contiguous rows, block k holding the share
  /// cut_[k+1] - cut_[k] of the list's slots.
  void SetBlocks(EngineState& s, int team) const {
    const int n = s.particles.size();
    const int* offsets = s.list.offsets().data();
    s.team_blocks.resize(static_cast<std::size_t>(team) + 1);
    s.team_blocks[0] = 0;
    for (int k = 1; k < team; ++k) {
      const auto target = static_cast<long long>(cut_[k] * offsets[n]);
      s.team_blocks[k] = static_cast<int>(std::lower_bound(offsets, offsets + n, target) - offsets);
    }
    s.team_blocks[team] = n;
  }

  /// The ghosts (and early_ghosts_) were found for this list and these blocks (SetGhosts).
  bool GhostsCurrent(const EngineState& s) const {
    return ghost_build_ == s.list.builds() && ghost_blocks_ == s.team_blocks &&
           static_cast<int>(ghost_of_.size()) == s.particles.size();
  }

  /// The grains that rows of an earlier block list as partners, each with a ghost copy of its position,
  /// velocity and spin (ghost_): its owner writes the copy once per evaluation (FillGhosts) and the
  /// earlier blocks read it instead of the owner's arrays. Those arrays are written every step (kicks,
  /// drift), so each partner read across blocks took their lines from the other core, three or more
  /// scattered lines per grain; the copies are packed, in their owner's order then the order the earlier
  /// rows first reach them, so the reads stream. Found anew whenever the list or the blocks changed.
  void SetGhosts(const EngineState& s) const {
    const int n = s.particles.size();
    if (GhostsCurrent(s)) return;
    ghost_build_ = s.list.builds();
    ghost_blocks_ = s.team_blocks;
    const int* offsets = s.list.offsets().data();
    const int* partners = s.list.partners().data();
    const int team = static_cast<int>(s.team_blocks.size()) - 1;
    ghost_of_.assign(static_cast<std::size_t>(n), -1);
    ghost_grain_.clear();
    for (int t = 0; t + 1 < team; ++t) {  // first reach, block by block
      const int end = s.team_blocks[t + 1];
      for (int i = s.team_blocks[t]; i < end; ++i) {
        for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
          const int j = partners[slot];
          if (j >= end && ghost_of_[j] < 0) {
            ghost_of_[j] = 0;
            ghost_grain_.push_back(j);
          }
        }
      }
    }
    // grouped by owner, first reach kept within each (a stable sort on the owner block)
    auto owner = [&](int g) {
      const auto& cuts = s.team_blocks;
      return static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), g) - cuts.begin()) - 1;
    };
    std::stable_sort(ghost_grain_.begin(), ghost_grain_.end(), [&](int a, int b) { return owner(a) < owner(b); });
    ghost_begin_.assign(static_cast<std::size_t>(team) + 1, 0);
    for (int k = 0; k < static_cast<int>(ghost_grain_.size()); ++k) {
      ghost_of_[ghost_grain_[k]] = k;
      ++ghost_begin_[owner(ghost_grain_[k]) + 1];
    }
    for (int t = 0; t < team; ++t) ghost_begin_[t + 1] += ghost_begin_[t];
    ghost_.assign(ghost_grain_.size() * kGhostStride, -1.0);  // stamps of no pass
    ghost_sum_.assign(ghost_grain_.size() * kGhostSumStride, 0.0);
    early_ghosts_.assign(static_cast<std::size_t>(team), EarlyGhosts{});  // none written for these ghosts
  }

  /// The ghost copies of block t's grains, from this step's positions, velocities and spins, stamped
  /// with `pass`.
  void FillGhosts(const Particles& p, int t, std::int64_t pass) const {
    if (t + 1 >= static_cast<int>(ghost_begin_.size())) return;
    const double* x = p.x.data();
    const double* v = p.v.data();
    const double* w = p.w.data();
    // the readers hold these lines: ask for all of them at once, so that their invalidations overlap
    const char* at = reinterpret_cast<const char*>(ghost_.data() + kGhostStride * ghost_begin_[t]);
    const char* stop = reinterpret_cast<const char*>(ghost_.data() + kGhostStride * ghost_begin_[t + 1]);
    for (; at < stop; at += 64) __builtin_prefetch(at, 1, 3);
    for (int k = ghost_begin_[t]; k < ghost_begin_[t + 1]; ++k) {
      const int g = ghost_grain_[k];
      double* c = ghost_.data() + kGhostStride * k;
      for (int q = 0; q < 3; ++q) {
        c[q] = x[3 * g + q];
        c[3 + q] = v[3 * g + q];
        c[6 + q] = w[3 * g + q];
      }
      std::atomic_ref<double>(c[kGhostStamp]).store(static_cast<double>(pass), std::memory_order_release);
    }
  }

  /// A reader's wait for ghost copy `c` of this pass (FillGhosts stamps each copy once written, so the
  /// rows start without a barrier and wait only for a copy not yet there).
  void AwaitGhost(double* c) const {
    const double want = static_cast<double>(pass_);
    std::atomic_ref<double> stamp(c[kGhostStamp]);
    SpinUntil([&] { return stamp.load(std::memory_order_acquire) == want; });
  }

  /// Owner t adds the first reacher's sums to its ghosts' grains (whose force is still +0 here: all their
  /// own block's contributions are deferred) and zeroes the sums for the next pass.
  void AddGhostSums(Particles& p, int t) const {
    if (t + 1 >= static_cast<int>(ghost_begin_.size())) return;
    double* sums = ghost_sum_.data();
    const int k_begin = ghost_begin_[t], k_end = ghost_begin_[t + 1];
    // every line of the records at once (the first reacher's core wrote them: each load waits a round
    // trip, so they must overlap); one address per 8 records of 48 bytes would leave 5 of 6 lines out
    const char* at = reinterpret_cast<const char*>(sums + kGhostSumStride * k_begin);
    const char* stop = reinterpret_cast<const char*>(sums + kGhostSumStride * k_end);
    for (; at < stop; at += 64) __builtin_prefetch(at, 1, 3);
    for (int k = k_begin; k < k_end; ++k) {
      const int g = ghost_grain_[k];
      double* a = sums + kGhostSumStride * k;
      for (int c = 0; c < 3; ++c) {
        p.f(c, g) += a[c];
        if constexpr (kTorque) p.t(c, g) += a[3 + c];
      }
      for (int c = 0; c < kGhostSumStride; ++c) a[c] = 0.0;
    }
  }

  /// Block t's rows read the ghost copies of later blocks' grains and add to their sums (which the
  /// owners zeroed after reading them): all of those lines asked for at the start.
  void PrefetchGhosts(int t) const {
    if (t + 2 > static_cast<int>(ghost_begin_.size()) - 1) return;  // the last block reads none
    const char* at = reinterpret_cast<const char*>(ghost_.data() + kGhostStride * ghost_begin_[t + 1]);
    const char* stop = reinterpret_cast<const char*>(ghost_.data() + ghost_.size());
    for (; at < stop; at += 64) __builtin_prefetch(at, 0, 3);
    at = reinterpret_cast<const char*>(ghost_sum_.data() + kGhostSumStride * ghost_begin_[t + 1]);
    stop = reinterpret_cast<const char*>(ghost_sum_.data() + ghost_sum_.size());
    for (; at < stop; at += 64) __builtin_prefetch(at, 1, 3);
  }

  /// At each neighbour rebuild, moves the block cuts so that each thread's share of the slots follows
  /// its speed since the last one (share / busy time), half way. Equal shares of the slots left the
  /// second of two threads 1.2x the work of the first (it adds most deferred contributions), equal
  /// numbers of grains the first 1.3x (the pairs across a block boundary, the periodic one included,
  /// sit in the lower block's rows); and a core of a shared machine can be slower than the other. Only
  /// at rebuilds: a grain that changes owner moves its data to the other core's cache, which a
  /// re-sort does anyway (moving the cuts at every step cost more than the imbalance it removed).
  /// Any cut gives the same bits (TeamPasses), so the balance changes only the time. The busy time is
  /// the work before the rows link (zeroing, ghost copies, rows): the owners' additions after it
  /// wait for the earlier blocks' rows anyway, so equal rows times make the shortest step (with the
  /// work after it counted too, the last block, which adds most, got fewer rows and waited for the
  /// first: 2 threads, 33 us of a 165 us step).
  void BalanceBlocks(int team, std::int64_t builds) const {
    if (static_cast<int>(cut_.size()) != team + 1 || static_cast<int>(busy_.size()) < team) {
      cut_.resize(static_cast<std::size_t>(team) + 1);
      for (int k = 0; k <= team; ++k) cut_[k] = static_cast<double>(k) / team;
      busy_.assign(static_cast<std::size_t>(std::max(team, 1)), BusyTime{});
      balanced_at_build_ = builds;
      return;
    }
    if (builds == balanced_at_build_) return;
    balanced_at_build_ = builds;
    double speed_sum = 0.0;
    std::vector<double>& speed = speed_scratch_;
    speed.resize(static_cast<std::size_t>(team));
    for (int k = 0; k < team; ++k) {
      const double share = cut_[k + 1] - cut_[k];
      if (!(busy_[k].seconds > 0.0)) return;  // no threaded evaluation since the last rebuild
      speed[k] = share / busy_[k].seconds;
      speed_sum += speed[k];
    }
    const double floor = 0.1 / team;  // no block shrinks to nothing on one slow measurement
    double at = 0.0;
    for (int k = 0; k < team; ++k) {
      const double share = cut_[k + 1] - cut_[k];
      const double want = std::max(floor, 0.5 * share + 0.5 * speed[k] / speed_sum);
      cut_[k] = at;
      at += want;
    }
    for (int k = 1; k < team; ++k) cut_[k] /= at;
    cut_[team] = 1.0;
    for (BusyTime& b : busy_) b.seconds = 0.0;
  }

  // Part 2, every thread of the team. Each thread owns a contiguous block of grains (they are in cell
  // order, so a block is a region of the layer, EngineState::team_blocks), evaluates the rows of its
  // block and adds each contact straight to its two grains, except to grains of another block or grains
  // an earlier block also reaches (first_row below the block): those contributions wait in the thread's
  // deferred list until the thread's rows are done, then each owner adds them in thread order.
  // Every grain thus sums its contacts exactly as the one-thread loop does (bit-identical for any thread
  // count) with no per-slot arrays, and a team of one runs the one-thread loop itself. A barrier only
  // after the zeroing in the first pass after a rebuild (zero_barrier_); the ghost copies are awaited
  // one by one (AwaitGhost); the sums over all grains go from thread to thread (ChainLink), and the
  // earlier blocks' rows are awaited through them.
  template <bool kUpdate>
  void TeamPasses(EngineState& s) const {
    Particles& p = s.particles;
#ifdef _OPENMP
    const int team = omp_get_num_threads(), t = omp_get_thread_num();
#else
    const int team = 1, t = 0;
#endif
    if (static_cast<int>(s.team_blocks.size()) != team + 1) {  // a team of another size than the prologue's
#pragma omp barrier
#pragma omp single
      {
        SizeChains(team);
        BalanceBlocks(team, s.list.builds());
        SetBlocks(s, team);
        if constexpr (!kStableRotation) SetGhosts(s);
        zero_barrier_ = true;
      }
    }
    const int begin = s.team_blocks[t], end = s.team_blocks[t + 1];
    using Clock = std::chrono::steady_clock;  // each thread's busy time, for BalanceBlocks
    const auto t_zero = Clock::now();
    [[maybe_unused]] double* spin = spin_.data();
    [[maybe_unused]] double* trans = translation_ ? trans_.data() : nullptr;
    // 0. own grains: forces zeroed, I + m r^2 for the rolling laws
    for (int i = begin; i < end; ++i) {
      p.f.col(i).setZero();
      p.t.col(i).setZero();
      if constexpr (kNeedsRollInertia) {
        // stored only when it changed (after a re-sort): a store would take the line from the other
        // cores, which read it as a partner's, every step although the value stays the same
        const double inertia = p.inertia[i] + p.m[i] * p.r[i] * p.r[i];
        if (roll_inertia_[i] != inertia) roll_inertia_[i] = inertia;
      }
      if constexpr (kStableRotation) {
        spin[i] = 0.0;
        if (trans != nullptr) trans[i] = 0.0;
      }
    }
    if constexpr (!kStableRotation) {  // unless written early for this pass (FillEarlyGhosts)
      if (early_ghosts_[static_cast<std::size_t>(t)].pass != pass_) {
        FillGhosts(p, t, pass_);
      }
    }
    const auto t_zeroed = Clock::now();
    if (zero_barrier_) {
#pragma omp barrier
    }
    const auto t_rows = Clock::now();
    // 1. own rows (the ghost copies they will read asked for at once: their loads overlap, instead of
    // each waiting for the other core in turn as the rows reach them)
    if constexpr (!kStableRotation) PrefetchGhosts(t);
    const PeriodicBox box = s.box;
    const int* offsets = s.list.offsets().data();
    const int* partners = s.list.partners().data();
    double* hist = s.list.history().data();
    DissipationLedger* row_ledger = row_ledger_.data();
    std::vector<Deferred>& later = deferred_[static_cast<std::size_t>(t)].items;
    later.clear();
    TeamTarget to{p, spin, trans, s.list.first_row().data(), begin, end, later,
                  kStableRotation ? nullptr : ghost_of_.data(), kStableRotation ? nullptr : ghost_sum_.data()};
    ContactBatch batch;
    if constexpr (kStableRotation) {
      // the one-contact loop, with the stiffness
      PairOut po;
      for (int i = begin; i < end; ++i) {
        const Eigen::Vector3d xi = p.x.col(i);
        const double ri = p.r[i];
        DissipationLedger row;
        for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
          const int j = partners[slot];
          if (!Pair<false, kUpdate>(p, box, i, xi, ri, j, hist + slot * kH, po, row, nullptr)) continue;
          to.template Add<1>(i, po.f.x(), po.f.y(), po.f.z(), po.ti.x(), po.ti.y(), po.ti.z(), po.si, po.st);
          to.template Add<-1>(j, po.f.x(), po.f.y(), po.f.z(), po.tj.x(), po.tj.y(), po.tj.z(), po.sj, po.st);
        }
        row_ledger[i] = row;
      }
    } else {
      TeamSink sink{to, row_ledger};
      if (t + 1 < team) {
        Rows<kUpdate, true>(p, box, offsets, partners, hist, begin, end, batch, sink);
      } else {
        Rows<kUpdate>(p, box, offsets, partners, hist, begin, end, batch, sink);
      }
    }
    // plate contacts of own grains that no earlier block reaches: their pair contributions are all in,
    // so the plates' come next, before the barrier (the rest after it, step 3)
    const std::vector<int>& near = s.near_plates;
    const int q_begin = static_cast<int>(std::lower_bound(near.begin(), near.end(), begin) - near.begin());
    const int q_end = static_cast<int>(std::lower_bound(near.begin(), near.end(), end) - near.begin());
    const int* first_row = s.list.first_row().data();
    SlotPlateSink plates{s, plate_count_.data(), plate_id_.data(), plate_f_.data(), plate_ledger_.data()};
    if constexpr (!kStableRotation) {
      PlateRows<kUpdate>(s, q_begin, q_end, batch, plates, [&](int g) { return first_row[g] >= begin; });
    }
    const auto t_rows_done = Clock::now();
    // the rows' dissipation summed in grain order, carried from block to block (ChainLink). A link is
    // stored once its block's rows are done and the previous link was there, so a thread that has the
    // previous link knows every earlier block's rows done: their ghost sums and deferred lists, all it
    // reads below, are complete. No barrier: it made each thread wait for the later blocks' rows too,
    // which nothing needs (a later block's rows reach no grain of an earlier one), and cost the last
    // thread a round trip more between the cores than the link alone.
    const std::int64_t pass = pass_;
    {
      ChainLink& rows_link = chain_[static_cast<std::size_t>(t)];
      rows_link.ledger = t == 0 ? DissipationLedger{} : Await(chain_[static_cast<std::size_t>(t) - 1], pass).ledger;
      for (int i = begin; i < end; ++i) rows_link.ledger += row_ledger[i];
      rows_link.stamp.store(pass, std::memory_order_release);
    }
    const auto t_after = Clock::now();
    // 2. the contributions of earlier blocks to own grains: first the sums of the block that reaches each
    // first (then zeroed for the next pass), then the deferred ones, thread by thread in order
    if constexpr (!kStableRotation) AddGhostSums(p, t);
    for (int u = 0; u <= t && t > 0; ++u) {
      for (const Deferred& d : deferred_[static_cast<std::size_t>(u)].items) {
        const int g = d.grain;
        if (g < begin || g >= end) continue;
        p.f(0, g) += d.f[0];
        p.f(1, g) += d.f[1];
        p.f(2, g) += d.f[2];
        if constexpr (kTorque) {
          p.t(0, g) += d.t[0];
          p.t(1, g) += d.t[1];
          p.t(2, g) += d.t[2];
        }
        if constexpr (kStableRotation) {
          spin[g] += d.s;
          if (trans != nullptr) trans[g] += d.st;
        }
      }
    }
    // 3. plate contacts of own grains (near_plates is in grain order), each grain on its own, those of
    // grains an earlier block reaches now; the plates' sums follow in grain order (step 4)
    if constexpr (kStableRotation) {
      for (int q = q_begin; q < q_end; ++q) {
        int count = 0;
        DissipationLedger grain;
        PlateGrain<false, kUpdate>(s, q, grain, nullptr, [&](int plate, const Eigen::Vector3d& f) {
          plate_id_[q * kPlateSlots + count] = static_cast<std::int8_t>(plate);
          plate_f_.col(q * kPlateSlots + count) = f;
          ++count;
        });
        plate_count_[q] = count;
        plate_ledger_[q] = grain;
      }
      for (int i = begin; i < end; ++i) {
        s.inv_inertia_eff[i] = InverseEffectiveSpinInertia(p.inertia[i], spin[i], dt_);
        if (trans != nullptr) s.inv_mass_eff[i] = InverseEffectiveMass(p.m[i], trans[i], dt_);
      }
    } else {
      PlateRows<kUpdate>(s, q_begin, q_end, batch, plates, [&](int g) { return first_row[g] < begin; });
    }
    // 4. the plate contacts' forces, power and dissipation summed in grain order after all rows'
    // dissipation, as the one-thread loop adds them, carried from block to block (ChainLink)
    ChainLink& plate_link = chain_[static_cast<std::size_t>(team + t)];
    {
      const ChainLink& before = Await(chain_[static_cast<std::size_t>(t == 0 ? team - 1 : team + t - 1)], pass);
      plate_link.ledger = before.ledger;
      plate_link.bottom = t == 0 ? Eigen::Vector3d::Zero() : before.bottom;
      plate_link.top = t == 0 ? Eigen::Vector3d::Zero() : before.top;
      plate_link.power = t == 0 ? 0.0 : before.power;
    }
    for (int q = q_begin; q < q_end; ++q) {
      for (int c = 0; c < plate_count_[q]; ++c) {
        const bool bottom = plate_id_[q * kPlateSlots + c] == 0;
        const Eigen::Vector3d f = plate_f_.col(q * kPlateSlots + c);
        (bottom ? plate_link.bottom : plate_link.top) -= f;
        plate_link.power += f.dot(bottom ? s.bottom.velocity : s.top.velocity);
      }
      plate_link.ledger += plate_ledger_[q];
    }
    plate_link.stamp.store(pass, std::memory_order_release);
    if (t == team - 1) {
      TeamEpilogue<kUpdate>(s, plate_link);
      sums_pass_.stamp.store(pass, std::memory_order_release);
    }
    if (t < static_cast<int>(busy_.size())) {
      BusyTime& b = busy_[t];
      b.seconds += std::chrono::duration<double>((t_zeroed - t_zero) + (t_rows_done - t_rows)).count();
      const Clock::time_point marks[6] = {t_zero, t_zeroed, t_rows, t_rows_done, t_after, Clock::now()};
      for (int k = 0; k < 5; ++k) b.phase[k] += std::chrono::duration<double>(marks[k + 1] - marks[k]).count();
      ++b.passes;
    }
  }

  // Part 3, the last thread once it closed the chains: the plates' forces (zeroed by the prologue, so
  // the chain's sums from zero are the one-thread loop's), their work and the step's dissipation.
  template <bool kUpdate>
  void TeamEpilogue(EngineState& s, const ChainLink& sums) const {
    s.bottom.force = sums.bottom;
    s.top.force = sums.top;
    if constexpr (kUpdate) {
      s.plate_work += sums.power * dt_;
      s.dissipation += sums.ledger;
    }
  }

  /// The previous block's link of this pass, once its thread has stored it (a spin on its stamp that
  /// yields the core after a while: on a loaded machine the thread waited for may need it).
  static const ChainLink& Await(const ChainLink& link, std::int64_t pass) {
    SpinUntil([&] { return link.stamp.load(std::memory_order_acquire) == pass; });
    return link;
  }
  /// Two links per thread (rows, plates), kept between passes (their stamps tell the passes apart).
  void SizeChains(int team) const {
    if (chain_size_ >= 2 * team) return;
    chain_size_ = 2 * team;
    chain_ = std::make_unique<ChainLink[]>(static_cast<std::size_t>(chain_size_));
  }

  // stable rotation: 1 / I_eff per grain from this evaluation's stiffness sums (spin_inertia.h), and
  // 1 / m_eff for the stable translation (Engine uses it only when the scene asks for it)
  void EffectiveSpinInertia(EngineState& s) const {
    const Particles& p = s.particles;
    s.inv_inertia_eff.resize(static_cast<std::size_t>(p.size()));
    if (translation_) s.inv_mass_eff.resize(static_cast<std::size_t>(p.size()));
    for (int i = 0; i < p.size(); ++i) {
      s.inv_inertia_eff[i] = InverseEffectiveSpinInertia(p.inertia[i], spin_[i], dt_);
      if (translation_) s.inv_mass_eff[i] = InverseEffectiveMass(p.m[i], trans_[i], dt_);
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
  bool translation_ = false;  ///< time.translation = "stable": translational stiffness sums and 1 / m_eff
  int threads_ = 1;
  // scratch of the threaded path (per thread, per row, per grain near a plate)
  mutable std::vector<DeferredList> deferred_;
  mutable ImplicitDashpotSolver dashpot_;  // time.rolling_dashpot = "implicit" only (else never used)
  struct alignas(64) BusyTime {
    double seconds = 0.0;  ///< work before the rows link since the last rebalance
    /// since the team was formed (TeamProfile): zeroing and ghost copies, wait, rows, wait, additions
    double phase[5] = {};
    std::int64_t passes = 0;
  };
  mutable std::vector<BusyTime> busy_;           // each thread's busy time since the last rebalance
  mutable std::int64_t balanced_at_build_ = -1;  // the list build the cuts were last moved at
  mutable std::vector<double> cut_, speed_scratch_;  // block cuts, fractions of the slots (BalanceBlocks)
  // ghost copies for the threaded passes (SetGhosts): per grain its copy's index or -1; the copied
  // grains, grouped by owner block (ghost_begin_); position, velocity, spin per copy; what they were set for
  // and the first reacher's sums of force and torque per ghost (TeamTarget)
  // a ghost copy: position, velocity, spin, and the pass that wrote it (at kGhostStamp)
  static constexpr int kGhostStride = 10, kGhostSumStride = 6, kGhostStamp = 9;
  mutable std::vector<int> ghost_of_, ghost_grain_, ghost_begin_, ghost_blocks_;
  mutable std::vector<double> ghost_, ghost_sum_;
  mutable std::int64_t ghost_build_ = -1;
  // Per block, the pass its ghost copies were written early for (FillEarlyGhosts). Entry t is written
  // and read by thread t only; SetGhosts resets them all while the other threads wait (handshake or
  // barrier), so no atomics; padded, since the threads write theirs each step.
  struct alignas(64) EarlyGhosts {
    std::int64_t pass = -1;
  };
  mutable std::vector<EarlyGhosts> early_ghosts_;
  mutable std::unique_ptr<ChainLink[]> chain_;  // [0, team): rows' dissipation; [team, 2 team): plates
  mutable int chain_size_ = 0;
  mutable std::int64_t pass_ = 0;  // threaded evaluations so far (stamps the links)
  // the pass whose plate sums and ledger TeamEpilogue has written (AwaitTeamSums); its own line
  struct alignas(64) SumsStamp {
    std::atomic<std::int64_t> stamp{-1};
  };
  mutable SumsStamp sums_pass_;
  mutable bool zero_barrier_ = true;            // this pass: a barrier between zeroing and rows
  mutable std::int64_t zero_barrier_build_ = -1;  // the list build of the last pass (TeamPrologue)
  mutable Eigen::Matrix3Xd plate_f_;
  mutable std::vector<DissipationLedger> row_ledger_, plate_ledger_;
  mutable std::vector<int> plate_count_;
  mutable std::vector<std::int8_t> plate_id_;
  // stable rolling dashpot only: touching contacts and spin-inertia share per grain
  mutable std::vector<int> contacts_;
  mutable std::vector<double> share_;
  // rolling dashpot laws only (kNeedsRollInertia): I + m r^2 per grain, this step
  mutable std::vector<double> roll_inertia_;
  PairLoop loop_ = PairLoop::kBaseline;  ///< the pair loop outside recording steps (contact_batch.h)
  static constexpr int kPlatePrefetch = 8;  ///< near grains ahead whose plate history PlateRows prefetches
  int two_pass_rows_ = 0;  ///< rows from which a thread's pair scan is the two-pass one (ChoosePairScan)
  // stable rotation only: rotational and translational stiffness per grain
  mutable std::vector<double> spin_, trans_;
};

}  // namespace gouge::dem
