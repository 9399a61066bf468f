// Coarse-graining functions in 1D (docs/theory/homogenization.md#coarse-graining): the kernel policy of CoarseGrain.
// Each kernel gives phi, its regular derivative, the CDF Phi and the first-moment primitive Psi in
// closed form, so that the segment line integrals of docs/theory/homogenization.md#fields are exact. Kernels are built
// from their standard deviation w, never from their cutoff, so that they compare at equal w.
#pragma once

#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>
#include <string_view>

namespace gouge::homogenize {

/// What CoarseGrain needs from a kernel (phi in 1/m, u in m).
template <class K>
concept CgKernel = requires(const K k, double u) {
  { K::kName } -> std::convertible_to<std::string_view>;
  { K::kHasGradient } -> std::convertible_to<bool>;
  { k.width() } -> std::convertible_to<double>;
  { k.cutoff() } -> std::convertible_to<double>;
  { k.Phi(u) } -> std::convertible_to<double>;
  { k.Psi(u) } -> std::convertible_to<double>;
  { k.phi(u) } -> std::convertible_to<double>;
  { k.dphi(u) } -> std::convertible_to<double>;
  { k.GradientMoment() } -> std::convertible_to<double>;
};

/// Gaussian of standard deviation w, truncated at c = 3 w and renormalised (the default, docs/theory/homogenization.md#coarse-graining).
class GaussianKernel {
 public:
  static constexpr std::string_view kName = "gaussian";
  static constexpr bool kHasGradient = true;
  /// Cutoff in units of w.
  static constexpr double kCutoffOverWidth = 3.0;

  /// w: standard deviation of the untruncated Gaussian, m.
  explicit GaussianKernel(double w)
      : w_(w),
        c_(kCutoffOverWidth * w),
        erf_c_(std::erf(kCutoffOverWidth / std::numbers::sqrt2)),
        norm_(1.0 / (std::sqrt(2.0 * std::numbers::pi) * w * erf_c_)) {}

  /// Width parameter w, m (the untruncated standard deviation; the truncated one is 0.9866 w).
  double width() const { return w_; }
  /// Cutoff c, m.
  double cutoff() const { return c_; }
  /// phi(u), 1/m; zero for |u| >= c.
  double phi(double u) const { return std::abs(u) < c_ ? Shape(u) : 0.0; }
  /// Regular part of d phi / du, 1/m^2 (the jump at |u| = c is not included).
  double dphi(double u) const { return std::abs(u) < c_ ? -u / (w_ * w_) * Shape(u) : 0.0; }
  /// CDF Phi(u) - 1/2, dimensionless (constant offsets drop out of every difference).
  double Phi(double u) const {
    const double t = std::clamp(u, -c_, c_);
    return 0.5 * std::erf(t / (std::numbers::sqrt2 * w_)) / erf_c_;
  }
  /// First-moment primitive Psi(u) = int t phi dt up to a constant, m: -w^2 phi(clamp(u)).
  double Psi(double u) const { return -w_ * w_ * Shape(std::clamp(u, -c_, c_)); }
  /// m1 = -int u phi'(u) du over the regular part = 1 - 2 c phi(c); gradients are divided by it.
  double GradientMoment() const { return 1.0 - 2.0 * c_ * Shape(c_); }

 private:
  double Shape(double u) const { return norm_ * std::exp(-u * u / (2.0 * w_ * w_)); }
  double w_, c_, erf_c_, norm_;
};

/// Lucy polynomial (5/4c)(1+3 rho)(1-rho)^3, rho = |u|/c; built from its standard deviation w = c sqrt(2/21).
class LucyKernel {
 public:
  static constexpr std::string_view kName = "lucy";
  static constexpr bool kHasGradient = true;
  /// Cutoff over standard deviation, sqrt(21/2).
  static inline const double kCutoffOverWidth = std::sqrt(21.0 / 2.0);

  /// w: standard deviation, m.
  explicit LucyKernel(double w) : w_(w), c_(kCutoffOverWidth * w) {}

  /// Standard deviation w, m.
  double width() const { return w_; }
  /// Cutoff c = sqrt(21/2) w, m.
  double cutoff() const { return c_; }
  /// phi(u) = 5/(4c) (1 - 6 rho^2 + 8 rho^3 - 3 rho^4), 1/m.
  double phi(double u) const {
    const double r = std::abs(u) / c_;
    if (r >= 1.0) return 0.0;
    return 1.25 / c_ * (1.0 + r * r * (-6.0 + r * (8.0 - 3.0 * r)));
  }
  /// d phi/du = -15 sign(u) rho (1-rho)^2 / c^2, 1/m^2 (continuous, no jump at the cutoff).
  double dphi(double u) const {
    const double r = std::abs(u) / c_;
    if (r >= 1.0) return 0.0;
    const double s = u < 0.0 ? -1.0 : 1.0;
    return -15.0 * s * r * (1.0 - r) * (1.0 - r) / (c_ * c_);
  }
  /// Phi(u) - 1/2 = sign(u) (5/4)(rho - 2 rho^3 + 2 rho^4 - 3/5 rho^5).
  double Phi(double u) const {
    const double r = std::min(std::abs(u) / c_, 1.0);
    const double s = u < 0.0 ? -1.0 : 1.0;
    return s * 1.25 * r * (1.0 + r * r * (-2.0 + r * (2.0 - 0.6 * r)));
  }
  /// Psi(u) up to a constant = (5c/4)(rho^2/2 - 3/2 rho^4 + 8/5 rho^5 - 1/2 rho^6) (even in u).
  double Psi(double u) const {
    const double r = std::min(std::abs(u) / c_, 1.0);
    const double r2 = r * r;
    return 1.25 * c_ * r2 * (0.5 + r2 * (-1.5 + r * (1.6 - 0.5 * r)));
  }
  /// Lucy is C^1 at its cutoff, so the regular derivative has unit first moment.
  double GradientMoment() const { return 1.0; }

 private:
  double w_, c_;
};

/// Heaviside bin 1/(2c) on |u| < c; built from its standard deviation w = c / sqrt(3).
/// Its derivative is two delta functions: no analytic gradient exists, kinematic gradients are NaN.
class HeavisideKernel {
 public:
  static constexpr std::string_view kName = "heaviside";
  static constexpr bool kHasGradient = false;
  /// Half-width over standard deviation, sqrt(3).
  static inline const double kCutoffOverWidth = std::sqrt(3.0);

  /// w: standard deviation, m.
  explicit HeavisideKernel(double w) : w_(w), c_(kCutoffOverWidth * w) {}

  /// Standard deviation w, m.
  double width() const { return w_; }
  /// Half-width c = sqrt(3) w, m.
  double cutoff() const { return c_; }
  /// phi(u) = 1/(2c) on |u| < c, 1/m.
  double phi(double u) const { return std::abs(u) < c_ ? 0.5 / c_ : 0.0; }
  /// Zero: the derivative is two delta functions, which no grid point sees.
  double dphi(double) const { return 0.0; }
  /// Phi(u) - 1/2 = clamp(u)/(2c).
  double Phi(double u) const { return std::clamp(u, -c_, c_) / (2.0 * c_); }
  /// Psi(u) up to a constant = clamp(u)^2 / (4c).
  double Psi(double u) const {
    const double t = std::clamp(u, -c_, c_);
    return t * t / (4.0 * c_);
  }
  /// Zero: no regular gradient (kHasGradient = false).
  double GradientMoment() const { return 0.0; }

 private:
  double w_, c_;
};

static_assert(CgKernel<GaussianKernel> && CgKernel<LucyKernel> && CgKernel<HeavisideKernel>);

/// Which kernel a run asks for, by keyword (scene / command line).
enum class KernelKind { kGaussian, kLucy, kHeaviside };

}  // namespace gouge::homogenize
