// The implicit rolling dashpot (time.rolling_dashpot = "implicit"; docs/theory/time-integration.md,
// "The implicit rolling dashpot"). After the contact pass every touching contact below its rolling cap
// has left its dashpot coefficient C_r and normal n in its history (ContactLaw::Evaluate); with the
// other torques T already summed and the half-step spins w, the solve finds the spins w' the next
// kicks give when the dashpot moments act on w' itself:
//   (M + dt C) w' = M w + dt T,   C = sum over contacts of C_r P_n (x) L_c,  P_n = 1 - n n^T,
// L_c the contact's graph Laplacian (a plate contact: its grain's diagonal only), M the kicks' spin
// inertias. The matrix is symmetric positive definite for every dt; preconditioned conjugate gradients
// (3x3 block-Jacobi) solve it to the relative tolerance kDashpotTolerance, and the moments
// -C_r P_n (w'_i - w'_j) are added to the torques and booked as rolling_viscous dissipation. A scene
// without the rolling dashpot never builds this class.
#pragma once

#include <cstdint>
#include <vector>

#include "dem/engine.h"

namespace gouge::dem {

/// The solve stops once |r| <= kDashpotTolerance |dt C w'| (r the residual of the system above):
/// the moments then differ from -C_r P_n (w'_i - w'_j) of the exact solution by about this fraction.
inline constexpr double kDashpotTolerance = 1e-6;
/// An iteration cap far above what the tolerance takes (tens, bench/dashpot_schemes.py); a solve that
/// hits it keeps its last iterate, which still only dissipates, and is counted.
inline constexpr int kDashpotMaxIterations = 200;

class ImplicitDashpotSolver {
 public:
  /// One step: gathers the records (history layout: `history_size` doubles per contact, the record
  /// at `record_offset`), solves, adds the moments to p.t and the dissipation to s.dissipation.
  /// inv_inertia: the kicks' 1 / I per grain (particles' or the stable rotation's 1 / I_eff).
  void Solve(EngineState& s, double dt, int history_size, int record_offset, const std::vector<double>& inv_inertia);

  const DashpotSolveStats& stats() const { return stats_; }

 private:
  void Gather(const EngineState& s, int history_size, int record_offset);
  /// y = A x for the gathered contacts (A = M + dt C)
  void Apply(const std::vector<double>& x, std::vector<double>& y, double dt) const;

  // the grains the active dashpots of this step touch (grains_[a] is solve index a's grain; local_ the
  // inverse, -1 between solves), and the dashpots: solve indices (j = -1: a plate), coefficient, normal
  std::vector<int> grains_, local_;
  std::vector<int> ci_, cj_;
  std::vector<double> cc_, cn_;
  std::vector<double> inertia_;                // M per solve grain, kg m^2
  std::vector<double> precond_;                // inverse of each solve grain's 3x3 diagonal block (9 each)
  std::vector<double> b_, x_, r_, z_, d_, q_;  // CG vectors, 3 per solve grain
  DashpotSolveStats stats_;
};

}  // namespace gouge::dem
