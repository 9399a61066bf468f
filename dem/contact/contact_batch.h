// The contact law over a batch of touching pairs at once: the force loop gathers up to
// kBatchCap touching pairs of the half list into structure-of-arrays lanes (ContactBatch), this file
// evaluates geometry and law over all lanes in one loop that GCC vectorises, and the loop scatters the
// results to the grains in list order, so every grain sums its contributions in the order of the
// one-contact loop. Plate contacts use the same lanes with their own geometry (EvaluatePlateBatchBody);
// both share the law (LawLane). Per-contact quantities a per-grain sum may need (k_t, k_r; lever arms
// are at hand in LawLane) are lane outputs, so that such a sum is a line in the scatter (the sinks in
// force_kernel_impl.h). The stable-dashpot laws run the same loop, unvectorised (expm1).
//
// Same numbers as ContactLaw::Evaluate, bit for bit: every lane performs exactly the scalar code's
// IEEE operations in the same order (Eigen's 3-vector dot and squared norm sum left to right,
// (a0 b0 + a1 b1) + a2 b2; the cross product is Eigen's formula). The branches of the scalar code
// (Coulomb cap, rolling cap, RotateIntoPlane's zero tests) become selects between values computed
// in every lane; a division whose result a lane does not select may give inf or NaN there, which is
// discarded (floating-point exceptions are not trapped). No fused multiply-add: the builds have none
// (x86-64 baseline, and the AVX2 clone below is compiled without FMA), so the vector, scalar,
// baseline and AVX2 paths all round alike. The recording steps keep the scalar law (ContactLaw::Evaluate);
// the batch and scalar paths give the same trajectory (test ContactBatch.*).
//
// Instruction sets: the default build targets x86-64 (SSE2, two lanes). The kernel also carries an
// AVX2 copy of the batch loop (four lanes, target attribute, no FMA) chosen at run time when the CPU
// has AVX2 (__builtin_cpu_supports), so one binary runs on any x86-64 CPU and uses the wider lanes
// where they exist, with the same results. GOUGE_KERNEL_ISA=baseline (or =scalar) in the environment
// forces the SSE2 copy (or the one-contact loop): tests and benchmarks compare them (ChoosePairLoop).
#pragma once

#include <unistd.h>

#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "dem/contact/geometry.h"
#include "dem/contact/rolling.h"

namespace gouge::dem {

/// Lanes per batch: 64 contacts, 43 arrays of doubles, 22 kB (the batch stays in the L1 cache); 64 measured
/// 1.05x faster than 32 on the (0.5, 0.5) packing, 1.01x on (0.5, 0).
inline constexpr int kBatchCap = 64;

/// Touching pairs in structure-of-arrays form: inputs gathered by the force loop, outputs for the scatter.
struct ContactBatch {
  int count = 0;
  int slot[kBatchCap];  ///< list slot (history and per-slot outputs)
  int i[kBatchCap];     ///< row grain
  int j[kBatchCap];     ///< partner grain
  // inputs: minimum-image separation j - i and its squared length, radii, velocities, masses, inertias
  alignas(64) double dx[kBatchCap];
  alignas(64) double dy[kBatchCap];
  alignas(64) double dz[kBatchCap];
  alignas(64) double dist2[kBatchCap];
  alignas(64) double ri[kBatchCap];
  alignas(64) double rj[kBatchCap];
  alignas(64) double dvx[kBatchCap];  ///< v_i - v_j
  alignas(64) double dvy[kBatchCap];
  alignas(64) double dvz[kBatchCap];
  alignas(64) double wix[kBatchCap];
  alignas(64) double wiy[kBatchCap];
  alignas(64) double wiz[kBatchCap];
  alignas(64) double wjx[kBatchCap];
  alignas(64) double wjy[kBatchCap];
  alignas(64) double wjz[kBatchCap];
  alignas(64) double mi[kBatchCap];     ///< masses (damping only)
  alignas(64) double mj[kBatchCap];
  alignas(64) double ii[kBatchCap];     ///< I_i + m_i r_i^2 (rolling dashpot only)
  alignas(64) double ij[kBatchCap];
  alignas(64) double share[kBatchCap];  ///< i_share (stable rolling dashpot only)
  alignas(64) double h[6][kBatchCap];   ///< history in, updated history out
  alignas(64) double dash[4][kBatchCap];  ///< implicit rolling dashpot only: its record out (C_r or 0, n)
  // outputs
  alignas(64) double fx[kBatchCap];  ///< force on i (the partner gets minus it)
  alignas(64) double fy[kBatchCap];
  alignas(64) double fz[kBatchCap];
  alignas(64) double tix[kBatchCap];  ///< torque on i
  alignas(64) double tiy[kBatchCap];
  alignas(64) double tiz[kBatchCap];
  alignas(64) double tjx[kBatchCap];  ///< torque on j
  alignas(64) double tjy[kBatchCap];
  alignas(64) double tjz[kBatchCap];
  alignas(64) double k_t[kBatchCap];  ///< tangential stiffness, N/m (per-contact output for per-grain sums)
  alignas(64) double k_r[kBatchCap];  ///< rolling stiffness, N m/rad
  // this step's dissipation per contact, J (zero where the scalar law adds nothing)
  alignas(64) double e_sliding[kBatchCap];
  alignas(64) double e_rolling_plastic[kBatchCap];
  alignas(64) double e_rolling_viscous[kBatchCap];
  alignas(64) double e_normal_viscous[kBatchCap];
  alignas(64) double e_tangential_viscous[kBatchCap];
};

namespace batch_detail {

/// RotateIntoPlane on one lane, as selects (same operations as the scalar function).
[[gnu::always_inline]] inline void Rotate(double& hx, double& hy, double& hz, double nx, double ny, double nz) {
  const double before = (hx * hx + hy * hy) + hz * hz;
  const double d = (hx * nx + hy * ny) + hz * nz;
  const double px = hx - d * nx, py = hy - d * ny, pz = hz - d * nz;
  const double after = (px * px + py * py) + pz * pz;
  const bool rescale = after > 0.0;
  const double s = std::sqrt(before / (rescale ? after : 1.0));
  const double sx = px * s, sy = py * s, sz = pz * s;
  const bool keep = before == 0.0;
  const double rx = rescale ? sx : px, ry = rescale ? sy : py, rz = rescale ? sz : pz;
  hx = keep ? hx : rx;
  hy = keep ? hy : ry;
  hz = keep ? hz : rz;
}

}  // namespace batch_detail

/// The law on lane k (ContactLaw::Evaluate, operation for operation) from the contact's geometry
/// (ContactGeometry's fields, w_rel as wx, wy, wz); writes the lane's outputs and updated history.
/// kPair: also the partner's torque (plates have none).
template <bool kPair, class Law>
[[gnu::always_inline]] inline void LawLane(const Law& law, double dt, ContactBatch& b, int k, double nx, double ny,
                                           double nz, double delta, double r_eff, [[maybe_unused]] double m_eff,
                                           double lever_i, [[maybe_unused]] double lever_j, double vrx, double vry,
                                           double vrz, [[maybe_unused]] double wx, [[maybe_unused]] double wy,
                                           [[maybe_unused]] double wz, [[maybe_unused]] double i_eff,
                                           [[maybe_unused]] double i_share) {
  using Rolling = typename Law::RollingPartType;
  constexpr bool kTangential = Law::kHasTangential;
  constexpr bool kRolling = Law::kHasRolling;
  constexpr bool kDamping = Law::kHasDamping;
  // the law (ContactLaw::Evaluate)
  const auto normal = law.normal().Evaluate(delta, r_eff);
  const double v_n = (vrx * nx + vry * ny) + vrz * nz;
  double f_n = normal.force;
  if constexpr (kDamping) {
    const double gamma_n = law.damping().GammaN(normal.sqrt_rd, m_eff);
    f_n += gamma_n * v_n;
    b.e_normal_viscous[k] = gamma_n * v_n * v_n * dt;
  }
  double fx = -f_n * nx, fy = -f_n * ny, fz = -f_n * nz;
  double tx = 0.0, ty = 0.0, tz = 0.0;  // tangential force
  double mx = 0.0, my = 0.0, mz = 0.0;  // rolling moment on i
  if constexpr (kTangential) {
    const double vtx = vrx - v_n * nx, vty = vry - v_n * ny, vtz = vrz - v_n * nz;
    double xx = b.h[0][k], xy = b.h[1][k], xz = b.h[2][k];
    batch_detail::Rotate(xx, xy, xz, nx, ny, nz);
    xx += vtx * dt;
    xy += vty * dt;
    xz += vtz * dt;
    const double k_t = law.tangential().Stiffness(normal.sqrt_rd);
    const double spring = k_t * std::sqrt((xx * xx + xy * xy) + xz * xz);
    const double cap = law.tangential().mu * std::abs(f_n);
    const bool sliding = spring > cap;
    const double scale = cap / (sliding ? spring : 1.0);  // spring > cap >= 0 when sliding
    const double slip = cap * (spring - cap) / k_t;
    b.e_sliding[k] = sliding ? slip : 0.0;
    const double cx = xx * scale, cy = xy * scale, cz = xz * scale;
    xx = sliding ? cx : xx;
    xy = sliding ? cy : xy;
    xz = sliding ? cz : xz;
    tx = -k_t * xx;
    ty = -k_t * xy;
    tz = -k_t * xz;
    if constexpr (kDamping) {
      const double gamma_t = law.damping().GammaT(normal.sqrt_rd, m_eff);
      const double dx = tx - gamma_t * vtx, dy = ty - gamma_t * vty, dz = tz - gamma_t * vtz;
      tx = sliding ? tx : dx;
      ty = sliding ? ty : dy;
      tz = sliding ? tz : dz;
      const double viscous = gamma_t * ((vtx * vtx + vty * vty) + vtz * vtz) * dt;
      b.e_tangential_viscous[k] = sliding ? 0.0 : viscous;
    }
    b.h[0][k] = xx;
    b.h[1][k] = xy;
    b.h[2][k] = xz;
    b.k_t[k] = k_t;
    fx += tx;
    fy += ty;
    fz += tz;
  }
  if constexpr (kRolling) {
    const double wn = (wx * nx + wy * ny) + wz * nz;
    const double wrx = wx - wn * nx, wry = wy - wn * ny, wrz = wz - wn * nz;
    double hx = b.h[3][k], hy = b.h[4][k], hz = b.h[5][k];
    batch_detail::Rotate(hx, hy, hz, nx, ny, nz);
    const double k_r = law.rolling().Stiffness(normal.k_n, r_eff);
    const double kdt = k_r * dt;
    hx -= kdt * wrx;
    hy -= kdt * wry;
    hz -= kdt * wrz;
    const double m_max = law.rolling().mu_r * r_eff * std::abs(f_n);
    const double m_mag = std::sqrt((hx * hx + hy * hy) + hz * hz);
    const bool at_cap = m_mag > m_max;
    const double plastic = m_max * (m_mag - m_max) / k_r;
    b.e_rolling_plastic[k] = at_cap ? plastic : 0.0;
    const double scale = m_max / (at_cap ? m_mag : 1.0);
    const double cx = hx * scale, cy = hy * scale, cz = hz * scale;
    hx = at_cap ? cx : hx;
    hy = at_cap ? cy : hy;
    hz = at_cap ? cz : hz;
    mx = hx;
    my = hy;
    mz = hz;
    if constexpr (Rolling::kImplicitDashpot) {
      // the record for the spin solve (ContactLaw::Evaluate); no moment here
      const double c_r = law.rolling().DashpotCoefficient(i_eff, k_r);
      b.dash[0][k] = at_cap ? 0.0 : c_r;
      b.dash[1][k] = nx;
      b.dash[2][k] = ny;
      b.dash[3][k] = nz;
    } else if constexpr (Rolling::kDashpot) {
      double c_r = law.rolling().DashpotCoefficient(i_eff, k_r);
      if constexpr (Rolling::kStableDashpot) c_r = StableDashpotCoefficient(c_r, i_share, dt);
      const double dx = hx - c_r * wrx, dy = hy - c_r * wry, dz = hz - c_r * wrz;
      mx = at_cap ? hx : dx;
      my = at_cap ? hy : dy;
      mz = at_cap ? hz : dz;
      const double viscous = c_r * ((wrx * wrx + wry * wry) + wrz * wrz) * dt;
      b.e_rolling_viscous[k] = at_cap ? 0.0 : viscous;
    }
    b.h[3][k] = hx;
    b.h[4][k] = hy;
    b.h[5][k] = hz;
    b.k_r[k] = k_r;
  }
  b.fx[k] = fx;
  b.fy[k] = fy;
  b.fz[k] = fz;
  if constexpr (kTangential || kRolling) {
    // lever-arm torques from n x f_t (Pair)
    const double lx = ny * tz - nz * ty, ly = nz * tx - nx * tz, lz = nx * ty - ny * tx;
    b.tix[k] = lever_i * lx + mx;
    b.tiy[k] = lever_i * ly + my;
    b.tiz[k] = lever_i * lz + mz;
    if constexpr (kPair) {
      b.tjx[k] = lever_j * lx - mx;
      b.tjy[k] = lever_j * ly - my;
      b.tjz[k] = lever_j * lz - mz;
    }
  }
}

/// Pair geometry and law over lanes [0, b.count): fills the outputs and the updated history (the
/// caller decides whether to store it). The body of both instruction-set copies.
template <class Law>
[[gnu::always_inline]] inline void EvaluateBatchBody(const Law& law_ref, double dt, ContactBatch& b) {
  const Law law = law_ref;  // a local copy: its parameters cannot alias the batch's arrays
  const int count = b.count;
  for (int k = 0; k < count; ++k) {
    // pair geometry (ForceKernelImpl::Pair)
    const double ri = b.ri[k], rj = b.rj[k];
    const double rsum = ri + rj;
    const double dist = std::sqrt(b.dist2[k]);
    const double nx = b.dx[k] / dist, ny = b.dy[k] / dist, nz = b.dz[k] / dist;
    const double delta = rsum - dist;
    const double r_eff = ri * rj / rsum;
    const double lever_i = ri - 0.5 * delta;
    const double lever_j = rj - 0.5 * delta;
    double vrx = 0.0, vry = 0.0, vrz = 0.0;
    if constexpr (Law::kHasTangential || Law::kHasDamping) {
      const double ax = lever_i * b.wix[k] + lever_j * b.wjx[k];
      const double ay = lever_i * b.wiy[k] + lever_j * b.wjy[k];
      const double az = lever_i * b.wiz[k] + lever_j * b.wjz[k];
      vrx = b.dvx[k] + (ay * nz - az * ny);
      vry = b.dvy[k] + (az * nx - ax * nz);
      vrz = b.dvz[k] + (ax * ny - ay * nx);
    }
    double m_eff = 0.0, i_eff = 0.0, i_share = 0.0;
    if constexpr (Law::kHasDamping) m_eff = b.mi[k] * b.mj[k] / (b.mi[k] + b.mj[k]);
    if constexpr (Law::RollingPartType::kDashpot) i_eff = b.ii[k] * b.ij[k] / (b.ii[k] + b.ij[k]);  // dashpot only
    if constexpr (Law::kNeedsInertiaShare) i_share = b.share[k];
    LawLane<true>(law, dt, b, k, nx, ny, nz, delta, r_eff, m_eff, lever_i, lever_j, vrx, vry, vrz,
                  b.wix[k] - b.wjx[k], b.wiy[k] - b.wjy[k], b.wiz[k] - b.wjz[k], i_eff, i_share);
  }
}

/// Plate contacts over lanes [0, b.count) (ForceKernelImpl::PlateGrain's geometry): the lanes hold
/// the unit normal from the centre to the surface in dx, dy, dz, the centre's distance to the surface
/// in dist2, the grain's radius ri, velocity in dvx.., spin in wix.., the plate's velocity in wjx..,
/// mass mi, I + m r^2 in ii and share.
template <class Law>
[[gnu::always_inline]] inline void EvaluatePlateBatchBody(const Law& law_ref, double dt, ContactBatch& b) {
  const Law law = law_ref;
  const int count = b.count;
  for (int k = 0; k < count; ++k) {
    const double nx = b.dx[k], ny = b.dy[k], nz = b.dz[k];
    const double dist = b.dist2[k];
    const double wx = b.wix[k], wy = b.wiy[k], wz = b.wiz[k];
    // v_rel = v_i + dist (w_i x n) - v_plate
    const double cx = wy * nz - wz * ny, cy = wz * nx - wx * nz, cz = wx * ny - wy * nx;
    const double vrx = (b.dvx[k] + dist * cx) - b.wjx[k];
    const double vry = (b.dvy[k] + dist * cy) - b.wjy[k];
    const double vrz = (b.dvz[k] + dist * cz) - b.wjz[k];
    double i_eff = 0.0, i_share = 0.0;
    if constexpr (Law::RollingPartType::kDashpot) i_eff = b.ii[k];  // gathered for the dashpot only
    if constexpr (Law::kNeedsInertiaShare) i_share = b.share[k];
    LawLane<false>(law, dt, b, k, nx, ny, nz, b.ri[k] - dist, b.ri[k], b.mi[k], dist, 0.0, vrx, vry, vrz, wx, wy,
                   wz, i_eff, i_share);
  }
}

/// The x86-64 baseline copies (SSE2 lanes).
template <class Law>
void EvaluateBatchBaseline(const Law& law, double dt, ContactBatch& b) {
  EvaluateBatchBody(law, dt, b);
}
template <class Law>
void EvaluatePlateBatchBaseline(const Law& law, double dt, ContactBatch& b) {
  EvaluatePlateBatchBody(law, dt, b);
}

#if defined(__x86_64__) && defined(__GNUC__)
/// The AVX2 copy (four lanes; no FMA, so it rounds as the baseline copy). Call only if the CPU has AVX2.
template <class Law>
[[gnu::target("avx2")]] void EvaluateBatchAvx2(const Law& law, double dt, ContactBatch& b) {
  EvaluateBatchBody(law, dt, b);
}
template <class Law>
[[gnu::target("avx2")]] void EvaluatePlateBatchAvx2(const Law& law, double dt, ContactBatch& b) {
  EvaluatePlateBatchBody(law, dt, b);
}
/// The AVX-512 copy (eight lanes). AVX-512F brings FMA with it and GCC contracts a * b + c into one
/// fused, singly rounded operation by default (C++ mode), so this copy is compiled with contraction
/// off: every lane then performs the baseline copy's separately rounded operations (checked: no
/// vfmadd in its code; test ContactBatch.*). Call only if the CPU has AVX-512F.
template <class Law>
[[gnu::target("avx512f"), gnu::optimize("fp-contract=off")]] void EvaluateBatchAvx512(const Law& law, double dt,
                                                                                      ContactBatch& b) {
  EvaluateBatchBody(law, dt, b);
}
template <class Law>
[[gnu::target("avx512f"), gnu::optimize("fp-contract=off")]] void EvaluatePlateBatchAvx512(const Law& law, double dt,
                                                                                           ContactBatch& b) {
  EvaluatePlateBatchBody(law, dt, b);
}
#endif

/// Which pair loop a kernel runs outside recording steps (chosen once, when the kernel is built).
enum class PairLoop {
  kScalar,    ///< the one-contact loop (ForceKernelImpl::Pair), as on recording steps (one thread only)
  kBaseline,  ///< batches, x86-64 baseline copy
  kAvx2,      ///< batches, AVX2 copy
  kAvx512,    ///< batches, AVX-512 copy
};

/// The batch loop's AVX-512 copy if the CPU has AVX-512F, else its AVX2 copy if it has AVX2, else its
/// baseline copy. GOUGE_KERNEL_ISA=avx2, =baseline or =scalar in the environment forces the AVX2 copy
/// (where the CPU has AVX2), the baseline copy or the one-contact loop (tests and benchmarks compare
/// them; all give the same numbers).
inline PairLoop ChoosePairLoop() {
  const char* isa = std::getenv("GOUGE_KERNEL_ISA");
  if (isa != nullptr && std::strcmp(isa, "scalar") == 0) return PairLoop::kScalar;
  if (isa != nullptr && std::strcmp(isa, "baseline") == 0) return PairLoop::kBaseline;
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();
  const bool avx2_only = isa != nullptr && std::strcmp(isa, "avx2") == 0;
  if (!avx2_only && __builtin_cpu_supports("avx512f")) return PairLoop::kAvx512;
  if (__builtin_cpu_supports("avx2")) return PairLoop::kAvx2;
#endif
  return PairLoop::kBaseline;
}

/// The pair loop's name in a report: "AVX-512 batches", ..., "one-contact loop".
inline const char* PairLoopName(PairLoop loop) {
  switch (loop) {
    case PairLoop::kScalar: return "one-contact loop";
    case PairLoop::kBaseline: return "x86-64 baseline batches";
    case PairLoop::kAvx2: return "AVX2 batches";
    case PairLoop::kAvx512: return "AVX-512 batches";
  }
  return "?";
}

/// The row count from which a thread's pair scan is the two-pass one (ForceKernelImpl::Scan, kTwoPass)
/// instead of the branch scan: where the rows' grains no longer fit the core's L2 cache. A grain
/// brings about 160 bytes of its own (position, velocity, spin, force, torque, radius, mass, inertia,
/// share) and four list slots of 4 + 8 history_size bytes; the L2's size is the system's
/// (sysconf), 1 MiB where it is not known. Measured by bench/pair_scan.sh: the two-pass
/// scan 1.07-1.14x at 10,000 and 40,000 grains, 0.90-0.98x at 2,500, where the branch scan stays.
/// GOUGE_PAIR_SCAN=branch or =two-pass in the environment forces one (tests and benchmarks compare them).
inline int ChoosePairScan(int history_size) {
  const char* scan = std::getenv("GOUGE_PAIR_SCAN");
  if (scan != nullptr && std::strcmp(scan, "branch") == 0) return INT_MAX;
  if (scan != nullptr && std::strcmp(scan, "two-pass") == 0) return 0;
  long l2 = -1;
#ifdef _SC_LEVEL2_CACHE_SIZE
  l2 = ::sysconf(_SC_LEVEL2_CACHE_SIZE);
#endif
  if (l2 <= 0) l2 = 1L << 20;
  const long per_grain = 160 + 4 * (4 + 8L * history_size);
  return static_cast<int>(l2 / per_grain);
}

}  // namespace gouge::dem
