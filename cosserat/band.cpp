#include "cosserat/band.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace gouge::cosserat {

namespace {

constexpr double kFwhmPerSigma = 2.3548200450309493;  // 2 sqrt(2 ln 2)
constexpr double kHalfWidthPerSigma = 1.1774100225154747;

// Least squares of v(y) = v0 + dv/2 [1 + erf((y - yc)/(sqrt2 s))] (free centre), or, wall-attached,
// v = v0 + dv erf(|y - yc|/(sqrt2 s)) with yc at the plate. Parameters p = (v0, dv, yc, ln s).
struct ErfModel {
  bool one_sided = false;
  double Value(const Eigen::Vector4d& p, double y, Eigen::Vector4d* grad) const {
    const double s = std::exp(p[3]);
    const double z = (y - p[2]) / (std::sqrt(2.0) * s);
    const double g = 2.0 / std::sqrt(M_PI) * std::exp(-z * z);
    if (!one_sided) {
      if (grad) *grad << 1.0, 0.5 * (1 + std::erf(z)), -0.5 * p[1] * g / (std::sqrt(2.0) * s),
          -0.5 * p[1] * g * z;
      return p[0] + 0.5 * p[1] * (1 + std::erf(z));
    }
    const double az = std::abs(z);
    if (grad) *grad << 1.0, std::erf(az), 0.0, -p[1] * g * az;
    return p[0] + p[1] * std::erf(az);
  }
};

double Fit(const ErfModel& model, const std::vector<double>& y, const std::vector<double>& v,
           Eigen::Vector4d* p) {
  const int n = static_cast<int>(y.size());
  const int np = model.one_sided ? 3 : 4;
  auto cost = [&](const Eigen::Vector4d& q) {
    double c = 0;
    for (int i = 0; i < n; ++i) {
      const double r = model.Value(q, y[i], nullptr) - v[i];
      c += r * r;
    }
    return c;
  };
  double lambda = 1e-3, c = cost(*p);
  for (int it = 0; it < 200; ++it) {
    Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
    Eigen::Vector4d jtr = Eigen::Vector4d::Zero();
    for (int i = 0; i < n; ++i) {
      Eigen::Vector4d g;
      const double r = model.Value(*p, y[i], &g) - v[i];
      if (model.one_sided) g[2] = 0;
      jtj += g * g.transpose();
      jtr += g * r;
    }
    if (np == 3) jtj(2, 2) = 1.0;
    bool improved = false;
    for (int k = 0; k < 20 && !improved; ++k) {
      Eigen::Matrix4d a = jtj;
      for (int d = 0; d < 4; ++d) a(d, d) *= (1.0 + lambda);
      Eigen::Vector4d step = a.ldlt().solve(-jtr);
      if (np == 3) step[2] = 0;
      Eigen::Vector4d q = *p + step;
      const double cq = cost(q);
      if (std::isfinite(cq) && cq <= c) {
        const bool tiny = c - cq <= 1e-15 * c;
        *p = q;
        c = cq;
        lambda = std::max(lambda / 3.0, 1e-12);
        improved = true;
        if (tiny) return c;
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) break;
  }
  return c;
}

}  // namespace

BandFit FitBand(const std::vector<double>& y_gp, const std::vector<double>& rate, double height, int cells) {
  BandFit out;
  const double h = height / cells;
  // Integrated plastic velocity at the nodes (2-point Gauss weights h/2).
  std::vector<double> y(cells + 1), v(cells + 1, 0.0);
  double total = 0, m1 = 0;
  for (int e = 0; e < cells; ++e) {
    const double r = 0.5 * h * (std::max(rate[2 * e], 0.0) + std::max(rate[2 * e + 1], 0.0));
    total += r;
    m1 += 0.5 * h * (std::max(rate[2 * e], 0.0) * y_gp[2 * e] + std::max(rate[2 * e + 1], 0.0) * y_gp[2 * e + 1]);
    v[e + 1] = total;
  }
  for (int i = 0; i <= cells; ++i) y[i] = i * h;
  if (!(total > 0) || !std::isfinite(total)) return out;
  const double yc0 = m1 / total;
  double m2 = 0;
  for (size_t k = 0; k < y_gp.size(); ++k) m2 += 0.5 * h * std::max(rate[k], 0.0) * (y_gp[k] - yc0) * (y_gp[k] - yc0);
  const double s0 = std::max(std::sqrt(m2 / total), 0.25 * h);

  ErfModel model;
  Eigen::Vector4d p(0.0, total, yc0, std::log(s0));
  double c = Fit(model, y, v, &p);
  double s = std::exp(p[3]);
  out.centre = p[2];
  if (p[2] < 2 * s || p[2] > height - 2 * s) {
    // Wall-attached band: centre at the nearer plate, one-sided profile (docs/theory/homogenization.md#shear-band-thickness).
    model.one_sided = true;
    const bool bottom = p[2] < 0.5 * height;
    const double yc = bottom ? 0.0 : height;
    Eigen::Vector4d q(bottom ? 0.0 : total, bottom ? total : -total, yc, std::log(s0));
    c = Fit(model, y, v, &q);
    s = std::exp(q[3]);
    out.centre = yc;
    out.wall_attached = true;
    out.thickness = kHalfWidthPerSigma * s;
  } else {
    out.thickness = kFwhmPerSigma * s;
  }
  out.s = s;
  out.rms = std::sqrt(c / (cells + 1)) / total;
  // A fitted width beyond the layer means diffuse (homogeneous) yielding, not a band.
  out.valid = std::isfinite(out.thickness) && out.thickness > 0 && out.thickness < height;

  // Secondary: FWHM of the rate profile by linear interpolation at half maximum.
  const auto imax = std::max_element(rate.begin(), rate.end()) - rate.begin();
  const double half = 0.5 * rate[imax];
  double lo = y_gp.front(), hi = y_gp.back();
  for (auto k = imax; k > 0; --k)
    if (rate[k - 1] < half) {
      lo = y_gp[k - 1] + (half - rate[k - 1]) / (rate[k] - rate[k - 1]) * (y_gp[k] - y_gp[k - 1]);
      break;
    }
  for (auto k = imax; k + 1 < static_cast<long>(rate.size()); ++k)
    if (rate[k + 1] < half) {
      hi = y_gp[k] + (rate[k] - half) / (rate[k] - rate[k + 1]) * (y_gp[k + 1] - y_gp[k]);
      break;
    }
  out.fwhm = hi - lo;
  // 5-95 % width of the integrated plastic velocity.
  auto crossing = [&](double level) {
    for (int i = 0; i < cells; ++i)
      if (v[i + 1] >= level) return y[i] + (level - v[i]) / (v[i + 1] - v[i]) * h;
    return height;
  };
  out.width_5_95 = crossing(0.95 * total) - crossing(0.05 * total);
  return out;
}

}  // namespace gouge::cosserat
