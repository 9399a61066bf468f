#include "dem/engine.h"
#include "dem/run_failure.h"

#include "dem/contact/contact_batch.h"
#include "dem/threads.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace gouge::dem {

Engine::Engine(const Scene& scene, Particles grains, double bottom_base_y, double top_base_y)
    : Engine(scene, std::move(grains), bottom_base_y, top_base_y, MakeForceKernel) {}

Engine::Engine(const Scene& scene, Particles grains, double bottom_base_y, double top_base_y,
               const KernelFactory& make_kernel)
    : scene_(scene),
      bottom_surface_(scene.roughness, scene.lx, scene.tooth_width, scene.tooth_height, true),
      top_surface_(scene.roughness, scene.lx, scene.tooth_width, scene.tooth_height, false),
      kernel_(make_kernel(scene, bottom_surface_, top_surface_)) {
  set_threads(Threads());
  state_.particles = std::move(grains);
  state_.box = PeriodicBox{scene.lx, scene.lz};
  state_.bottom.base_y = bottom_base_y;
  state_.top.base_y = top_base_y;
  state_.plate_slots.Resize(0, kernel_->HistorySize());  // the near grains are found by the first build
  Initialise();
}

Engine::Engine(const Scene& scene, EngineState state) : Engine(scene, std::move(state), MakeForceKernel) {}

Engine::Engine(const Scene& scene, EngineState state, const KernelFactory& make_kernel)
    : scene_(scene),
      bottom_surface_(scene.roughness, scene.lx, scene.tooth_width, scene.tooth_height, true),
      top_surface_(scene.roughness, scene.lx, scene.tooth_width, scene.tooth_height, false),
      kernel_(make_kernel(scene, bottom_surface_, top_surface_)),
      state_(std::move(state)) {
  set_threads(Threads());
}

void Engine::set_threads(int threads) {
  threads_ = std::max(1, threads);
  kernel_->SetThreads(threads_);
}

void Engine::ThrowIfNoGrid() const {
  if (!state_.list.grid_ok() && !state_.list.grid_error().empty()) throw RunFailure(state_.list.grid_error());
  if (!state_.list.grid_ok()) {
    throw std::logic_error("NeighborList: periodic box smaller than 3 cells of 2 r_max + skin");
  }
}

void Engine::Initialise() {
  RebuildLists();
  ThrowIfNoGrid();
  // forces of the initial state, needed by the first half kick; the springs are not advanced here
  // (they will be by the first step), as LAMMPS and LIGGGHTS do in their set-up pass
  kernel_->Compute(state_, nullptr, /*update_history=*/false);
  if (scene_.effects.gravity) {
    for (int i = 0; i < state_.particles.size(); ++i) state_.particles.f.col(i) += state_.particles.m[i] * scene_.gravity;
  }
}

// Called by one thread, or by every thread of StepInTeam's region: the re-sort and the plate lists
// run on one thread, the list's rows on all (NeighborList::Build).
void Engine::RebuildLists() {
  EngineState& s = state_;
#pragma omp single
  {
    resort_ = nullptr;
    if (reorder_) {
      NeighborList::SpatialOrder(s.particles, s.box, scene_.skin, order_, order_keys_);
      bool identity = true;
      for (int k = 0; k < static_cast<int>(order_.size()) && identity; ++k) identity = order_[k] == k;
      if (!identity) {
        s.particles.Permute(order_, particles_scratch_);
        resort_ = &order_;
      }
    }
  }
  s.list.Build(s.particles, s.box, scene_.skin, kernel_->HistorySize(), resort_);
#pragma omp single
  {
    const PlateBand band = NearPlateBand(s.top.base_y);
    // the near grains of the last build by their index before the re-sort, and their plate slots
    const Particles& p = s.particles;
    near_scratch_.swap(s.near_plates);
    std::swap(slots_scratch_, s.plate_slots);
    near_rank_.assign(static_cast<std::size_t>(p.size()), -1);
    for (int q = 0; q < static_cast<int>(near_scratch_.size()); ++q) near_rank_[near_scratch_[q]] = q;
    s.near_plates.clear();
    for (int i = 0; i < p.size(); ++i) {
      if (band.Near(p.x(1, i), p.r[i])) s.near_plates.push_back(i);
    }
    // a grain near at both builds keeps its plate contacts; one that was not starts with none (a grain
    // that cannot touch a plate before the next rebuild forgets any plate contact it had)
    const int h = kernel_->HistorySize();
    s.plate_slots.Resize(static_cast<int>(s.near_plates.size()), h);
    for (int q = 0; q < static_cast<int>(s.near_plates.size()); ++q) {
      const int i = s.near_plates[q];
      const int before = near_rank_[resort_ != nullptr ? (*resort_)[i] : i];
      if (before >= 0) s.plate_slots.Take(slots_scratch_, before, q, h);
    }
    s.top_base_at_build = s.top.base_y;
  }
}

void Engine::Step(StepRecord* record) {
  if (threads_ > 1 && record == nullptr) {
    StepInTeam(nullptr);
  } else {
    StepSerial(record);
  }
  CountStep();
}

void Engine::StepPlain(const std::function<bool()>& next) {
  // the team's loop needs the list's positions at the build (always there once the engine has built it)
  while (threads_ <= 1 || state_.list.x_at_build().cols() != state_.particles.size()) {
    Step();
    if (!next()) return;
  }
  StepInTeam(&next);
}

void Engine::CountStep() {
  ++state_.step;
  state_.time += scene_.dt;
  ++profile_.steps;
}

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// The two halves of velocity Verlet, shared by both step paths (the same arithmetic, so the same
// trajectory bit for bit): first half kick, drift and wrap; then gravity and the second kick.
// Per grain and component: v += (dt/2 / m) f, w += (dt/2 / I) t, x += dt v, theta += dt w, exactly
// as the Eigen column expressions these loops replaced (half * inv_m[i] * f.col(i) is the scalar
// half * inv_m[i] times the column; no fused multiply-add in these builds).
// The loops run on raw arrays with the branches hoisted out (kick work, gravity), the wrap's usual
// case (no crossing) inline, and the rebuild test's displacement of each grain
// (NeighborList::TwoLargestDisplacements) computed in the same pass, while the grain is in registers,
// rather than a call to Particles::Wrap per grain and a second pass over x for the displacements.
struct KickDriftArgs {
  // references, not data pointers: a rebuild between the two halves re-sorts the grains (Permute
  // swaps every array) and the kernel may resize the stable schemes' 1 / I_eff and 1 / m_eff
  Particles& p;
  const std::vector<double>& inv_m;
  const std::vector<double>& inv_i;
  double half, dt;
  PeriodicBox box;
  double* kick_work;   // stable translation only, else null: adds 1/2 (m_eff - m) (v'^2 - v^2) per grain
  const Eigen::Matrix3Xd* x0;  // the list's positions at its last build, or null before the first
  double* moved2;              // with x0: each grain's squared displacement since the build is stored here
};

// The grains' raw arrays, taken at each call (see KickDriftArgs).
struct GrainArrays {
  double* x;
  double* v;
  double* w;
  double* th;
  double* f;
  const double* t;
  const double* m;
  const double* inv_m;
  const double* inv_i;
};

GrainArrays ArraysOf(const KickDriftArgs& a) {
  Particles& p = a.p;
  return {p.x.data(), p.v.data(), p.w.data(), p.theta.data(), p.f.data(), p.t.data(), p.m.data(),
          a.inv_m.data(), a.inv_i.data()};
}

// First half kick and drift of grains [b, e) without kick work: the three components of a grain in
// an inner loop, which GCC vectorises (SSE2 here, AVX2 in the copy below; no FMA in either, so both
// round as the scalar code). The arrays are parameters: GCC honours __restrict__ there.
[[gnu::always_inline]] inline void KickDriftLoop(double* __restrict__ x, double* __restrict__ v, double* __restrict__ w,
                                                 double* __restrict__ th, const double* __restrict__ f,
                                                 const double* __restrict__ t, const double* __restrict__ inv_m,
                                                 const double* __restrict__ inv_i, double half, double dt, int b, int e) {
  for (int i = b; i < e; ++i) {
    const double km = half * inv_m[i], ki = half * inv_i[i];
    for (int c = 0; c < 3; ++c) {
      const double vc = v[3 * i + c] + km * f[3 * i + c];
      v[3 * i + c] = vc;
      x[3 * i + c] += dt * vc;
      const double wc = w[3 * i + c] + ki * t[3 * i + c];
      w[3 * i + c] = wc;
      th[3 * i + c] += dt * wc;
    }
  }
}

// Gravity (if on) and the second half kick of grains [b, e) without kick work (vectorised as above).
template <bool kGravity>
[[gnu::always_inline]] inline void KickLoop(double* __restrict__ v, double* __restrict__ w, double* __restrict__ f,
                                            const double* __restrict__ t, const double* __restrict__ m,
                                            const double* __restrict__ inv_m, const double* __restrict__ inv_i,
                                            double half, double g0, double g1, double g2, int b, int e) {
  for (int i = b; i < e; ++i) {
    const double km = half * inv_m[i], ki = half * inv_i[i];
    if constexpr (kGravity) {  // f += m g (Eigen: the scalar m times g)
      f[3 * i] += m[i] * g0;
      f[3 * i + 1] += m[i] * g1;
      f[3 * i + 2] += m[i] * g2;
    }
    for (int c = 0; c < 3; ++c) {
      v[3 * i + c] += km * f[3 * i + c];
      w[3 * i + c] += ki * t[3 * i + c];
    }
  }
}

[[gnu::always_inline]] inline void KickDriftBody(const GrainArrays& g, double half, double dt, int b, int e) {
  KickDriftLoop(g.x, g.v, g.w, g.th, g.f, g.t, g.inv_m, g.inv_i, half, dt, b, e);
}
template <bool kGravity>
[[gnu::always_inline]] inline void KickBody(const GrainArrays& g, double half, const double* gravity, int b, int e) {
  KickLoop<kGravity>(g.v, g.w, g.f, g.t, g.m, g.inv_m, g.inv_i, half, gravity[0], gravity[1], gravity[2], b, e);
}

void KickDriftBaseline(const GrainArrays& g, double half, double dt, int b, int e) { KickDriftBody(g, half, dt, b, e); }
template <bool kGravity>
void KickBaseline(const GrainArrays& g, double half, const double* gravity, int b, int e) {
  KickBody<kGravity>(g, half, gravity, b, e);
}
// The wrap and the rebuild test's displacement of grain i after its drift (x0: the list's positions
// at its last build, or null before the first).
[[gnu::always_inline]] inline void WrapAndOffer(Particles& p, const PeriodicBox& box, const double* x0, double* moved2,
                                                int i, TwoLargest& top) {
  const double* x = p.x.data();
  const double lx = box.lx, lz = box.lz;
  // Particles::Wrap does nothing unless the grain left [0, l) in x or z (the rare case calls it)
  if (!(x[3 * i] >= 0.0 && x[3 * i] < lx && x[3 * i + 2] >= 0.0 && x[3 * i + 2] < lz)) p.Wrap(i, box);
  if (x0 != nullptr) {
    const double dx = PeriodicBox::MinImage(x[3 * i] - x0[3 * i], lx);
    const double dy = x[3 * i + 1] - x0[3 * i + 1];
    const double dz = PeriodicBox::MinImage(x[3 * i + 2] - x0[3 * i + 2], lz);
    // TwoLargest::Offer on a local copy (kept in registers); its branch is almost never taken once
    // the two largest are known, so it costs less than selects, whose result every next grain waits for
    const double d2 = (dx * dx + dy * dy) + dz * dz;
    moved2[i] = d2;  // for the cell-local rebuild test (Engine::CellsSayRebuild)
    top.Offer(d2);
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
// The AVX2 copies, four grains (twelve doubles, three vectors per array) at a time: the grains' four
// scales half / m (and half / I, m) are spread over the three vectors by one permute each, so every
// load and store is a whole vector (GCC's own vectorisation of the loops above spent most of its time
// regrouping the three components). The same operations per element as the loops above; the last
// grains of the range run those.
using V4d = double __attribute__((vector_size(32)));
using V4i = long long __attribute__((vector_size(32)));

[[gnu::target("avx2")]] void KickDriftAvx2(const GrainArrays& g, double half, double dt, int b, int e) {
  int i = b;
  for (; i + 4 <= e; i += 4) {
    V4d im, ii;
    std::memcpy(&im, g.inv_m + i, sizeof(V4d));
    std::memcpy(&ii, g.inv_i + i, sizeof(V4d));
    const V4d km = half * im, ki = half * ii;
    const V4d kms[3] = {__builtin_shuffle(km, V4i{0, 0, 0, 1}), __builtin_shuffle(km, V4i{1, 1, 2, 2}),
                        __builtin_shuffle(km, V4i{2, 3, 3, 3})};
    const V4d kis[3] = {__builtin_shuffle(ki, V4i{0, 0, 0, 1}), __builtin_shuffle(ki, V4i{1, 1, 2, 2}),
                        __builtin_shuffle(ki, V4i{2, 3, 3, 3})};
    for (int c = 0; c < 3; ++c) {
      const int o = 3 * i + 4 * c;
      V4d v, f, x, w, t, th;
      std::memcpy(&v, g.v + o, sizeof(V4d));
      std::memcpy(&f, g.f + o, sizeof(V4d));
      std::memcpy(&x, g.x + o, sizeof(V4d));
      std::memcpy(&w, g.w + o, sizeof(V4d));
      std::memcpy(&t, g.t + o, sizeof(V4d));
      std::memcpy(&th, g.th + o, sizeof(V4d));
      v = v + kms[c] * f;
      x = x + dt * v;
      w = w + kis[c] * t;
      th = th + dt * w;
      std::memcpy(g.v + o, &v, sizeof(V4d));
      std::memcpy(g.x + o, &x, sizeof(V4d));
      std::memcpy(g.w + o, &w, sizeof(V4d));
      std::memcpy(g.th + o, &th, sizeof(V4d));
    }
  }
  KickDriftBody(g, half, dt, i, e);
}

template <bool kGravity>
[[gnu::target("avx2")]] void KickAvx2(const GrainArrays& g, double half, const double* gravity, int b, int e) {
  // gravity's components in the order they meet the three vectors of four grains
  const V4d gs[3] = {V4d{gravity[0], gravity[1], gravity[2], gravity[0]},
                     V4d{gravity[1], gravity[2], gravity[0], gravity[1]},
                     V4d{gravity[2], gravity[0], gravity[1], gravity[2]}};
  int i = b;
  for (; i + 4 <= e; i += 4) {
    V4d im, ii, mm;
    std::memcpy(&im, g.inv_m + i, sizeof(V4d));
    std::memcpy(&ii, g.inv_i + i, sizeof(V4d));
    std::memcpy(&mm, g.m + i, sizeof(V4d));
    const V4d km = half * im, ki = half * ii;
    const V4i spread[3] = {V4i{0, 0, 0, 1}, V4i{1, 1, 2, 2}, V4i{2, 3, 3, 3}};
    for (int c = 0; c < 3; ++c) {
      const int o = 3 * i + 4 * c;
      V4d v, f, w, t;
      std::memcpy(&v, g.v + o, sizeof(V4d));
      std::memcpy(&f, g.f + o, sizeof(V4d));
      std::memcpy(&w, g.w + o, sizeof(V4d));
      std::memcpy(&t, g.t + o, sizeof(V4d));
      if constexpr (kGravity) {
        f = f + __builtin_shuffle(mm, spread[c]) * gs[c];
        std::memcpy(g.f + o, &f, sizeof(V4d));
      }
      v = v + __builtin_shuffle(km, spread[c]) * f;
      w = w + __builtin_shuffle(ki, spread[c]) * t;
      std::memcpy(g.v + o, &v, sizeof(V4d));
      std::memcpy(g.w + o, &w, sizeof(V4d));
    }
  }
  KickBody<kGravity>(g, half, gravity, i, e);
}

// WrapAndOffer over grains [b, e), x0 set, four grains (three vectors) at a time: when none of the
// four left the box (every x and z in [0, l), every y finite), their displacements are computed on
// the three vectors (the y lanes' box length is infinite, so their minimum image is the difference
// itself, as in the scalar code) and regrouped into x, y and z parts for (x^2 + y^2) + z^2; else the
// four take the scalar code. The same operations per grain, so the same two largest.
[[gnu::target("avx2")]] void WrapAndOfferAvx2(Particles& p, const PeriodicBox& box, const double* x0, double* moved2,
                                              int b, int e, TwoLargest& top) {
  const double inf = std::numeric_limits<double>::infinity();
  const double lx = box.lx, lz = box.lz;
  // lane c of vector k holds component (4 k + c) % 3 of its grain
  const V4d len[3] = {V4d{lx, inf, lz, lx}, V4d{inf, lz, lx, inf}, V4d{lz, lx, inf, lz}};
  const V4d lo[3] = {V4d{0.0, -inf, 0.0, 0.0}, V4d{-inf, 0.0, 0.0, -inf}, V4d{0.0, 0.0, -inf, 0.0}};
  const double* x = p.x.data();
  int i = b;
  for (; i + 4 <= e; i += 4) {
    V4d sq[3];
    bool inside = true;
    for (int k = 0; k < 3; ++k) {
      V4d xv, x0v;
      std::memcpy(&xv, x + 3 * i + 4 * k, sizeof(V4d));
      std::memcpy(&x0v, x0 + 3 * i + 4 * k, sizeof(V4d));
      const auto in = (xv >= lo[k]) & (xv < len[k]);
      inside = inside && in[0] && in[1] && in[2] && in[3];
      const V4d d = xv - x0v, h = 0.5 * len[k];
      const V4d up = d - len[k], down = d + len[k];
      const V4d m = d > h ? up : (d < -h ? down : d);
      sq[k] = m * m;
    }
    if (!inside) {
      for (int q = i; q < i + 4; ++q) WrapAndOffer(p, box, x0, moved2, q, top);
      continue;
    }
    const V4d sx = __builtin_shuffle(__builtin_shuffle(sq[0], sq[1], V4i{0, 3, 6, 6}), sq[2], V4i{0, 1, 2, 5});
    const V4d sy = __builtin_shuffle(__builtin_shuffle(sq[0], sq[1], V4i{1, 4, 7, 7}), sq[2], V4i{0, 1, 2, 6});
    const V4d sz = __builtin_shuffle(__builtin_shuffle(sq[0], sq[1], V4i{2, 5, 5, 5}), sq[2], V4i{0, 1, 4, 7});
    const V4d d2 = (sx + sy) + sz;
    std::memcpy(moved2 + i, &d2, sizeof(V4d));
    for (int q = 0; q < 4; ++q) top.Offer(d2[q]);
  }
  for (; i < e; ++i) WrapAndOffer(p, box, x0, moved2, i, top);
}
#endif

// The AVX2 copies where the force kernel uses its AVX2 or AVX-512 copy (contact_batch.h,
// ChoosePairLoop: the CPU has them and GOUGE_KERNEL_ISA does not force another).
bool UseAvx2() {
  static const bool avx2 = [] {
    const PairLoop loop = ChoosePairLoop();
    return loop == PairLoop::kAvx2 || loop == PairLoop::kAvx512;
  }();
  return avx2;
}

// The kick work variant (stable translation) on one grain, scalar: v'^2 - v^2 needs the old velocity.
inline void KickWithWork(const GrainArrays& g, double half, double* kick_work, int i) {
  const double km = half * g.inv_m[i];
  double* v = g.v + 3 * i;
  const double before = (v[0] * v[0] + v[1] * v[1]) + v[2] * v[2];
  for (int c = 0; c < 3; ++c) v[c] += km * g.f[3 * i + c];
  kick_work[i] += 0.5 * (1.0 / g.inv_m[i] - g.m[i]) * (((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]) - before);
}

// First half kick, drift and wrap of grains [begin, end); offers each grain's squared displacement
// since the last build to `moved` (as NeighborList::DisplacementSquared) when x0 is set. In blocks of
// kBlock grains: the vectorised kick and drift of a block, then, while the block is in the L1 cache,
// the wrap and the displacement (WrapAndOffer, four grains at a time in the AVX2 copy).
template <bool kKickWork>
void KickDriftRange(const KickDriftArgs& a, int begin, int end, TwoLargest& moved) {
  constexpr int kBlock = 128;
  const GrainArrays g = ArraysOf(a);
  Particles& p = a.p;
  const double* x0 = a.x0 != nullptr ? a.x0->data() : nullptr;
  const double half = a.half, dt = a.dt;
  const bool avx2 = UseAvx2();
  TwoLargest top = moved;
  for (int b = begin; b < end; b += kBlock) {
    const int e = std::min(end, b + kBlock);
    if constexpr (kKickWork) {
      for (int i = b; i < e; ++i) {
        KickWithWork(g, half, a.kick_work, i);
        for (int c = 0; c < 3; ++c) {
          g.w[3 * i + c] += (half * g.inv_i[i]) * g.t[3 * i + c];
          g.x[3 * i + c] += dt * g.v[3 * i + c];
          g.th[3 * i + c] += dt * g.w[3 * i + c];
        }
      }
    } else {
#if defined(__x86_64__) && defined(__GNUC__)
      if (avx2) KickDriftAvx2(g, half, dt, b, e); else KickDriftBaseline(g, half, dt, b, e);
#else
      KickDriftBaseline(g, half, dt, b, e);
#endif
    }
#if defined(__x86_64__) && defined(__GNUC__)
    if (avx2 && x0 != nullptr) {
      WrapAndOfferAvx2(p, a.box, x0, a.moved2, b, e, top);
      continue;
    }
#endif
    for (int i = b; i < e; ++i) WrapAndOffer(p, a.box, x0, a.moved2, i, top);
  }
  (void)avx2;
  moved = top;
}

inline void KickDrift(const KickDriftArgs& a, int begin, int end, TwoLargest& moved) {
  if (a.kick_work != nullptr) {
    KickDriftRange<true>(a, begin, end, moved);
  } else {
    KickDriftRange<false>(a, begin, end, moved);
  }
}

// The grains this thread of the team owns: the force kernel's blocks of its last evaluation
// (EngineState::team_blocks), or equal blocks before the first.
inline void OwnGrains(const std::vector<int>& blocks, int n, int& begin, int& end) {
#ifdef _OPENMP
  const int team = omp_get_num_threads(), t = omp_get_thread_num();
#else
  const int team = 1, t = 0;
#endif
  if (static_cast<int>(blocks.size()) == team + 1 && blocks[team] == n) {
    begin = blocks[t];
    end = blocks[t + 1];
  } else {
    begin = static_cast<int>(static_cast<long long>(n) * t / team);
    end = static_cast<int>(static_cast<long long>(n) * (t + 1) / team);
  }
}

// Gravity (if on) and the second half kick of grains [begin, end).
inline void Kick(const KickDriftArgs& a, bool gravity, const Eigen::Vector3d& g_vec, int begin, int end) {
  const GrainArrays g = ArraysOf(a);
  const double half = a.half;
  const double gravity_xyz[3] = {g_vec.x(), g_vec.y(), g_vec.z()};
  if (a.kick_work != nullptr) {
    for (int i = begin; i < end; ++i) {
      if (gravity) {
        for (int c = 0; c < 3; ++c) g.f[3 * i + c] += g.m[i] * gravity_xyz[c];
      }
      KickWithWork(g, half, a.kick_work, i);
      for (int c = 0; c < 3; ++c) g.w[3 * i + c] += (half * g.inv_i[i]) * g.t[3 * i + c];
    }
    return;
  }
#if defined(__x86_64__) && defined(__GNUC__)
  if (UseAvx2()) {
    if (gravity) KickAvx2<true>(g, half, gravity_xyz, begin, end); else KickAvx2<false>(g, half, gravity_xyz, begin, end);
    return;
  }
#endif
  if (gravity) KickBaseline<true>(g, half, gravity_xyz, begin, end); else KickBaseline<false>(g, half, gravity_xyz, begin, end);
}

}  // namespace

Engine::Verdict Engine::NeedsRebuild(double first, double second) const {
  // The list holds every pair closer than r_i + r_j + skin and every grain within skin of a plate's
  // tips. A missing pair can touch only once the two grains approached by more than the skin, i.e.
  // after first + second > skin (the two largest displacements); a grain missing from the plate list
  // only after its displacement plus the top plate's exceeds the skin. (The cruder test 2 x first + plate > skin
  // would rebuild whenever a lone rattler moves; with the two largest the rebuild waits.)
  // When first + second fails, the two fastest grains may be far apart (with 40,000
  // grains they almost always are: the global test rebuilt every ~38 steps against ~100 at 2,500), so
  // the cell-local test (NeighborList::CloseGrainsMayHaveMet) decides, each step until it too fails.
  // When first + plate fails, the plate half is decided grain by grain
  // (PlateMayHaveBeenReached): the largest displacement is mostly a rattler far from both plates.
  const double plate_moved = std::abs(state_.top.base_y - state_.top_base_at_build);
  const double reach = RebuildReach();
  if (first + plate_moved > reach && PlateMayHaveBeenReached(plate_moved)) return Verdict::kRebuild;
  if (first + second <= reach) return Verdict::kKeep;
  return local_rebuild_test_ ? Verdict::kAskCells : Verdict::kRebuild;
}

// A grain left out of near_plates at the build was at least the skin from the plates' tips (the
// bottom plate moves only along x, the top one by plate_moved along y since the build), so it can have
// reached a plate only once its displacement and the top plate's close its gap to the tips at the build.
// Checked over every grain (as the build classified it, from its position then), in the rare steps in
// which the largest displacement and the plate's pass the skin: with 40,000 grains 18 of 20 rebuilds in
// 1,500 steps came from that sum, the largest displacement a rattler in the middle of the layer.
bool Engine::PlateMayHaveBeenReached(double plate_moved) const {
  const EngineState& s = state_;
  const Particles& p = s.particles;
  const Eigen::Matrix3Xd& x0 = s.list.x_at_build();
  const int n = p.size();
  if (x0.cols() != n || static_cast<int>(moved2_.size()) != n) return true;
  const PlateBand band = NearPlateBand(s.top_base_at_build);  // the build's, at the plates' positions then
  for (int i = 0; i < n; ++i) {
    if (band.Near(x0(1, i), p.r[i])) continue;  // in near_plates: its plate contacts are looked for
    const double gap = std::min(x0(1, i) - p.r[i] - band.bottom_tips, band.top_tips - (x0(1, i) + p.r[i]));  // >= skin
    if (std::sqrt(moved2_[static_cast<std::size_t>(i)]) + plate_moved >= (1.0 - 1e-9) * gap) return true;
  }
  return false;
}

Engine::PlateBand Engine::NearPlateBand(double top_base_y) const {
  const double bottom_tips = bottom_surface_.TipHeight(state_.bottom.base_y);
  const double top_tips = top_surface_.TipHeight(top_base_y);
  return {bottom_tips, top_tips, bottom_tips + scene_.skin, top_tips - scene_.skin};
}

bool Engine::CellsSayRebuild(double first, double second) {
  const auto t0 = Clock::now();
  const bool rebuild = state_.list.CloseGrainsMayHaveMet(state_.particles, state_.box, RebuildReach(), first, second,
                                                         moved2_.data());
  profile_.cell_test += Seconds(t0, Clock::now());
  ++profile_.cell_tests;
  return rebuild;
}

const std::vector<double>& Engine::SpinInverseInertia() const {
  // time.rotation = "stable": the kernel's 1 / I_eff of the last force evaluation (spin_inertia.h)
  return scene_.rotation_scheme == RotationScheme::kStable ? state_.inv_inertia_eff : state_.particles.inv_inertia;
}

const std::vector<double>& Engine::TranslationInverseMass() const {
  // time.translation = "stable": the kernel's 1 / m_eff of the last force evaluation (spin_inertia.h)
  return scene_.translation_scheme == TranslationScheme::kStable ? state_.inv_mass_eff : state_.particles.inv_m;
}

double* Engine::BeginKickWork() {
  if (scene_.translation_scheme != TranslationScheme::kStable) return nullptr;
  kick_work_.assign(static_cast<std::size_t>(state_.particles.size()), 0.0);
  return kick_work_.data();
}

void Engine::EndKickWork() {
  if (scene_.translation_scheme != TranslationScheme::kStable) return;
  double w = 0.0;
  for (double k : kick_work_) w += k;  // index order: the same sum for every thread count
  state_.mass_scaling_work += w;
}

void Engine::MovePlates() {
  EngineState& s = state_;
  const double dt = scene_.dt;
  s.bottom.x_offset += dt * s.bottom.velocity.x();
  s.bottom.base_y += dt * s.bottom.velocity.y();
  s.top.x_offset += dt * s.top.velocity.x();
  s.top.base_y += dt * s.top.velocity.y();
}

void Engine::AddGravityWork() {
  if (!scene_.effects.gravity) return;
  // work of gravity enters the ledger like plate work (it is external)
  const Particles& p = state_.particles;
  double power = 0.0;
  for (int i = 0; i < p.size(); ++i) power += p.m[i] * scene_.gravity.dot(p.v.col(i));
  state_.plate_work += power * scene_.dt;
}

void Engine::StepSerial(StepRecord* record) {
  EngineState& s = state_;
  Particles& p = s.particles;
  const double dt = scene_.dt;
  const double half = 0.5 * dt;
  const int n = p.size();
  const std::vector<double>& inv_i = SpinInverseInertia();
  const std::vector<double>& inv_m = TranslationInverseMass();
  double* kick_work = BeginKickWork();
  const bool have_x0 = s.list.x_at_build().cols() == n;
  if (have_x0) moved2_.resize(static_cast<std::size_t>(n));
  const KickDriftArgs args{p, inv_m, inv_i, half, dt, s.box, kick_work, have_x0 ? &s.list.x_at_build() : nullptr,
                           moved2_.data()};
  const auto t0 = Clock::now();
  TwoLargest moved;  // squared, as NeighborList::TwoLargestDisplacements
  KickDrift(args, 0, n, moved);
  MovePlates();
  const double first = have_x0 ? std::sqrt(moved.first) : 1e300, second = have_x0 ? std::sqrt(moved.second) : 1e300;
  const auto t1 = Clock::now();
  const Verdict verdict = NeedsRebuild(first, second);
  if (verdict == Verdict::kRebuild || (verdict == Verdict::kAskCells && CellsSayRebuild(first, second))) {
    RebuildLists();
    ThrowIfNoGrid();
    ++profile_.builds;
  }
  const auto t2 = Clock::now();
  kernel_->Compute(s, record);
  const auto t3 = Clock::now();
  Kick(args, scene_.effects.gravity, scene_.gravity, 0, n);
  CloseStep(t0, t1, t2, t3);
}

void Engine::CloseStep(TimePoint t0, TimePoint t1, TimePoint t2, TimePoint t3) {
  AddGravityWork();
  EndKickWork();
  const auto t4 = Clock::now();
  profile_.integrate += Seconds(t0, t1) + Seconds(t3, t4);
  profile_.neighbor += Seconds(t1, t2);
  profile_.force += Seconds(t2, t3);
}

// The whole step in one parallel region (a region costs a fork and a join, 10-15 us on a 2-core cloud host
// by bench/omp_barrier.cpp, against a step of about 300 us per thread at 2,500 grains). Every per-grain loop runs over the force kernel's
// grain blocks (EngineState::team_blocks, force_kernel_impl.h): each thread kicks the grains whose
// forces it summed and whose rows it evaluated, so a grain's data stays in one core's cache.
// (Kicks on one thread and the kernel in 64-row chunks would move all positions, velocities and
// forces between the cores every step: 2 threads then ran 1.02x one, by bench/threads.sh.) The
// arithmetic is StepSerial's, grain by grain, so the trajectory is the same bit for bit.
// With `next` (StepPlain) the region runs step after step: thread 0 closes each step (it waits for the
// plates' sums from the thread that adds them last, books the step) and asks next() whether another
// follows, while the others, once their own kicks are done, wait only for its word. That replaces a
// join and a fork per step (2.6 us, bench/omp_barrier.cpp); the first thread, which has the least to
// add after the rows, does not idle at a join waiting for the last.
void Engine::StepInTeam(const std::function<bool()>* next) {
  EngineState& s = state_;
  Particles& p = s.particles;
  const double dt = scene_.dt;
  const double half = 0.5 * dt;
  const int n = p.size();
  const std::vector<double>& inv_i = SpinInverseInertia();
  const std::vector<double>& inv_m = TranslationInverseMass();
  double* kick_work = BeginKickWork();
  const bool gravity = scene_.effects.gravity;
  const Eigen::Vector3d g = scene_.gravity;
  const bool have_x0 = s.list.x_at_build().cols() == n;
  if (have_x0) moved2_.resize(static_cast<std::size_t>(n));
  const KickDriftArgs args{p, inv_m, inv_i, half, dt, s.box, kick_work, have_x0 ? &s.list.x_at_build() : nullptr,
                           moved2_.data()};
  if (handshake_ == nullptr || handshake_->size < threads_) handshake_ = std::make_unique<TeamHandshake>(threads_);
  TeamHandshake& meet = *handshake_;
  // gravity's work and the stable translation's kick work are sums over every grain's kick: with
  // either, the team meets after the kicks before thread 0 closes a step
  const bool sums_over_kicks = gravity || scene_.translation_scheme == TranslationScheme::kStable;
  std::int64_t tick_now = team_tick_;  // thread 0's: the last tick handed out
  std::exception_ptr next_failed;
  Clock::time_point t0 = Clock::now(), t1, t2, t3;
#pragma omp parallel num_threads(threads_)
  {
    const int team = omp_get_num_threads(), t = omp_get_thread_num();
    for (std::int64_t tick = team_tick_ + 1;; ++tick) {
#pragma omp master
      tick_now = tick;
      TwoLargest mine;
      int begin = 0, end = n;
      OwnGrains(s.team_blocks, n, begin, end);
      KickDrift(args, begin, end, mine);
      const std::int64_t ghosts = kernel_->EarlyGhostsTicket(s, t);  // before the handshake: nothing else moves yet
      meet.Arrive(t, mine, tick);
      kernel_->FillEarlyGhosts(s, t, ghosts);
      // Thread 0 decides for the team (global test, then the cell-local one where asked) and, unless the
      // list is rebuilt, prepares the force passes; the others wait for its word only (two handshakes
      // where there were a barrier, a single for the cell test and a single for the preparation)
      bool rebuild = false;
      if (t == 0) {
        MovePlates();  // nothing reads the plates before the release below
        const TwoLargest moved = meet.Gather(team, tick);
        const double first = have_x0 ? std::sqrt(moved.first) : 1e300, second = have_x0 ? std::sqrt(moved.second) : 1e300;
        const Verdict verdict = NeedsRebuild(first, second);
        rebuild = verdict == Verdict::kRebuild || (verdict == Verdict::kAskCells && CellsSayRebuild(first, second));
        t1 = Clock::now();
        if (rebuild) {
          ++profile_.builds;
        } else if (s.list.grid_ok()) {
          kernel_->PrepareTeam(s, team);
        }
        meet.Release(rebuild, tick);
      } else {
        rebuild = meet.AwaitRelease(tick);
      }
      if (rebuild) {
        // every thread done with its early ghost copies (FillEarlyGhosts reads the grains) before the re-sort
#pragma omp barrier
        RebuildLists();  // ends in a single, whose barrier publishes the new list
        if (s.list.grid_ok()) {
#pragma omp single
          kernel_->PrepareTeam(s, team);
        }
      }
#pragma omp master
      t2 = Clock::now();
      if (!s.list.grid_ok()) break;  // every thread sees it (RebuildLists' last barrier); thrown below
      kernel_->ComputeInTeam(s);
#pragma omp master
      t3 = Clock::now();
      OwnGrains(s.team_blocks, n, begin, end);  // the blocks of this evaluation
      Kick(args, gravity, g, begin, end);
      if (next == nullptr) break;  // Step: the region's join closes the step
      if (sums_over_kicks) {
#pragma omp barrier
      }
      bool more = false;
      if (t == 0) {
        if (!sums_over_kicks) kernel_->AwaitTeamSums(s);  // the plates' forces, their work, the dissipation
        CloseStep(t0, t1, t2, t3);
        CountStep();
        try {
          more = (*next)();
        } catch (...) {  // not out of the region: rethrown once the team has left it
          next_failed = std::current_exception();
        }
        if (more) {
          t0 = Clock::now();
          BeginKickWork();  // zeroed again, same array (args keeps its address)
        }
        meet.Continue(more, tick);
      } else {
        more = meet.AwaitContinue(tick);
      }
      if (!more) break;
    }
  }
  team_tick_ = tick_now;
  ThrowIfNoGrid();
  if (next == nullptr) {
    CloseStep(t0, t1, t2, t3);
  } else if (next_failed) {
    std::rethrow_exception(next_failed);
  }
}

void WidenHistory(EngineState& s, int from, int to) {
  if (from == to) return;
  auto widen = [&](const std::vector<double>& h, std::size_t n) {
    std::vector<double> w(n * static_cast<std::size_t>(to), 0.0);
    for (std::size_t c = 0; c < n; ++c) {
      for (int k = 0; k < std::min(from, to); ++k) w[c * to + k] = h[c * from + k];
    }
    return w;
  };
  s.list.Restore(s.list.offsets(), s.list.partners(), widen(s.list.history(), s.list.partners().size()), to, s.list.skin(),
                 s.list.x_at_build(), s.list.builds());
  s.plate_slots.history = widen(s.plate_slots.history, s.plate_slots.key.size());
}

double Engine::LayerHeight() const {
  return top_surface_.MeanHeight(state_.top.base_y) - bottom_surface_.MeanHeight(state_.bottom.base_y);
}

double Engine::TranslationalEnergy() const {
  const Particles& p = state_.particles;
  double e = 0.0;
  for (int i = 0; i < p.size(); ++i) e += 0.5 * p.m[i] * p.v.col(i).squaredNorm();
  return e;
}

double Engine::RotationalEnergy() const {
  const Particles& p = state_.particles;
  double e = 0.0;
  for (int i = 0; i < p.size(); ++i) e += 0.5 * p.inertia[i] * p.w.col(i).squaredNorm();
  return e;
}

Snapshot Engine::MakeSnapshot(int stage, double strain, ContactSnapshot contacts) const {
  const EngineState& s = state_;
  const Particles& p = s.particles;
  Snapshot snap;
  snap.step = s.step;
  snap.time = s.time;
  snap.stage = stage;
  snap.strain = strain;
  snap.lx = s.box.lx;
  snap.lz = s.box.lz;
  snap.y_bottom = bottom_surface_.MeanHeight(s.bottom.base_y);
  snap.y_top = top_surface_.MeanHeight(s.top.base_y);
  snap.bottom_plate_velocity = s.bottom.velocity;
  snap.top_plate_velocity = s.top.velocity;
  snap.bottom_plate_force = s.bottom.force;
  snap.top_plate_force = s.top.force;
  auto& sp = snap.particles;
  // id order (the engine re-sorts grains by cell): by_id[k] is the index of the k-th smallest id
  const int n = p.size();
  std::vector<int> by_id(static_cast<std::size_t>(n)), pos(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) by_id[i] = i;
  std::sort(by_id.begin(), by_id.end(), [&](int a, int b) { return p.id[a] < p.id[b]; });
  for (int k = 0; k < n; ++k) pos[by_id[k]] = k;
  sp.id.resize(n);
  sp.radius.resize(n);
  sp.mass.resize(n);
  sp.inertia.resize(n);
  for (auto* m : {&sp.x, &sp.v, &sp.w, &sp.theta, &sp.unwrapped_x}) m->resize(3, n);
  for (int k = 0; k < n; ++k) {
    const int i = by_id[k];
    sp.id[k] = p.id[i];
    sp.x.col(k) = p.x.col(i);
    sp.v.col(k) = p.v.col(i);
    sp.w.col(k) = p.w.col(i);
    sp.theta.col(k) = p.theta.col(i);
    sp.unwrapped_x.col(k) = p.Unwrapped(i, s.box);
    sp.radius[k] = p.r[i];
    sp.mass[k] = p.m[i];
    sp.inertia[k] = p.inertia[i];
  }
  snap.contacts = std::move(contacts);
  for (auto& c : snap.contacts.p) c = c >= 0 ? pos[c] : c;
  for (auto& c : snap.contacts.q) c = c >= 0 ? pos[c] : c;
  const auto n_contacts = static_cast<Eigen::Index>(snap.contacts.p.size());
  for (auto* m : {&snap.contacts.force, &snap.contacts.moment, &snap.contacts.point, &snap.contacts.branch}) {
    m->conservativeResize(3, n_contacts);
  }
  return snap;
}

}  // namespace gouge::dem
