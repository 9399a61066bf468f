#include "dem/implicit_dashpot.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace gouge::dem {

void ImplicitDashpotSolver::Gather(const EngineState& s, int history_size, int record_offset) {
  ci_.clear();
  cj_.clear();
  cc_.clear();
  cn_.clear();
  grains_.clear();
  const int n = s.particles.size();
  if (static_cast<int>(local_.size()) != n) local_.assign(static_cast<std::size_t>(n), -1);
  // grain -> its index in the solve (taken in the order the contacts reach it)
  auto local = [&](int g) {
    if (local_[g] < 0) {
      local_[g] = static_cast<int>(grains_.size());
      grains_.push_back(g);
    }
    return local_[g];
  };
  auto take = [&](int i, int j, const double* record) {
    if (!(record[0] > 0.0)) return;  // apart, at the cap, or never evaluated
    ci_.push_back(local(i));
    cj_.push_back(j >= 0 ? local(j) : -1);
    cc_.push_back(record[0]);
    cn_.insert(cn_.end(), record + 1, record + 4);
  };
  const int* offsets = s.list.offsets().data();
  const int* partners = s.list.partners().data();
  const double* hist = s.list.history().data();
  for (int i = 0; i < n; ++i) {
    for (int slot = offsets[i]; slot < offsets[i + 1]; ++slot) {
      take(i, partners[slot], hist + static_cast<std::ptrdiff_t>(slot) * history_size + record_offset);
    }
  }
  const auto& slots = s.plate_slots;
  constexpr int kSlots = PlateContactSlots::kSlots;
  for (int q = 0; q < static_cast<int>(s.near_plates.size()); ++q) {
    for (int k = 0; k < kSlots; ++k) {
      if (slots.key[q * kSlots + k] < 0) continue;  // a slot freed this step keeps a stale record
      take(s.near_plates[q], -1,
           slots.history.data() + static_cast<std::ptrdiff_t>(q * kSlots + k) * history_size + record_offset);
    }
  }
}

void ImplicitDashpotSolver::Apply(const std::vector<double>& x, std::vector<double>& y, double dt) const {
  const int m = static_cast<int>(grains_.size());
  for (int a = 0; a < m; ++a) {
    for (int c = 0; c < 3; ++c) y[3 * a + c] = inertia_[a] * x[3 * a + c];
  }
  for (std::size_t k = 0; k < cc_.size(); ++k) {
    const int i = ci_[k], j = cj_[k];
    const double* nv = &cn_[3 * k];
    double u[3];
    for (int c = 0; c < 3; ++c) u[c] = x[3 * i + c] - (j >= 0 ? x[3 * j + c] : 0.0);
    const double un = (u[0] * nv[0] + u[1] * nv[1]) + u[2] * nv[2];
    const double g = dt * cc_[k];
    for (int c = 0; c < 3; ++c) {
      const double w = g * (u[c] - un * nv[c]);
      y[3 * i + c] += w;
      if (j >= 0) y[3 * j + c] -= w;
    }
  }
}

void ImplicitDashpotSolver::Solve(EngineState& s, double dt, int history_size, int record_offset,
                                  const std::vector<double>& inv_inertia) {
  Gather(s, history_size, record_offset);
  // only the grains an active dashpot touches are coupled; every other grain's spin is its kicks' alone
  for (int g : grains_) local_[g] = -1;  // reset for the next step (grains_ keeps the order)
  if (cc_.empty()) return;                 // no dashpot acts this step: nothing to solve
  Particles& p = s.particles;
  const int m = static_cast<int>(grains_.size());
  const std::size_t dof = 3 * static_cast<std::size_t>(m);
  inertia_.resize(static_cast<std::size_t>(m));
  for (int a = 0; a < m; ++a) inertia_[a] = 1.0 / inv_inertia[grains_[a]];
  // block-Jacobi preconditioner: each grain's 3x3 block M_i 1 + dt sum C_r P_n, inverted (symmetric)
  precond_.resize(9 * static_cast<std::size_t>(m));
  auto block = [&](int a) { return Eigen::Map<Eigen::Matrix3d>(&precond_[9 * static_cast<std::size_t>(a)]); };
  for (int a = 0; a < m; ++a) block(a) = inertia_[a] * Eigen::Matrix3d::Identity();
  for (std::size_t k = 0; k < cc_.size(); ++k) {
    const Eigen::Vector3d nv(cn_[3 * k], cn_[3 * k + 1], cn_[3 * k + 2]);
    const Eigen::Matrix3d add = dt * cc_[k] * (Eigen::Matrix3d::Identity() - nv * nv.transpose());
    block(ci_[k]) += add;
    if (cj_[k] >= 0) block(cj_[k]) += add;
  }
  for (int a = 0; a < m; ++a) block(a) = block(a).inverse().eval();
  for (auto* v : {&b_, &x_, &r_, &z_, &d_, &q_}) v->resize(dof);
  for (int a = 0; a < m; ++a) {
    const int g = grains_[a];
    for (int c = 0; c < 3; ++c) {
      b_[3 * a + c] = inertia_[a] * p.w(c, g) + dt * p.t(c, g);
      x_[3 * a + c] = p.w(c, g);  // the half-step spins: the solution where the dashpot is slow
    }
  }
  Apply(x_, q_, dt);
  for (std::size_t k = 0; k < dof; ++k) r_[k] = b_[k] - q_[k];
  // z = P r, with r.z, r.r and |dt C x|^2 = |b - r - M x|^2 (the dashpot's angular impulse, the
  // tolerance's scale) in the same pass; one partial sum per component (independent chains of
  // additions, in a fixed order: the same result on every run)
  double rz = 0.0, rr = 0.0, impulse2 = 0.0;
  auto precondition = [&]() {
    double prz[3] = {0.0, 0.0, 0.0}, prr[3] = {0.0, 0.0, 0.0}, pim[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < m; ++a) {
      const double* pa = &precond_[9 * static_cast<std::size_t>(a)];
      const double* ra = &r_[3 * a];
      for (int c = 0; c < 3; ++c) {
        const double zc = (pa[c] * ra[0] + pa[3 + c] * ra[1]) + pa[6 + c] * ra[2];
        z_[3 * a + c] = zc;
        prz[c] += ra[c] * zc;
        prr[c] += ra[c] * ra[c];
        const double v = b_[3 * a + c] - ra[c] - inertia_[a] * x_[3 * a + c];
        pim[c] += v * v;
      }
    }
    rz = (prz[0] + prz[1]) + prz[2];
    rr = (prr[0] + prr[1]) + prr[2];
    impulse2 = (pim[0] + pim[1]) + pim[2];
  };
  precondition();
  d_ = z_;
  int it = 0;
  for (;; ++it) {
    if (rr <= kDashpotTolerance * kDashpotTolerance * impulse2 || rr == 0.0) break;
    if (it == kDashpotMaxIterations) {
      ++stats_.unconverged;
      break;
    }
    Apply(d_, q_, dt);
    double pdq[3] = {0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < dof; k += 3) {
      for (int c = 0; c < 3; ++c) pdq[c] += d_[k + c] * q_[k + c];
    }
    const double dq = (pdq[0] + pdq[1]) + pdq[2];
    if (!(dq > 0.0)) break;  // d = 0 (exact solution) or a non-finite state, which the run's checks report
    const double alpha = rz / dq;
    for (std::size_t k = 0; k < dof; ++k) {
      x_[k] += alpha * d_[k];
      r_[k] -= alpha * q_[k];
    }
    const double rz_old = rz;
    precondition();
    const double beta = rz / rz_old;
    for (std::size_t k = 0; k < dof; ++k) d_[k] = z_[k] + beta * d_[k];
  }
  // the moments at the solved spins, and what they dissipate: C_r |P_n (w'_i - w'_j)|^2 dt >= 0
  double dissipated = 0.0;
  for (std::size_t k = 0; k < cc_.size(); ++k) {
    const int i = ci_[k], j = cj_[k];
    const Eigen::Vector3d nv(cn_[3 * k], cn_[3 * k + 1], cn_[3 * k + 2]);
    Eigen::Vector3d u = Eigen::Map<const Eigen::Vector3d>(&x_[3 * i]);
    if (j >= 0) u -= Eigen::Map<const Eigen::Vector3d>(&x_[3 * j]);
    u -= u.dot(nv) * nv;
    const Eigen::Vector3d moment = -cc_[k] * u;
    p.t.col(grains_[i]) += moment;
    if (j >= 0) p.t.col(grains_[j]) -= moment;
    dissipated += cc_[k] * u.squaredNorm() * dt;
  }
  s.dissipation.rolling_viscous += dissipated;
  ++stats_.solves;
  stats_.iterations += it;
  stats_.max_iterations = std::max(stats_.max_iterations, it);
  stats_.contacts += static_cast<std::int64_t>(cc_.size());
}

}  // namespace gouge::dem
