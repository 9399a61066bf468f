// The DEM engine: grains between two plates, velocity-Verlet integration (as LIGGGHTS nve/sphere),
// a force kernel instantiated for exactly the effects the scene enables (kernel_registry.cpp).
#pragma once

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dem/contact/geometry.h"
#include "dem/neighbor_list.h"
#include "dem/particles.h"
#include "dem/plates.h"
#include "dem/scene.h"
#include "dem/snapshot.h"
#include "dem/team_handshake.h"

namespace gouge::dem {

/// Contacts of grains with the plates, kept in a few slots per grain keyed by (plate, feature), for the
/// grains that may touch a plate only (EngineState::near_plates), kSlots per near grain in near_plates'
/// order. (Slots for every grain would hold, at 40,000 grains, 7.7 MB of history of which a tenth is
/// used, and touch a new page and cache line per near grain per step; ReadRestart converts restart
/// files written with slots for every grain.)
struct PlateContactSlots {
  static constexpr int kSlots = 4;
  std::vector<std::int32_t> key;  ///< near * kSlots; -1 empty, else plate * 65536 + feature
  std::vector<double> history;    ///< near * kSlots * history_size
  void Resize(int near, int history_size) {
    key.assign(static_cast<std::size_t>(near) * kSlots, -1);
    history.assign(static_cast<std::size_t>(near) * kSlots * history_size, 0.0);
  }
  /// Near grain `to` takes the slots of near grain `from` of `old` (same history size).
  void Take(const PlateContactSlots& old, int from, int to, int history_size) {
    const auto h = static_cast<std::size_t>(history_size);
    for (std::size_t c = 0; c < kSlots; ++c) {
      key[to * kSlots + c] = old.key[from * kSlots + c];
      for (std::size_t k = 0; k < h; ++k) history[(to * kSlots + c) * h + k] = old.history[(from * kSlots + c) * h + k];
    }
  }
};

/// Everything that evolves in time; a restart file stores exactly this.
struct EngineState {
  Particles particles;
  PeriodicBox box;
  PlateState bottom, top;
  NeighborList list;
  std::vector<int> near_plates;  ///< grains that may touch a plate before the next rebuild
  PlateContactSlots plate_slots;
  double top_base_at_build = 0.0;
  std::int64_t step = 0;
  double time = 0.0;              ///< s
  DissipationLedger dissipation;  ///< cumulative, J
  double plate_work = 0.0;        ///< cumulative work of the plates on the grains, J
  double servo_integral = 0.0;    ///< integral part of the top-plate servo velocity, m/s
  /// time.rotation = "stable" only (else empty): 1 / I_eff per grain from the last force evaluation
  /// (dem/spin_inertia.h), used by both spin half kicks; in the grains' current order
  std::vector<double> inv_inertia_eff;
  /// Threaded steps: thread t of the team owns grains [team_blocks[t], team_blocks[t+1]). The force
  /// kernel sets the blocks at each evaluation (ForceKernelImpl::BalanceBlocks) and the engine's kicks
  /// follow them, so a grain's forces, velocity and position stay in one core's cache (a grain kicked
  /// on the other core than the one that summed its forces cost 1.7x the step). Not part of the state.
  std::vector<int> team_blocks;
  /// filled with inv_inertia_eff (stable-rotation kernels), used only with time.translation = "stable":
  /// 1 / m_eff per grain (dem/spin_inertia.h), for both velocity half kicks; in the grains' current order
  std::vector<double> inv_mass_eff;
  /// time.translation = "stable" only (else 0): the kinetic energy the scaled velocity update moves that
  /// the ledger's 1/2 m v^2 does not show, summed over every half kick of grain i: 1/2 (m_eff,i - m_i)
  /// (v'^2 - v^2), J (docs/theory/time-integration.md, "The stable translation"; the ledger books it next to the kinetic energy)
  double mass_scaling_work = 0.0;
};

/// Filled by the force kernel on sampling steps only (the recording instantiation).
struct StepRecord {
  int particle_contacts = 0;
  int plate_contacts = 0;
  int sliding = 0;
  int rolling_at_cap = 0;
  double elastic_energy = 0.0;          ///< J
  /// rolling dashpots below the cap: the sums of the scene's C_r and of the coefficient the scheme
  /// applies (ContactResult::dashpot_asked, dashpot_applied), N m s/rad, and their count
  int dashpot_contacts = 0;
  double dashpot_asked = 0.0;
  double dashpot_applied = 0.0;
  ContactSnapshot* contacts = nullptr;  ///< if set, every contact is appended
};

/// time.rolling_dashpot = "implicit": the spin solves since the kernel was made (dem/implicit_dashpot.h).
struct DashpotSolveStats {
  std::int64_t solves = 0;       ///< steps with at least one active dashpot
  std::int64_t iterations = 0;   ///< conjugate-gradient iterations over those solves
  int max_iterations = 0;        ///< the most one solve took
  std::int64_t unconverged = 0;  ///< solves that stopped at kDashpotMaxIterations
  std::int64_t contacts = 0;     ///< active dashpots summed over the solves
};

/// One instantiated contact kernel; see kernel_registry.cpp for the list of combinations.
class ForceKernel {
 public:
  virtual ~ForceKernel() = default;
  /// Zeroes and computes all contact forces and torques; fills `record` if given. With
  /// update_history = false (the set-up evaluation, as LAMMPS' shearupdate = 0) the springs are read
  /// but not advanced and nothing is added to the energy ledger.
  virtual void Compute(EngineState& state, StepRecord* record, bool update_history = true) const = 0;
  virtual int HistorySize() const = 0;
  /// time.rolling_dashpot = "implicit": the spin solves so far (else all zero)
  virtual DashpotSolveStats DashpotStats() const { return {}; }
  virtual std::string Name() const = 0;
  /// The pair loop the machine got: instruction-set copy and pair scan (for benchmark reports).
  virtual std::string LoopDescription() const = 0;
  /// OpenMP threads of the force loop; the results are bit-identical for every count.
  virtual void SetThreads(int threads) = 0;
  virtual int threads() const = 0;
  /// Threads > 1: microseconds per threaded evaluation each thread spent in each phase of the passes
  /// (force_kernel_impl.h TeamPasses), "" if none ran (for benchmark reports).
  virtual std::string TeamProfile() const = 0;
  /// Compute(state, nullptr) for threads() > 1 inside an enclosing parallel region (Engine::Step's), in
  /// two parts: PrepareTeam by one thread for a team of `team`, then, once the caller has made that
  /// visible to all (a barrier or a release-acquire handshake), ComputeInTeam by every thread of the team.
  /// No region of their own.
  virtual void PrepareTeam(EngineState& state, int team) const = 0;
  virtual void ComputeInTeam(EngineState& state) const = 0;
  /// After ComputeInTeam, in the same region: returns once the team's sums over all grains (the
  /// plates' forces, their work, the dissipation) are in `state`, for a thread that reads them before
  /// the region ends (Engine::StepPlain; the region's end publishes them too).
  virtual void AwaitTeamSums(const EngineState& state) const = 0;
  /// Thread t of the same region once its grains have moved: EarlyGhostsTicket before the step's
  /// handshake, FillEarlyGhosts with that ticket after handing in its displacements (while one thread
  /// decides and prepares): the copies of t's grains that other threads read in the coming
  /// ComputeInTeam, written ahead. A ticket of -1: nothing to write.
  virtual std::int64_t EarlyGhostsTicket(const EngineState& state, int t) const = 0;
  virtual void FillEarlyGhosts(const EngineState& state, int t, std::int64_t ticket) const = 0;
};

/// Builds a kernel for a scene with the engine's plate surfaces (Engine's default: MakeForceKernel).
using KernelFactory =
    std::function<std::unique_ptr<ForceKernel>(const Scene&, const PlateSurface&, const PlateSurface&)>;

/// The kernel for the scene's effects. Throws InputError if the combination is not registered.
std::unique_ptr<ForceKernel> MakeForceKernel(const Scene& scene, const PlateSurface& bottom,
                                             const PlateSurface& top);
/// The registered combinations, one per line (for error messages and `gouge check`).
std::string RegisteredKernels();
/// Tests and benchmarks only: the rolling kernel (spring, plus the dashpot if the scene enables
/// rolling_damping) whatever the scene's effects say, with the scene's mu_r and eta_r even if zero.
/// With mu_r = 0 it must give the trajectory of the kernel without rolling resistance.
std::unique_ptr<ForceKernel> MakeForcedRollingKernel(const Scene& scene, const PlateSurface& bottom,
                                                     const PlateSurface& top);

/// Re-lays a state's contact history (list and plate slots) from `from` to `to` doubles per contact,
/// keeping the first min(from, to) entries and zeroing the rest: the tangential spring comes first in
/// every law (contact_law.h), so a state of a law without rolling continues under a rolling kernel.
void WidenHistory(EngineState& state, int from, int to);

/// Where the step's wall time goes, accumulated over the engine's steps (steady clock), s.
struct StepProfile {
  double integrate = 0.0;  ///< both half kicks, the drift, wrap and the rebuild check
  double neighbor = 0.0;   ///< neighbour-list rebuilds (cell list, rows, history carry-over, plate lists)
  double force = 0.0;      ///< the force kernel (pairs and plates)
  std::int64_t steps = 0;
  std::int64_t builds = 0;
  double cell_test = 0.0;        ///< the cell-local rebuild test (part of integrate or neighbor above)
  std::int64_t cell_tests = 0;   ///< steps in which it ran (the global test had failed)
  StepProfile operator-(const StepProfile& o) const {
    return {integrate - o.integrate, neighbor - o.neighbor, force - o.force, steps - o.steps, builds - o.builds,
            cell_test - o.cell_test, cell_tests - o.cell_tests};
  }
};

class Engine {
 public:
  /// Takes grains already placed (insertion.h) and the plate positions; computes the first forces.
  Engine(const Scene& scene, Particles grains, double bottom_base_y, double top_base_y);
  /// Same with another kernel than the scene's (tests and benchmarks: MakeForcedRollingKernel).
  Engine(const Scene& scene, Particles grains, double bottom_base_y, double top_base_y,
         const KernelFactory& make_kernel);
  /// Restores from a saved state (restart.h).
  Engine(const Scene& scene, EngineState state);
  Engine(const Scene& scene, EngineState state, const KernelFactory& make_kernel);

  /// One velocity-Verlet step. If record is given, the recording kernel runs and fills it.
  void Step(StepRecord* record = nullptr);
  /// Plain steps (no record) one after the other, at least one, each followed by next(), until next()
  /// says false: the trajectory of Step() called in a loop, bit for bit. On the calling thread, next()
  /// sees the step's plate forces, step count, time and the plates (and may set the plates'
  /// velocities, the servo's work), but not the grains: with threads, the others may still be
  /// kicking theirs (it must leave for that: return false, then read them). With threads the steps
  /// share one parallel region, so that a step costs no fork and join. An exception from next() ends
  /// the steps and comes out of StepPlain.
  void StepPlain(const std::function<bool()>& next);

  EngineState& state() { return state_; }
  const EngineState& state() const { return state_; }
  const Scene& scene() const { return scene_; }
  const PlateSurface& bottom_surface() const { return bottom_surface_; }
  const PlateSurface& top_surface() const { return top_surface_; }
  const ForceKernel& kernel() const { return *kernel_; }
  /// OpenMP threads of the step (default: dem::Threads() when the engine was built, threads.h).
  /// The trajectory is bit-identical for every count.
  void set_threads(int threads);
  int threads() const { return threads_; }
  const StepProfile& profile() const { return profile_; }
  /// Re-sorts the grains by cell (NeighborList::SpatialOrder) at every neighbour rebuild (default on):
  /// partners sit close in memory, which keeps the cost per grain flat for large layers. Changes the
  /// summation order, not the physics; ids keep the original numbering and MakeSnapshot restores it.
  void set_reorder(bool on) { reorder_ = on; }
  bool reorder() const { return reorder_; }
  /// The cell-local rebuild test after the global one (default on; NeedsRebuild). Off: the list is
  /// rebuilt as soon as the two largest displacements anywhere sum to the skin (the global test alone;
  /// tests and benchmarks compare the two).
  void set_local_rebuild_test(bool on) { local_rebuild_test_ = on; }
  bool local_rebuild_test() const { return local_rebuild_test_; }

  /// Layer height: distance between the plates' mean surfaces, m.
  double LayerHeight() const;
  /// Kinetic energy, translational and rotational, J.
  double TranslationalEnergy() const;
  double RotationalEnergy() const;
  /// The full picture for homogenize/: the grains now, and the contacts recorded by the last
  /// Step(record) whose record.contacts pointed at `contacts`. Grains are listed in id order and the
  /// contacts' p, q refer to that order, whatever order the engine keeps them in.
  Snapshot MakeSnapshot(int stage, double strain, ContactSnapshot contacts) const;

 private:
  void RebuildLists();
  void Initialise();
  /// Step's two paths: one thread (or a recording step), and one parallel region for the whole step.
  void StepSerial(StepRecord* record);
  /// One step (next null: Step's), or StepPlain's steps while next() says so.
  void StepInTeam(const std::function<bool()>* next);
  void CountStep();  ///< the step's number, time and profile count, once its forces are in
  using TimePoint = std::chrono::steady_clock::time_point;
  /// The end of a step's work (after every kick): gravity's and the kicks' work booked, and the times
  /// of its phases (t0 start, t1 rebuild decided, t2 list ready, t3 forces in) added to the profile.
  void CloseStep(TimePoint t0, TimePoint t1, TimePoint t2, TimePoint t3);
  /// What the two largest displacements since the build (and the top plate's) say about the list.
  enum class Verdict { kKeep, kRebuild, kAskCells };
  Verdict NeedsRebuild(double first, double second) const;
  bool CellsSayRebuild(double first, double second);  ///< the cell-local test (one thread), timed
  /// The plate half of the test grain by grain: may a grain outside near_plates have reached a plate?
  bool PlateMayHaveBeenReached(double plate_moved) const;
  /// The plates' tips and the band within the skin of them that makes a grain near (near_plates), for
  /// the top plate at top_base_y: one definition for the build and for the rebuild test.
  struct PlateBand {
    double bottom_tips, top_tips, bottom_reach, top_reach;
    bool Near(double y, double r) const { return y - r < bottom_reach || y + r > top_reach; }
  };
  PlateBand NearPlateBand(double top_base_y) const;
  /// The approach that may close a gap of one skin: the skin less a margin for the displacements' round-off.
  double RebuildReach() const { return (1.0 - 1e-9) * scene_.skin; }
  void MovePlates();                                     ///< the plates' drift of the step
  void AddGravityWork();                                 ///< gravity's work of the step into the ledger
  void ThrowIfNoGrid() const;                            ///< after RebuildLists, outside any parallel region
  const std::vector<double>& SpinInverseInertia() const;  ///< 1 / I of the spin kicks (rotation scheme)
  const std::vector<double>& TranslationInverseMass() const;  ///< 1 / m of the velocity kicks (translation scheme)
  double* BeginKickWork();  ///< stable translation: zeroed per-grain kick work (else nullptr)
  void EndKickWork();       ///< adds the step's kick work to EngineState::mass_scaling_work

  Scene scene_;
  PlateSurface bottom_surface_, top_surface_;
  std::unique_ptr<ForceKernel> kernel_;
  EngineState state_;
  int threads_ = 1;
  bool reorder_ = true;
  bool local_rebuild_test_ = true;
  // StepInTeam: the meeting after the kick and drift (sized for threads_), and the step's tick
  std::unique_ptr<TeamHandshake> handshake_;
  std::int64_t team_tick_ = 0;
  StepProfile profile_;
  // scratch of the re-sort (kept: no allocation per rebuild)
  std::vector<int> order_;
  std::vector<std::uint64_t> order_keys_;
  const std::vector<int>* resort_ = nullptr;  // &order_ if the last rebuild re-sorted the grains
  Particles particles_scratch_;
  PlateContactSlots slots_scratch_;      // the plate slots of the last build (RebuildLists)
  std::vector<int> near_scratch_;         // near_plates of the last build
  std::vector<int> near_rank_;            // per grain before the re-sort: its rank in near_scratch_, or -1
  // stable translation: each grain's share of the step's mass-scaling work (summed in index order)
  std::vector<double> kick_work_;
  // each grain's squared displacement since the build, written by the step's kick-drift pass (every
  // thread its own grains) and read by the cell-local rebuild test of the same step
  std::vector<double> moved2_;
};

}  // namespace gouge::dem
