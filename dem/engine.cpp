#include "dem/engine.h"

#include "dem/threads.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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
  state_.plate_slots.Resize(state_.particles.size(), kernel_->HistorySize());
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
        s.plate_slots.Permute(order_, slots_scratch_);
        resort_ = &order_;
      }
    }
  }
  s.list.Build(s.particles, s.box, scene_.skin, kernel_->HistorySize(), resort_);
#pragma omp single
  {
    const double bottom_reach = bottom_surface_.TipHeight(s.bottom.base_y) + scene_.skin;
    const double top_reach = top_surface_.TipHeight(s.top.base_y) - scene_.skin;
    s.near_plates.clear();
    const Particles& p = s.particles;
    for (int i = 0; i < p.size(); ++i) {
      const bool near = p.x(1, i) - p.r[i] < bottom_reach || p.x(1, i) + p.r[i] > top_reach;
      if (near) {
        s.near_plates.push_back(i);
      } else {
        // cannot touch a plate before the next rebuild: forget any plate contact it had
        for (int k = 0; k < PlateContactSlots::kSlots; ++k) s.plate_slots.key[i * PlateContactSlots::kSlots + k] = -1;
      }
    }
    s.top_base_at_build = s.top.base_y;
  }
}

void Engine::Step(StepRecord* record) {
  if (threads_ > 1 && record == nullptr) {
    StepInTeam();
  } else {
    StepSerial(record);
  }
  ++state_.step;
  state_.time += scene_.dt;
  ++profile_.steps;
}

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// The two halves of velocity Verlet for grain i, shared by both step paths (the same arithmetic, so
// the same trajectory bit for bit): first half kick, drift and wrap; then gravity and the second kick.
// kick_work (stable translation only, else null): adds 1/2 (m_eff - m) (v'^2 - v^2) of the velocity kick
inline void VelocityKick(Particles& p, const std::vector<double>& inv_m, double half, double* kick_work, int i) {
  if (kick_work == nullptr) {
    p.v.col(i) += half * inv_m[i] * p.f.col(i);
    return;
  }
  const double before = p.v.col(i).squaredNorm();
  p.v.col(i) += half * inv_m[i] * p.f.col(i);
  kick_work[i] += 0.5 * (1.0 / inv_m[i] - p.m[i]) * (p.v.col(i).squaredNorm() - before);
}

inline void KickAndDrift(Particles& p, const std::vector<double>& inv_m, const std::vector<double>& inv_i, double half,
                         double dt, const PeriodicBox& box, double* kick_work, int i) {
  VelocityKick(p, inv_m, half, kick_work, i);
  p.w.col(i) += half * inv_i[i] * p.t.col(i);
  p.x.col(i) += dt * p.v.col(i);
  p.theta.col(i) += dt * p.w.col(i);
  p.Wrap(i, box);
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

inline void Kick(Particles& p, const std::vector<double>& inv_m, const std::vector<double>& inv_i, double half,
                 bool gravity, const Eigen::Vector3d& g, double* kick_work, int i) {
  if (gravity) p.f.col(i) += p.m[i] * g;
  VelocityKick(p, inv_m, half, kick_work, i);
  p.w.col(i) += half * inv_i[i] * p.t.col(i);
}

}  // namespace

bool Engine::NeedsRebuild(double first, double second) const {
  // The list holds every pair closer than r_i + r_j + skin and every grain within skin of a plate's
  // tips. A missing pair can touch only once the two grains approached by more than the skin, i.e.
  // after first + second > skin (the two largest displacements); a grain missing from the plate list
  // only after its displacement plus the top plate's exceeds the skin. (Before issue 6 the test was
  // 2 x first + plate > skin; with the two largest the rebuild waits while a lone rattler moves.)
  const double plate_moved = std::abs(state_.top.base_y - state_.top_base_at_build);
  const double reach = (1.0 - 1e-9) * scene_.skin;  // margin for the round-off of the displacements
  return first + second > reach || first + plate_moved > reach;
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
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) KickAndDrift(p, inv_m, inv_i, half, dt, s.box, kick_work, i);
  MovePlates();
  double first = 0.0, second = 0.0;
  s.list.TwoLargestDisplacements(p, s.box, 1, first, second);
  const auto t1 = Clock::now();
  if (NeedsRebuild(first, second)) {
    RebuildLists();
    ThrowIfNoGrid();
    ++profile_.builds;
  }
  const auto t2 = Clock::now();
  kernel_->Compute(s, record);
  const auto t3 = Clock::now();
  const bool gravity = scene_.effects.gravity;
  const Eigen::Vector3d g = scene_.gravity;
  for (int i = 0; i < n; ++i) Kick(p, inv_m, inv_i, half, gravity, g, kick_work, i);
  AddGravityWork();
  EndKickWork();
  const auto t4 = Clock::now();
  profile_.integrate += Seconds(t0, t1) + Seconds(t3, t4);
  profile_.neighbor += Seconds(t1, t2);
  profile_.force += Seconds(t2, t3);
}

// The whole step in one parallel region (a region costs a fork and a join, 10-15 us on this VM, against
// a step of about 300 us per thread at 2,500 grains). Every per-grain loop runs over the force kernel's
// grain blocks (EngineState::team_blocks, force_kernel_impl.h): each thread kicks the grains whose
// forces it summed and whose rows it evaluated, so a grain's data stays in one core's cache.
// (Before, the kicks ran on one thread and the kernel in 64-row chunks: every step moved all positions,
// velocities and forces between the cores, and 2 threads ran 1.02x one on an idle machine.) The
// arithmetic is StepSerial's, grain by grain, so the trajectory is the same bit for bit.
void Engine::StepInTeam() {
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
  TwoLargest moved;
  Clock::time_point t1, t2, t3;
  const auto t0 = Clock::now();
#pragma omp parallel num_threads(threads_)
  {
    TwoLargest mine;
    int begin = 0, end = n;
    OwnGrains(s.team_blocks, n, begin, end);
    for (int i = begin; i < end; ++i) {
      KickAndDrift(p, inv_m, inv_i, half, dt, s.box, kick_work, i);
      if (have_x0) mine.Offer(s.list.DisplacementSquared(p, s.box, i));  // as TwoLargestDisplacements
    }
#pragma omp master
    MovePlates();  // nothing reads the plates before the barrier below
#pragma omp critical
    {
      moved.Offer(mine.first);
      moved.Offer(mine.second);
    }
#pragma omp barrier
    // every thread reaches the same answer from the same shared values (no single, no extra barrier)
    const double first = have_x0 ? std::sqrt(moved.first) : 1e300, second = have_x0 ? std::sqrt(moved.second) : 1e300;
    const bool rebuild = NeedsRebuild(first, second);
#pragma omp master
    {
      t1 = Clock::now();
      if (rebuild) ++profile_.builds;
    }
    if (rebuild) RebuildLists();
#pragma omp master
    t2 = Clock::now();
    if (s.list.grid_ok()) {
      kernel_->ComputeInTeam(s);
#pragma omp master
      t3 = Clock::now();
      OwnGrains(s.team_blocks, n, begin, end);  // the blocks of this evaluation
      for (int i = begin; i < end; ++i) Kick(p, inv_m, inv_i, half, gravity, g, kick_work, i);
    }
  }
  ThrowIfNoGrid();
  AddGravityWork();
  EndKickWork();
  const auto t4 = Clock::now();
  profile_.integrate += Seconds(t0, t1) + Seconds(t3, t4);
  profile_.neighbor += Seconds(t1, t2);
  profile_.force += Seconds(t2, t3);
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
