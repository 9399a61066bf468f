#include "dem/particles.h"

#include <cmath>
#include <utility>

namespace gouge::dem {

void Particles::Resize(int n) {
  for (auto* mtx : {&x, &v, &w, &f, &t, &theta}) mtx->setZero(3, n);
  image_x.assign(n, 0);
  image_z.assign(n, 0);
  r.assign(n, 0.0);
  m.assign(n, 0.0);
  inv_m.assign(n, 0.0);
  inertia.assign(n, 0.0);
  inv_inertia.assign(n, 0.0);
  id.assign(n, 0);
  size_class.assign(n, 0);
  for (int i = 0; i < n; ++i) id[i] = i;
}

void Particles::SetGrain(int i, double radius, double density, int size_class_index) {
  r[i] = radius;
  m[i] = density * 4.0 / 3.0 * M_PI * radius * radius * radius;
  inv_m[i] = 1.0 / m[i];
  inertia[i] = 0.4 * m[i] * radius * radius;
  inv_inertia[i] = 1.0 / inertia[i];
  size_class[i] = size_class_index;
}

void Particles::Permute(const std::vector<int>& order, Particles& scratch) {
  const int n = size();
  auto mat = [&](const Eigen::Matrix3Xd& from, Eigen::Matrix3Xd& to) {
    to.resize(3, n);  // no reallocation once the scratch has this size
    for (int k = 0; k < n; ++k) to.col(k) = from.col(order[k]);
  };
  auto vec = [&](const auto& from, auto& to) {
    to.resize(from.size());
    for (int k = 0; k < n; ++k) to[k] = from[order[k]];
  };
  mat(x, scratch.x);
  mat(v, scratch.v);
  mat(w, scratch.w);
  mat(f, scratch.f);
  mat(t, scratch.t);
  mat(theta, scratch.theta);
  vec(image_x, scratch.image_x);
  vec(image_z, scratch.image_z);
  vec(r, scratch.r);
  vec(m, scratch.m);
  vec(inv_m, scratch.inv_m);
  vec(inertia, scratch.inertia);
  vec(inv_inertia, scratch.inv_inertia);
  vec(id, scratch.id);
  vec(size_class, scratch.size_class);
  std::swap(*this, scratch);
}

void Particles::Wrap(int i, const PeriodicBox& box) {
  // a coordinate that is not finite, or so far off that the loops would take forever, is left for the
  // run's checks to stop on (NeighborList::BinGrains at the next build, the finite-state check)
  if (!(std::abs(x(0, i)) < 1e6 * box.lx && std::abs(x(2, i)) < 1e6 * box.lz)) return;
  while (x(0, i) >= box.lx) { x(0, i) -= box.lx; ++image_x[i]; }
  while (x(0, i) < 0.0) { x(0, i) += box.lx; --image_x[i]; }
  while (x(2, i) >= box.lz) { x(2, i) -= box.lz; ++image_z[i]; }
  while (x(2, i) < 0.0) { x(2, i) += box.lz; --image_z[i]; }
}

}  // namespace gouge::dem
