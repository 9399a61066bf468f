// The 1D Cosserat shear layer on a PETSc DMDA (docs/theory/cosserat.md): P1 elements for u_x, u_y,
// omega_z, 2-point Gauss quadrature with a full material state per point, residual and consistent
// Jacobian assembled element by element over ghosted local vectors, SNES Newton with a
// backtracking line search and LU. PETSc errors become exceptions at the public methods.
#pragma once

#include <petscdmda.h>
#include <petscsnes.h>

#include <string>
#include <vector>

#include "cosserat/material.h"

namespace gouge::cosserat {

/// Rotation condition at a plate (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection).
enum class RotationBc {
  kLocked,  ///< omega_z = 0 (grains locked by rough plates)
  kFollow,  ///< omega_z = Omega_z (grains follow the continuum rotation)
  kFree,    ///< mu_zy = 0 (natural condition)
  kRatio,   ///< omega_z = eta Omega_z
};

/// Everything the layer needs, resolved (params.json + solver settings).
struct LayerSetup {
  Material material;                         ///< constitutive constants
  double height = 0;                         ///< H0, m
  double normal_stress = 0;                  ///< P, Pa (compression positive)
  double K0 = 1;                             ///< initial sigma_xx / sigma_yy, -
  int cells = 0;                             ///< number of P1 elements N
  RotationBc rotation_bottom = RotationBc::kLocked;  ///< condition at y = 0
  RotationBc rotation_top = RotationBc::kLocked;     ///< condition at y = H0
  double eta_bottom = 0, eta_top = 0;        ///< ratios for kRatio (kFollow uses 1), -
  double imperfection = 0;                   ///< relative reduction of the initial friction, -
  double imperfection_y0 = 0;                ///< centre of the imperfection, m
  double imperfection_width = 0;             ///< Gaussian standard deviation, m (0: none)
  double rtol = 1e-10;                       ///< relative residual tolerance
  double atol = 0;                           ///< absolute residual tolerance, Pa (0: 1e-11 P)
  int max_iterations = 30;                   ///< Newton iterations per solve
  std::string options_prefix = "cosserat_";  ///< PETSc options prefix
};

/// Outcome of one Newton solve.
struct SolveInfo {
  bool converged = false;           ///< SNES converged reason > 0
  int iterations = 0;               ///< Newton iterations
  int reason = 0;                   ///< SNESConvergedReason
  std::string reason_name;          ///< its name
  std::vector<double> residuals;    ///< residual norm history, first = initial
  int apex_points = 0;              ///< integration points returned to the apex
};

/// Plate response of the committed state.
struct Response {
  double U = 0;             ///< bottom displacement, m
  double tau = 0;           ///< -sigma_xy from the reaction at the top plate, Pa
  double sigma_n = 0;       ///< -sigma_yy in the top element, Pa
  double height = 0;        ///< H = H0 + u_y(H0), m
  double work_external = 0; ///< accumulated external work per area, J/m^2
  double energy_elastic = 0;///< elastic energy change since the start, J/m^2
  double dissipation = 0;   ///< accumulated sigma_{n+1}:dgamma^p + mu:dkappa^p, J/m^2
  double dissipation_rolling = 0;  ///< the couple-stress part of it, J/m^2
  double dissipation_mid = 0;      ///< midpoint-stress dissipation (closes the energy balance), J/m^2
  int plastic_points = 0;   ///< integration points that yielded in the last step
  int apex_points = 0;      ///< integration points at the apex
  double max_gp_eq = 0;     ///< largest equivalent plastic strain, -
};

/// Profiles of the committed state, complete on rank 0 (empty elsewhere).
struct Profile {
  std::vector<double> y;          ///< node heights, m
  std::vector<double> ux, uy, omega;  ///< nodal u_x (m), u_y (m), omega_z (rad)
  std::vector<double> vx;         ///< nodal du_x/dU of the last step (velocity over plate velocity), -
  std::vector<double> y_gp;       ///< integration point heights, m
  std::vector<double> omega_gp, Omega_gp;  ///< omega_z and Omega_z = -u_x'/2 at the points, rad
  std::vector<double> gp_eq;      ///< equivalent plastic strain, -
  std::vector<double> dgp_eq;     ///< its increment over the last step divided by dU/H0, -
  std::vector<double> sigma;      ///< 9 per point, row-major, Pa
  std::vector<double> mu;         ///< 9 per point, row-major, N/m
  std::vector<double> gamma_p;    ///< 9 per point, -
  std::vector<double> kappa_p;    ///< 9 per point, 1/m
  std::vector<double> dissipation_density;  ///< accumulated dissipation per volume, J/m^3
};

class Layer1D {
 public:
  /// Creates the DMDA, the SNES and the initial state (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection) on `comm`.
  Layer1D(MPI_Comm comm, const LayerSetup& setup);
  ~Layer1D();
  Layer1D(const Layer1D&) = delete;
  Layer1D& operator=(const Layer1D&) = delete;

  /// Duration of the next step, s: the plastic rate of the mu(I) law is its increment over dt.
  void SetTimeStep(double dt) { dt_ = dt; }
  /// Solves for bottom displacement U (m) from the committed state; the state is not committed.
  SolveInfo Solve(double U);
  /// Accepts the last converged solve as the new committed state.
  void Commit();
  /// Response of the committed state.
  Response Measure() const;
  /// Gathers profiles of the committed state onto rank 0.
  Profile GatherProfile() const;
  /// Mesh spacing, m.
  double Spacing() const { return h_; }
  /// The setup in use.
  const LayerSetup& Setup() const { return setup_; }
  /// Rank in the layer's communicator.
  int Rank() const { return rank_; }
  /// The SNES (for tests that inspect or configure it).
  SNES Snes() const { return snes_; }

 private:
  struct GaussPoint {
    PointState state;           // committed material state
    double g_xy = 0, g_yx = 0, g_yy = 0, k_zy = 0;  // committed total strain components
    double imperfection = 0;    // relative friction reduction at this point
    double dgp_last = 0;        // gamma^p_eq increment of the last committed step
    double dissipation = 0;     // accumulated dissipation density, J/m^3
    bool plastic_last = false;  // yielded in the last committed step
  };
  struct Node {
    PetscScalar ux, uy, omega;
  };
  // Internal forces and values at nodes 0 and N of one solution (global).
  struct Boundary {
    double f0[3] = {0, 0, 0}, fn[3] = {0, 0, 0}, u0[3] = {0, 0, 0}, un[3] = {0, 0, 0};
  };

  static PetscErrorCode FormFunctionLocal(DMDALocalInfo* info, void* x, void* f, void* ctx);
  static PetscErrorCode FormJacobianLocal(DMDALocalInfo* info, void* x, Mat a, Mat p, void* ctx);

  PetscErrorCode Create();
  PetscErrorCode SolveImpl(double U, SolveInfo* out);
  PetscErrorCode CommitImpl();
  PetscErrorCode InternalForces(Vec x, Boundary* out) const;
  // Element residual (6) and optionally stiffness (36, row-major) at the current iterate; counts
  // apex returns into *apex when given.
  void Element(int e, const Node& a, const Node& b, double* re, double* ke, int* apex) const;
  int LocalElement(int e) const { return e - e_lo_; }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  LayerSetup setup_;
  double h_ = 0;                 // element length, m
  double U_trial_ = 0;           // bottom displacement of the current solve, m
  double dt_ = 0;                // duration of the current step, s (rate law only)
  double U_committed_ = 0, U_previous_ = 0;
  DM da_ = nullptr;
  SNES snes_ = nullptr;
  Vec x_ = nullptr;              // current iterate / solution
  Vec x_committed_ = nullptr;    // committed solution
  Vec x_previous_ = nullptr;     // solution committed before that
  int e_lo_ = 0, e_hi_ = 0;      // elements whose state this rank keeps (owned + one ghost)
  int xs_ = 0, xm_ = 0;          // owned nodes
  std::vector<GaussPoint> gauss_;  // 2 per kept element
  bool have_previous_ = false;
  bool solved_ = false;
  // Energy bookkeeping (global sums, identical on all ranks).
  double work_external_ = 0, dissipation_ = 0, dissipation_rolling_ = 0, dissipation_mid_ = 0;
  double elastic_initial_ = 0, elastic_current_ = 0;
  int plastic_points_ = 0, apex_points_ = 0;
  double max_gp_eq_ = 0;
  Boundary boundary_committed_;     // of the committed solution
  std::vector<PetscReal> history_;  // SNES residual history buffer
  int apex_count_ = 0;              // apex returns in the last residual evaluation
};

}  // namespace gouge::cosserat
