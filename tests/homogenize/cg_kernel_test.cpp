// Kernels of docs/theory/homogenization.md#coarse-graining: normalisation, standard deviation, and Phi, Psi, phi' against
// numerical quadrature / differentiation of phi (an independent route to the same numbers).
#include "homogenize/cg_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace gouge::homogenize {
namespace {

// Composite Gauss-Legendre (5 points per panel) of f on [a, b]: independent of the closed forms.
double Quad(const std::function<double(double)>& f, double a, double b, int panels = 400) {
  static const double x5[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                               0.9061798459386640};
  static const double w5[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                               0.4786286704993665, 0.2369268850561891};
  double sum = 0.0;
  const double h = (b - a) / panels;
  for (int k = 0; k < panels; ++k) {
    const double m = a + (k + 0.5) * h;
    for (int i = 0; i < 5; ++i) sum += 0.5 * h * w5[i] * f(m + 0.5 * h * x5[i]);
  }
  return sum;
}

template <class K>
void CheckKernel(const K& k, double expected_std) {
  const double c = k.cutoff();
  // Integrate panel-aligned with the cutoff and with 0 (phi has kinks there).
  auto integral = [&](const std::function<double(double)>& f) { return Quad(f, -c, 0) + Quad(f, 0, c); };
  EXPECT_NEAR(integral([&](double u) { return k.phi(u); }), 1.0, 1e-13) << K::kName;
  EXPECT_NEAR(integral([&](double u) { return u * k.phi(u); }), 0.0, 1e-15) << K::kName;
  const double var = integral([&](double u) { return u * u * k.phi(u); });
  EXPECT_NEAR(std::sqrt(var), expected_std, 1e-12 * expected_std) << K::kName;
  EXPECT_EQ(k.phi(1.0001 * c), 0.0);
  EXPECT_EQ(k.phi(-1.0001 * c), 0.0);
  // Phi and Psi: differences against quadrature for a set of intervals, including ones that cross
  // or lie beyond the cutoff (the closed forms are evaluated at clamped arguments).
  const double pts[] = {-1.7 * c, -c, -0.73 * c, -0.2 * c, 0.0, 0.11 * c, 0.5 * c, 0.999 * c, c, 2.5 * c};
  for (double a : pts) {
    for (double b : pts) {
      if (b <= a) continue;
      const double lo = std::max(a, -c), hi = std::min(b, c);
      double q_phi = 0.0, q_psi = 0.0;
      if (hi > lo) {
        auto piece = [&](const std::function<double(double)>& f) {
          return (lo < 0.0 && hi > 0.0) ? Quad(f, lo, 0.0) + Quad(f, 0.0, hi) : Quad(f, lo, hi);
        };
        q_phi = piece([&](double u) { return k.phi(u); });
        q_psi = piece([&](double u) { return u * k.phi(u); });
      }
      EXPECT_NEAR(k.Phi(b) - k.Phi(a), q_phi, 1e-13) << K::kName << " [" << a << "," << b << "]";
      EXPECT_NEAR(k.Psi(b) - k.Psi(a), q_psi, 1e-13 * c) << K::kName << " [" << a << "," << b << "]";
    }
  }
  // Regular derivative against a central difference of phi away from kinks.
  if (K::kHasGradient) {
    for (double u : {-0.9 * c, -0.4 * c, -0.05 * c, 0.07 * c, 0.3 * c, 0.8 * c}) {
      const double h = 1e-6 * c;
      const double fd = (k.phi(u + h) - k.phi(u - h)) / (2 * h);
      EXPECT_NEAR(k.dphi(u), fd, 1e-7 * std::abs(fd) + 1e-9 / (c * c)) << K::kName << " u=" << u;
    }
    // The gradient moment m1 = -int u phi' du (gradients are divided by it, docs/theory/homogenization.md#fields).
    const double m1 = -integral([&](double u) { return u * k.dphi(u); });
    EXPECT_NEAR(k.GradientMoment(), m1, 1e-12) << K::kName;
  }
}

TEST(CgKernel, GaussianNormalisedTruncatedAtThreeWidths) {
  const double w = 0.37e-3;
  GaussianKernel k(w);
  EXPECT_DOUBLE_EQ(k.cutoff(), 3 * w);
  // Truncated normal on [-3w, 3w]: variance w^2 (1 - 6 phi_N(3) / erf(3/sqrt2)), phi_N standard normal.
  const double phi_n3 = std::exp(-4.5) / std::sqrt(2 * M_PI);
  const double var = w * w * (1.0 - 6.0 * phi_n3 / std::erf(3.0 / std::sqrt(2.0)));
  CheckKernel(k, std::sqrt(var));
  EXPECT_NEAR(std::sqrt(var) / w, 0.98658, 1e-5);
  // Peak value: 1 / (sqrt(2 pi) w erf(3/sqrt2)).
  EXPECT_NEAR(k.phi(0.0), 1.0 / (std::sqrt(2 * M_PI) * w * std::erf(3 / std::sqrt(2.0))), 1e-9 / w);
}

TEST(CgKernel, LucyHasStandardDeviationW) {
  const double w = 0.5e-3;
  LucyKernel k(w);
  EXPECT_NEAR(k.cutoff() * std::sqrt(2.0 / 21.0), w, 1e-15);
  CheckKernel(k, w);
  EXPECT_NEAR(k.phi(0.0), 1.25 / k.cutoff(), 1e-9 / w);
}

TEST(CgKernel, HeavisideHasStandardDeviationW) {
  const double w = 0.5e-3;
  HeavisideKernel k(w);
  EXPECT_NEAR(k.cutoff() / std::sqrt(3.0), w, 1e-15);
  CheckKernel(k, w);
}

}  // namespace
}  // namespace gouge::homogenize
