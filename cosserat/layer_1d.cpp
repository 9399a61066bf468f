#include "cosserat/layer_1d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "cosserat/errors.h"

namespace gouge::cosserat {

namespace {

constexpr int kDof = 3;  // u_x, u_y, omega_z per node
const double kGauss = 1.0 / std::sqrt(3.0);

// The three components of a node, for MatSetValuesStencil.
MatStencil Stencil(int node, int c) {
  MatStencil s;
  s.i = node;
  s.j = 0;
  s.k = 0;
  s.c = c;
  return s;
}

}  // namespace

Layer1D::Layer1D(MPI_Comm comm, const LayerSetup& setup) : comm_(comm), setup_(setup) {
  if (setup_.cells < 2) throw std::invalid_argument("cosserat: the layer needs at least 2 cells");
  if (!(setup_.height > 0)) throw std::invalid_argument("cosserat: layer height must be positive");
  CheckPetsc(Create(), "creating the Cosserat layer");
}

Layer1D::~Layer1D() {
  SNESDestroy(&snes_);
  VecDestroy(&x_);
  VecDestroy(&x_committed_);
  VecDestroy(&x_previous_);
  DMDestroy(&da_);
}

PetscErrorCode Layer1D::Create() {
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank_));
  PetscCallMPI(MPI_Comm_size(comm_, &size_));
  const int n = setup_.cells;
  h_ = setup_.height / n;
  // One 1D DMDA, N + 1 nodes, 3 dof, stencil width 1, no periodicity (docs/theory/cosserat.md#discretisation-and-solution).
  PetscCall(DMDACreate1d(comm_, DM_BOUNDARY_NONE, n + 1, kDof, 1, nullptr, &da_));
  PetscCall(DMSetOptionsPrefix(da_, setup_.options_prefix.c_str()));
  PetscCall(DMSetFromOptions(da_));
  PetscCall(DMSetUp(da_));
  PetscCall(DMDASetFieldName(da_, 0, "u_x"));
  PetscCall(DMDASetFieldName(da_, 1, "u_y"));
  PetscCall(DMDASetFieldName(da_, 2, "omega_z"));
  PetscCall(DMDASetUniformCoordinates(da_, 0.0, setup_.height, 0, 0, 0, 0));
  PetscInt xs, xm, mx;
  PetscCall(DMDAGetCorners(da_, &xs, nullptr, nullptr, &xm, nullptr, nullptr));
  PetscCall(DMDAGetInfo(da_, nullptr, &mx, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                        nullptr, nullptr, nullptr, nullptr, nullptr));
  PetscCheck(mx == n + 1, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "-%sda_grid_x must not change the mesh (got %d nodes, expected %d)",
             setup_.options_prefix.c_str(), (int)mx, n + 1);
  xs_ = static_cast<int>(xs);
  xm_ = static_cast<int>(xm);
  e_lo_ = std::max(xs_ - 1, 0);
  e_hi_ = std::min(xs_ + xm_, n);

  // Initial state (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection): sigma_yy = -P, sigma_xx = sigma_zz = -K0 P, mu = 0, gamma^p = 0.
  const double P = setup_.normal_stress;
  PointState initial;
  initial.sigma.setZero();
  initial.sigma(0, 0) = -setup_.K0 * P;
  initial.sigma(1, 1) = -P;
  initial.sigma(2, 2) = -setup_.K0 * P;
  gauss_.assign(2 * (e_hi_ - e_lo_), GaussPoint{});
  double energy = 0;
  for (int e = e_lo_; e < e_hi_; ++e) {
    for (int g = 0; g < 2; ++g) {
      GaussPoint& gp = gauss_[2 * LocalElement(e) + g];
      gp.state = initial;
      const double y = (e + 0.5 + 0.5 * (g == 0 ? -kGauss : kGauss)) * h_;
      if (setup_.imperfection_width > 0) {
        const double z = (y - setup_.imperfection_y0) / setup_.imperfection_width;
        gp.imperfection = setup_.imperfection * std::exp(-0.5 * z * z);
      }
      if (e >= xs_ && e < xs_ + xm_) energy += 0.5 * h_ * ElasticEnergy(setup_.material, gp.state.sigma, gp.state.mu);
    }
  }
  PetscCallMPI(MPI_Allreduce(&energy, &elastic_initial_, 1, MPI_DOUBLE, MPI_SUM, comm_));
  elastic_current_ = elastic_initial_;
  const double f0 = YieldFunction(setup_.material, initial.sigma, initial.mu, 0.0, 0.0);
  PetscCheck(f0 <= 1e-12 * P, comm_, PETSC_ERR_ARG_OUTOFRANGE,
             "initial stress (K0 = %g) already violates the yield condition (F = %g Pa)", setup_.K0, f0);

  PetscCall(DMCreateGlobalVector(da_, &x_));
  PetscCall(VecDuplicate(x_, &x_committed_));
  PetscCall(VecDuplicate(x_, &x_previous_));
  PetscCall(VecSet(x_, 0.0));
  PetscCall(VecSet(x_committed_, 0.0));
  PetscCall(VecSet(x_previous_, 0.0));

  // SNES: Newton, backtracking line search, direct LU; everything overridable with -cosserat_*.
  PetscCall(SNESCreate(comm_, &snes_));
  PetscCall(SNESSetOptionsPrefix(snes_, setup_.options_prefix.c_str()));
  PetscCall(SNESSetDM(snes_, da_));
  PetscCall(DMDASNESSetFunctionLocal(da_, INSERT_VALUES, &Layer1D::FormFunctionLocal, this));
  PetscCall(DMDASNESSetJacobianLocal(da_, &Layer1D::FormJacobianLocal, this));
  PetscCall(SNESSetType(snes_, SNESNEWTONLS));
  SNESLineSearch ls;
  PetscCall(SNESGetLineSearch(snes_, &ls));
  PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBT));
  KSP ksp;
  PC pc;
  PetscCall(SNESGetKSP(snes_, &ksp));
  PetscCall(KSPSetType(ksp, KSPPREONLY));
  PetscCall(KSPGetPC(ksp, &pc));
  // The matrix is banded and small: LU on one rank, the same sequential LU replicated on several
  // (PCREDUNDANT), so that 1 and 2 ranks give the same answer.
  PetscCall(PCSetType(pc, size_ == 1 ? PCLU : PCREDUNDANT));
  // Residual rows of u are in Pa (int sigma N' dy). An absolute tolerance of 1e-12 P H0 would, for a
  // mm-thick layer, lie below the round-off of the assembly (~1e-16 P sqrt(3N)) and make small cut
  // steps fail in the line search; 1e-11 P keeps five decades above round-off
  // (docs/theory/cosserat.md, "Discretisation and solution").
  const double atol = setup_.atol > 0 ? setup_.atol : 1e-11 * P;
  PetscCall(SNESSetTolerances(snes_, atol, setup_.rtol, 1e-14, setup_.max_iterations, 100000));
  PetscCall(SNESSetFromOptions(snes_));
  history_.assign(1000, 0.0);
  PetscCall(SNESSetConvergenceHistory(snes_, history_.data(), nullptr, (PetscInt)history_.size(), PETSC_TRUE));

  Boundary b;
  PetscCall(InternalForces(x_committed_, &b));
  boundary_committed_ = b;
  PetscFunctionReturn(0);
}

void Layer1D::Element(int e, const Node& a, const Node& b, double* re, double* ke,
                      int* apex) const {
  const Material& m = setup_.material;
  const double h = h_;
  const double dn[2] = {-1.0 / h, 1.0 / h};
  for (int i = 0; i < 6; ++i) re[i] = 0;
  if (ke) for (int i = 0; i < 36; ++i) ke[i] = 0;
  for (int g = 0; g < 2; ++g) {
    const double xi = g == 0 ? -kGauss : kGauss;
    const double n[2] = {0.5 * (1 - xi), 0.5 * (1 + xi)};
    const double w = 0.5 * h;
    const GaussPoint& gp = gauss_[2 * LocalElement(e) + g];
    const double dux = (b.ux - a.ux) / h, duy = (b.uy - a.uy) / h, dw = (b.omega - a.omega) / h;
    const double om = n[0] * a.omega + n[1] * b.omega;
    // 3.1: gamma_xy = u_x' + omega, gamma_yx = -omega, gamma_yy = u_y', kappa_zy = omega'.
    Tensor dg = Tensor::Zero(), dk = Tensor::Zero();
    dg(0, 1) = dux + om - gp.g_xy;
    dg(1, 0) = -om - gp.g_yx;
    dg(1, 1) = duy - gp.g_yy;
    dk(2, 1) = dw - gp.k_zy;
    const ReturnResult r = ReturnMap(m, gp.state, dg, dk, gp.imperfection, dt_);
    if (r.apex && apex) ++*apex;
    const double s[4] = {r.state.sigma(0, 1), r.state.sigma(1, 0), r.state.sigma(1, 1), r.state.mu(2, 1)};
    // B_a maps (u_x, u_y, omega) of node a to (gamma_xy, gamma_yx, gamma_yy, kappa_zy).
    double bm[2][4][3];
    for (int k = 0; k < 2; ++k) {
      const double bk[4][3] = {{dn[k], 0, n[k]}, {0, 0, -n[k]}, {0, dn[k], 0}, {0, 0, dn[k]}};
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 3; ++j) bm[k][i][j] = bk[i][j];
    }
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 3; ++j) {
        double v = 0;
        for (int i = 0; i < 4; ++i) v += bm[k][i][j] * s[i];
        re[3 * k + j] += w * v;
      }
    if (ke) {
      const Eigen::Matrix4d d = LayerTangent(m, r);
      for (int ka = 0; ka < 2; ++ka)
        for (int ja = 0; ja < 3; ++ja)
          for (int kb = 0; kb < 2; ++kb)
            for (int jb = 0; jb < 3; ++jb) {
              double v = 0;
              for (int i = 0; i < 4; ++i)
                for (int l = 0; l < 4; ++l) v += bm[ka][i][ja] * d(i, l) * bm[kb][l][jb];
              ke[(3 * ka + ja) * 6 + 3 * kb + jb] += w * v;
            }
    }
  }
}

PetscErrorCode Layer1D::FormFunctionLocal(DMDALocalInfo* info, void* xv, void* fv, void* ctx) {
  PetscFunctionBeginUser;
  auto* self = static_cast<Layer1D*>(ctx);
  const Node* x = static_cast<const Node*>(xv);
  Node* f = static_cast<Node*>(fv);
  const int n = self->setup_.cells;
  const int xs = info->xs, xe = info->xs + info->xm;
  for (int i = info->gxs; i < info->gxs + info->gxm; ++i) {
    if (!std::isfinite(x[i].ux) || !std::isfinite(x[i].uy) || !std::isfinite(x[i].omega)) {
      PetscCall(SNESSetFunctionDomainError(self->snes_));
      PetscFunctionReturn(0);
    }
  }
  for (int i = xs; i < xe; ++i) f[i].ux = f[i].uy = f[i].omega = 0;
  int apex = 0;
  double re[6];
  for (int e = self->e_lo_; e < self->e_hi_; ++e) {
    self->Element(e, x[e], x[e + 1], re, nullptr, &apex);
    if (e >= xs && e < xe) {
      f[e].ux += re[0];
      f[e].uy += re[1];
      f[e].omega += re[2];
    }
    if (e + 1 >= xs && e + 1 < xe) {
      f[e + 1].ux += re[3];
      f[e + 1].uy += re[4];
      f[e + 1].omega += re[5];
    }
  }
  self->apex_count_ = apex;
  const auto& s = self->setup_;
  const bool classical = s.material.Classical();
  // Traction sigma_yy = -P on the top (docs/theory/cosserat.md#balance-equations-and-weak-form): the weak form adds +P delta u_y(H0).
  if (n >= xs && n < xe) f[n].uy += s.normal_stress;
  // Dirichlet rows u - ubar with unit diagonal, rotation rows (docs/theory/cosserat.md#boundary-conditions-initial-state-imperfection, docs/theory/cosserat.md#discretisation-and-solution).
  auto rotation_row = [&](int node, int other, RotationBc bc, double eta, double* row) {
    const double sgn = node == 0 ? 1.0 : -1.0;  // u_x' over the boundary element
    const double dudy = sgn * (x[other].ux - x[node].ux) / self->h_;
    switch (bc) {
      case RotationBc::kLocked: *row = x[node].omega; break;
      case RotationBc::kFollow: *row = x[node].omega + 0.5 * dudy; break;
      case RotationBc::kRatio: *row = x[node].omega + eta * 0.5 * dudy; break;
      case RotationBc::kFree: break;
    }
  };
  if (xs == 0) {
    f[0].ux = x[0].ux - self->U_trial_;
    f[0].uy = x[0].uy;
    if (!classical) rotation_row(0, 1, s.rotation_bottom, s.eta_bottom, &f[0].omega);
  }
  if (n >= xs && n < xe) {
    f[n].ux = x[n].ux;
    if (!classical) rotation_row(n, n - 1, s.rotation_top, s.eta_top, &f[n].omega);
  }
  // Classical limit: omega is dropped (identity rows).
  if (classical)
    for (int i = xs; i < xe; ++i) f[i].omega = x[i].omega;
  PetscFunctionReturn(0);
}

PetscErrorCode Layer1D::FormJacobianLocal(DMDALocalInfo* info, void* xv, Mat a, Mat p, void* ctx) {
  PetscFunctionBeginUser;
  auto* self = static_cast<Layer1D*>(ctx);
  const Node* x = static_cast<const Node*>(xv);
  const int n = self->setup_.cells;
  const int xs = info->xs, xe = info->xs + info->xm;
  // Row buffer per owned node: 3 rows x (3 neighbour nodes x 3 dof), column node = i - 1 + slot.
  std::vector<double> rows(static_cast<size_t>(info->xm) * 27, 0.0);
  auto at = [&](int node, int r, int col_node, int c) -> double& {
    return rows[static_cast<size_t>(node - xs) * 27 + r * 9 + (col_node - node + 1) * 3 + c];
  };
  double re[6], ke[36];
  for (int e = self->e_lo_; e < self->e_hi_; ++e) {
    self->Element(e, x[e], x[e + 1], re, ke, nullptr);
    for (int la = 0; la < 2; ++la) {
      const int node = e + la;
      if (node < xs || node >= xe) continue;
      for (int r = 0; r < 3; ++r)
        for (int lb = 0; lb < 2; ++lb)
          for (int c = 0; c < 3; ++c) at(node, r, e + lb, c) += ke[(3 * la + r) * 6 + 3 * lb + c];
    }
  }
  const auto& s = self->setup_;
  const bool classical = s.material.Classical();
  auto clear_row = [&](int node, int r) {
    for (int k = 0; k < 9; ++k) rows[static_cast<size_t>(node - xs) * 27 + r * 9 + k] = 0.0;
  };
  auto rotation_row = [&](int node, int other, RotationBc bc, double eta) {
    if (bc == RotationBc::kFree) return;
    clear_row(node, 2);
    at(node, 2, node, 2) = 1.0;
    const double factor = bc == RotationBc::kLocked ? 0.0 : (bc == RotationBc::kFollow ? 1.0 : eta);
    const double sgn = node == 0 ? 1.0 : -1.0;
    at(node, 2, other, 0) += factor * 0.5 * sgn / self->h_;
    at(node, 2, node, 0) -= factor * 0.5 * sgn / self->h_;
  };
  if (xs == 0) {
    clear_row(0, 0);
    at(0, 0, 0, 0) = 1.0;
    clear_row(0, 1);
    at(0, 1, 0, 1) = 1.0;
    if (!classical) rotation_row(0, 1, s.rotation_bottom, s.eta_bottom);
  }
  if (n >= xs && n < xe) {
    clear_row(n, 0);
    at(n, 0, n, 0) = 1.0;
    if (!classical) rotation_row(n, n - 1, s.rotation_top, s.eta_top);
  }
  if (classical)
    for (int i = xs; i < xe; ++i) {
      clear_row(i, 2);
      at(i, 2, i, 2) = 1.0;
    }
  for (int i = xs; i < xe; ++i) {
    MatStencil row[3], col[9];
    double vals[27];
    int ncol = 0;
    const int first = std::max(i - 1, 0), last = std::min(i + 1, n);
    for (int j = first; j <= last; ++j)
      for (int c = 0; c < 3; ++c) col[ncol++] = Stencil(j, c);
    for (int r = 0; r < 3; ++r) {
      row[r] = Stencil(i, r);
      int k = 0;
      for (int j = first; j <= last; ++j)
        for (int c = 0; c < 3; ++c) vals[r * ncol + k++] = at(i, r, j, c);
    }
    PetscCall(MatSetValuesStencil(p, 3, row, ncol, col, vals, INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(p, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(p, MAT_FINAL_ASSEMBLY));
  if (a != p) {
    PetscCall(MatAssemblyBegin(a, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(a, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Layer1D::InternalForces(Vec xg, Boundary* out) const {
  PetscFunctionBeginUser;
  const int n = setup_.cells;
  Vec xl;
  PetscCall(DMGetLocalVector(da_, &xl));
  PetscCall(DMGlobalToLocalBegin(da_, xg, INSERT_VALUES, xl));
  PetscCall(DMGlobalToLocalEnd(da_, xg, INSERT_VALUES, xl));
  const Node* x;
  PetscCall(DMDAVecGetArrayRead(da_, xl, &x));
  double local[12] = {0};
  double re[6];
  if (xs_ == 0) {
    Element(0, x[0], x[1], re, nullptr, nullptr);
    for (int c = 0; c < 3; ++c) local[c] = re[c];
    local[6] = x[0].ux;
    local[7] = x[0].uy;
    local[8] = x[0].omega;
  }
  if (n >= xs_ && n < xs_ + xm_) {
    Element(n - 1, x[n - 1], x[n], re, nullptr, nullptr);
    for (int c = 0; c < 3; ++c) local[3 + c] = re[3 + c];
    local[9] = x[n].ux;
    local[10] = x[n].uy;
    local[11] = x[n].omega;
  }
  PetscCall(DMDAVecRestoreArrayRead(da_, xl, &x));
  PetscCall(DMRestoreLocalVector(da_, &xl));
  double global[12];
  PetscCallMPI(MPI_Allreduce(local, global, 12, MPI_DOUBLE, MPI_SUM, comm_));
  for (int c = 0; c < 3; ++c) {
    out->f0[c] = global[c];
    out->fn[c] = global[3 + c];
    out->u0[c] = global[6 + c];
    out->un[c] = global[9 + c];
  }
  PetscFunctionReturn(0);
}

SolveInfo Layer1D::Solve(double U) {
  SolveInfo info;
  CheckPetsc(SolveImpl(U, &info), "solving a load step");
  return info;
}

PetscErrorCode Layer1D::SolveImpl(double U, SolveInfo* out) {
  PetscFunctionBeginUser;
  U_trial_ = U;
  // Predictor: extrapolate the last increment (exact for a linear response), else the committed state.
  // Without a previous increment, spread the increment uniformly over the height (simple shear),
  // so that the first iterate does not load the bottom element alone.
  PetscCall(VecCopy(x_committed_, x_));
  if (have_previous_ && U_committed_ != U_previous_) {
    const double s = (U - U_committed_) / (U_committed_ - U_previous_);
    PetscCall(VecAXPY(x_, s, x_committed_));
    PetscCall(VecAXPY(x_, -s, x_previous_));
  } else {
    Node* x;
    PetscCall(DMDAVecGetArray(da_, x_, &x));
    const double du = U - U_committed_;
    for (int i = xs_; i < xs_ + xm_; ++i) {
      x[i].ux += du * (1.0 - static_cast<double>(i) / setup_.cells);
      if (setup_.rotation_bottom != RotationBc::kLocked && !setup_.material.Classical())
        x[i].omega += 0.5 * du / setup_.height;
    }
    PetscCall(DMDAVecRestoreArray(da_, x_, &x));
  }
  if (xs_ == 0) {
    Node* x;
    PetscCall(DMDAVecGetArray(da_, x_, &x));
    x[0].ux = U;
    x[0].uy = 0;
    PetscCall(DMDAVecRestoreArray(da_, x_, &x));
  }
  PetscCall(SNESSetConvergenceHistory(snes_, history_.data(), nullptr, (PetscInt)history_.size(), PETSC_TRUE));
  PetscCall(SNESSolve(snes_, nullptr, x_));
  SNESConvergedReason reason;
  PetscInt its, nhist;
  const PetscReal* hist;
  PetscCall(SNESGetConvergedReason(snes_, &reason));
  PetscCall(SNESGetIterationNumber(snes_, &its));
  PetscCall(SNESGetConvergenceHistory(snes_, const_cast<PetscReal**>(&hist), nullptr, &nhist));
  out->reason = static_cast<int>(reason);
  out->reason_name = SNESConvergedReasons[reason];
  out->iterations = static_cast<int>(its);
  out->residuals.assign(hist, hist + nhist);
  PetscReal norm;
  PetscCall(VecNorm(x_, NORM_2, &norm));
  int apex = apex_count_, apex_sum = 0;
  PetscCallMPI(MPI_Allreduce(&apex, &apex_sum, 1, MPI_INT, MPI_SUM, comm_));
  out->apex_points = apex_sum;
  out->converged = reason > 0 && std::isfinite(norm);
  solved_ = out->converged;
  PetscFunctionReturn(0);
}

void Layer1D::Commit() {
  if (!solved_) throw std::logic_error("cosserat: Commit() without a converged Solve()");
  CheckPetsc(CommitImpl(), "committing a load step");
  solved_ = false;
}

PetscErrorCode Layer1D::CommitImpl() {
  PetscFunctionBeginUser;
  const Material& m = setup_.material;
  Vec xl;
  PetscCall(DMGetLocalVector(da_, &xl));
  PetscCall(DMGlobalToLocalBegin(da_, x_, INSERT_VALUES, xl));
  PetscCall(DMGlobalToLocalEnd(da_, x_, INSERT_VALUES, xl));
  const Node* x;
  PetscCall(DMDAVecGetArrayRead(da_, xl, &x));
  double sums[4] = {0, 0, 0, 0};  // dissipation, rolling part, midpoint dissipation, elastic energy
  int counts[2] = {0, 0};         // plastic points, apex points
  double max_gp = 0;
  for (int e = e_lo_; e < e_hi_; ++e) {
    const bool owned = e >= xs_ && e < xs_ + xm_;
    const Node& a = x[e];
    const Node& b = x[e + 1];
    for (int g = 0; g < 2; ++g) {
      GaussPoint& gp = gauss_[2 * LocalElement(e) + g];
      const double xi = g == 0 ? -kGauss : kGauss;
      const double na = 0.5 * (1 - xi), nb = 0.5 * (1 + xi);
      const double gxy = (b.ux - a.ux) / h_ + na * a.omega + nb * b.omega;
      const double gyx = -(na * a.omega + nb * b.omega);
      const double gyy = (b.uy - a.uy) / h_;
      const double kzy = (b.omega - a.omega) / h_;
      Tensor dg = Tensor::Zero(), dk = Tensor::Zero();
      dg(0, 1) = gxy - gp.g_xy;
      dg(1, 0) = gyx - gp.g_yx;
      dg(1, 1) = gyy - gp.g_yy;
      dk(2, 1) = kzy - gp.k_zy;
      const ReturnResult r = ReturnMap(m, gp.state, dg, dk, gp.imperfection, dt_);
      const Tensor dgp = r.state.gamma_p - gp.state.gamma_p;
      const Tensor dkp = r.state.kappa_p - gp.state.kappa_p;
      const double d_sig = (r.state.sigma.array() * dgp.array()).sum();
      const double d_mu = (r.state.mu.array() * dkp.array()).sum();
      const double d_mid = 0.5 * (((r.state.sigma + gp.state.sigma).array() * dgp.array()).sum() +
                                  ((r.state.mu + gp.state.mu).array() * dkp.array()).sum());
      gp.dgp_last = r.state.gp_eq - gp.state.gp_eq;
      gp.dissipation += d_sig + d_mu;
      gp.plastic_last = r.plastic;
      gp.state = r.state;
      gp.g_xy = gxy;
      gp.g_yx = gyx;
      gp.g_yy = gyy;
      gp.k_zy = kzy;
      if (owned) {
        const double w = 0.5 * h_;
        sums[0] += w * (d_sig + d_mu);
        sums[1] += w * d_mu;
        sums[2] += w * d_mid;
        sums[3] += w * ElasticEnergy(m, r.state.sigma, r.state.mu);
        counts[0] += r.plastic ? 1 : 0;
        counts[1] += r.apex ? 1 : 0;
        max_gp = std::max(max_gp, r.state.gp_eq);
      }
    }
  }
  PetscCall(DMDAVecRestoreArrayRead(da_, xl, &x));
  PetscCall(DMRestoreLocalVector(da_, &xl));
  double gsums[4];
  int gcounts[2];
  PetscCallMPI(MPI_Allreduce(sums, gsums, 4, MPI_DOUBLE, MPI_SUM, comm_));
  PetscCallMPI(MPI_Allreduce(counts, gcounts, 2, MPI_INT, MPI_SUM, comm_));
  PetscCallMPI(MPI_Allreduce(&max_gp, &max_gp_eq_, 1, MPI_DOUBLE, MPI_MAX, comm_));
  dissipation_ += gsums[0];
  dissipation_rolling_ += gsums[1];
  dissipation_mid_ += gsums[2];
  elastic_current_ = gsums[3];
  plastic_points_ = gcounts[0];
  apex_points_ = gcounts[1];

  // External work of the plate reactions and the top traction, trapezoidal in the step.
  // the reactions of the committed state: its stresses, no further step (dt 0 for the rate law)
  const double dt = dt_;
  dt_ = 0;
  Boundary b;
  PetscCall(InternalForces(x_, &b));
  dt_ = dt;
  const Boundary& o = boundary_committed_;
  for (int c = 0; c < 3; ++c) {
    work_external_ += 0.5 * (o.f0[c] + b.f0[c]) * (b.u0[c] - o.u0[c]);
    work_external_ += 0.5 * (o.fn[c] + b.fn[c]) * (b.un[c] - o.un[c]);
  }
  boundary_committed_ = b;
  PetscCall(VecCopy(x_committed_, x_previous_));
  PetscCall(VecCopy(x_, x_committed_));
  U_previous_ = U_committed_;
  U_committed_ = U_trial_;
  have_previous_ = true;
  PetscFunctionReturn(0);
}

Response Layer1D::Measure() const {
  Response r;
  const Boundary& b = boundary_committed_;
  r.U = U_committed_;
  // Internal force of the top u_x row = int N' sigma_xy = sigma_xy of the top element (docs/theory/cosserat.md#discretisation-and-solution).
  r.tau = -b.fn[0];
  r.sigma_n = -b.fn[1];
  r.height = setup_.height + b.un[1];
  r.work_external = work_external_;
  r.energy_elastic = elastic_current_ - elastic_initial_;
  r.dissipation = dissipation_;
  r.dissipation_rolling = dissipation_rolling_;
  r.dissipation_mid = dissipation_mid_;
  r.plastic_points = plastic_points_;
  r.apex_points = apex_points_;
  r.max_gp_eq = max_gp_eq_;
  return r;
}

Profile Layer1D::GatherProfile() const {
  Profile prof;
  const int n = setup_.cells;
  // Nodal values of the owned nodes, then element (integration point) values of owned elements.
  const int e_own_lo = xs_, e_own_hi = std::min(xs_ + xm_, n);
  std::vector<double> nodal;  // 5 per node: ux, uy, omega, vx
  std::vector<double> gpd;    // per point: omega, Omega, gp_eq, dgp, dissipation, sigma 9, mu 9, gp 9, kp 9
  constexpr int kNodal = 4, kGp = 5 + 36;
  const double dU = U_committed_ - U_previous_;
  {
    const Node *xc, *xp;
    CheckPetsc(DMDAVecGetArrayRead(da_, x_committed_, &xc), "reading the solution");
    CheckPetsc(DMDAVecGetArrayRead(da_, x_previous_, &xp), "reading the solution");
    for (int i = xs_; i < xs_ + xm_; ++i) {
      nodal.push_back(xc[i].ux);
      nodal.push_back(xc[i].uy);
      nodal.push_back(xc[i].omega);
      nodal.push_back(have_previous_ && dU != 0 ? (xc[i].ux - xp[i].ux) / dU : 0.0);
    }
    CheckPetsc(DMDAVecRestoreArrayRead(da_, x_previous_, &xp), "reading the solution");
    CheckPetsc(DMDAVecRestoreArrayRead(da_, x_committed_, &xc), "reading the solution");
  }
  const double dgamma = dU / setup_.height;
  for (int e = e_own_lo; e < e_own_hi; ++e) {
    for (int g = 0; g < 2; ++g) {
      const GaussPoint& gp = gauss_[2 * LocalElement(e) + g];
      const double om = -gp.g_yx;
      const double uxp = gp.g_xy - om;
      gpd.push_back(om);
      gpd.push_back(-0.5 * uxp);
      gpd.push_back(gp.state.gp_eq);
      gpd.push_back(dgamma != 0 ? gp.dgp_last / std::abs(dgamma) : 0.0);
      gpd.push_back(gp.dissipation);
      for (const Tensor* t : {&gp.state.sigma, &gp.state.mu, &gp.state.gamma_p, &gp.state.kappa_p})
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) gpd.push_back((*t)(i, j));
    }
  }
  auto gather = [&](const std::vector<double>& local, std::vector<double>* all) {
    int count = static_cast<int>(local.size());
    std::vector<int> counts(size_), displs(size_, 0);
    MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
    int total = 0;
    if (rank_ == 0)
      for (int r = 0; r < size_; ++r) {
        displs[r] = total;
        total += counts[r];
      }
    all->assign(rank_ == 0 ? total : 0, 0.0);
    MPI_Gatherv(local.data(), count, MPI_DOUBLE, all->data(), counts.data(), displs.data(), MPI_DOUBLE, 0,
                comm_);
  };
  std::vector<double> nodal_all, gp_all;
  gather(nodal, &nodal_all);
  gather(gpd, &gp_all);
  if (rank_ != 0) return prof;
  for (int i = 0; i <= n; ++i) {
    prof.y.push_back(i * h_);
    prof.ux.push_back(nodal_all[kNodal * i + 0]);
    prof.uy.push_back(nodal_all[kNodal * i + 1]);
    prof.omega.push_back(nodal_all[kNodal * i + 2]);
    prof.vx.push_back(nodal_all[kNodal * i + 3]);
  }
  for (int e = 0; e < n; ++e)
    for (int g = 0; g < 2; ++g) {
      const double* d = &gp_all[static_cast<size_t>(kGp) * (2 * e + g)];
      prof.y_gp.push_back((e + 0.5 + 0.5 * (g == 0 ? -kGauss : kGauss)) * h_);
      prof.omega_gp.push_back(d[0]);
      prof.Omega_gp.push_back(d[1]);
      prof.gp_eq.push_back(d[2]);
      prof.dgp_eq.push_back(d[3]);
      prof.dissipation_density.push_back(d[4]);
      prof.sigma.insert(prof.sigma.end(), d + 5, d + 14);
      prof.mu.insert(prof.mu.end(), d + 14, d + 23);
      prof.gamma_p.insert(prof.gamma_p.end(), d + 23, d + 32);
      prof.kappa_p.insert(prof.kappa_p.end(), d + 32, d + 41);
    }
  return prof;
}

}  // namespace gouge::cosserat
