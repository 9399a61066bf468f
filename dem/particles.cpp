#include "dem/particles.h"

#include <cmath>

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

void Particles::Permute(const std::vector<int>& order) {
  const int n = size();
  Eigen::Matrix3Xd tmp(3, n);
  for (auto* mtx : {&x, &v, &w, &f, &t, &theta}) {
    for (int k = 0; k < n; ++k) tmp.col(k) = mtx->col(order[k]);
    mtx->swap(tmp);
  }
  auto permute = [&](auto& vec) {
    auto out = vec;
    for (int k = 0; k < n; ++k) out[k] = vec[order[k]];
    vec.swap(out);
  };
  permute(image_x);
  permute(image_z);
  permute(r);
  permute(m);
  permute(inv_m);
  permute(inertia);
  permute(inv_inertia);
  permute(id);
  permute(size_class);
}

void Particles::Wrap(int i, const PeriodicBox& box) {
  while (x(0, i) >= box.lx) { x(0, i) -= box.lx; ++image_x[i]; }
  while (x(0, i) < 0.0) { x(0, i) += box.lx; --image_x[i]; }
  while (x(2, i) >= box.lz) { x(2, i) -= box.lz; ++image_z[i]; }
  while (x(2, i) < 0.0) { x(2, i) += box.lz; --image_z[i]; }
}

}  // namespace gouge::dem
