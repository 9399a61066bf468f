#include "homogenize/band_thickness.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <numeric>

#include "common/input_error.h"

namespace gouge::homogenize {

namespace {

constexpr double kSqrt2 = std::numbers::sqrt2;
constexpr double kInvSqrtPi = std::numbers::inv_sqrtpi;

// Model value and its gradient with respect to the parameters.
using Model = std::function<double(double y, const Eigen::VectorXd& p, Eigen::VectorXd& grad)>;

struct LmResult {
  Eigen::VectorXd p, se;
  double rms = 0.0;
  bool converged = false;
  int iterations = 0;
};

// Levenberg-Marquardt with Marquardt's diagonal scaling; SEs from s^2 (J^T J)^-1, s^2 = SSR / (n - k).
LmResult LevenbergMarquardt(const std::vector<double>& y, const std::vector<double>& v, const Model& model,
                            Eigen::VectorXd p, const std::function<void(Eigen::VectorXd&)>& constrain) {
  const auto n = static_cast<Eigen::Index>(y.size());
  const Eigen::Index k = p.size();
  LmResult r;
  Eigen::VectorXd grad(k);
  auto residuals = [&](const Eigen::VectorXd& q, Eigen::VectorXd& res, Eigen::MatrixXd* jac) {
    res.resize(n);
    if (jac) jac->resize(n, k);
    for (Eigen::Index i = 0; i < n; ++i) {
      res(i) = v[static_cast<std::size_t>(i)] - model(y[static_cast<std::size_t>(i)], q, grad);
      if (jac) jac->row(i) = grad.transpose();
    }
    return res.squaredNorm();
  };
  Eigen::VectorXd res;
  Eigen::MatrixXd jac;
  double ssr = residuals(p, res, &jac);
  double lambda = 1e-3;
  for (r.iterations = 0; r.iterations < 200; ++r.iterations) {
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd jtr = jac.transpose() * res;
    bool improved = false;
    for (int tries = 0; tries < 30 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      a.diagonal() += lambda * jtj.diagonal().cwiseMax(1e-300);
      Eigen::VectorXd q = p + a.ldlt().solve(jtr);
      constrain(q);
      Eigen::VectorXd res_q;
      const double ssr_q = residuals(q, res_q, nullptr);
      if (std::isfinite(ssr_q) && ssr_q < ssr) {
        const double rel = (ssr - ssr_q) / std::max(ssr, 1e-300);
        p = q;
        ssr = residuals(p, res, &jac);
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (rel < 1e-12) r.converged = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) {
      r.converged = true;  // no downhill step left: at the minimum to working precision
      break;
    }
    if (r.converged) break;
  }
  r.p = p;
  const double dof = static_cast<double>(std::max<Eigen::Index>(n - k, 1));
  const double s2 = ssr / dof;
  r.rms = std::sqrt(ssr / static_cast<double>(n));
  const Eigen::MatrixXd cov = (jac.transpose() * jac).inverse() * s2;
  r.se = cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  return r;
}

// Initial guesses from the data: extremes for V0, dV; the mid-velocity crossing for y_c; the
// 25-75 % crossing distance for s (1.349 s for an erf).
void Guess(const std::vector<double>& y, const std::vector<double>& v, double& v0, double& dv, double& yc,
           double& s) {
  std::vector<std::size_t> order(y.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return y[a] < y[b]; });
  // Running means over a tenth of the points to damp the noise.
  const std::size_t m = std::max<std::size_t>(1, y.size() / 10);
  auto mean_of = [&](std::size_t from) {
    double sv = 0.0;
    for (std::size_t i = from; i < from + m; ++i) sv += v[order[i]];
    return sv / static_cast<double>(m);
  };
  const double v_low_y = mean_of(0), v_high_y = mean_of(y.size() - m);
  v0 = v_high_y;
  dv = v_low_y - v_high_y;
  const double span = y[order.back()] - y[order.front()];
  auto crossing = [&](double level) {
    // First height where the running mean passes `level` going up in y.
    for (std::size_t i = 0; i + m <= y.size(); ++i) {
      const double frac = (mean_of(i) - v0) / (dv == 0.0 ? 1.0 : dv);
      if (frac <= level) return y[order[i + m / 2]];
    }
    return y[order.back()];
  };
  yc = crossing(0.5);
  s = std::max((crossing(0.25) - crossing(0.75)) / 1.349, 1e-3 * span);
  if (!(s > 0.0)) s = 0.1 * span;
}

void CheckInput(const std::vector<double>& y, const std::vector<double>& v) {
  if (y.size() != v.size() || y.size() < 8) {
    throw InputError("band fit", "particles", std::to_string(y.size()) + " heights, " + std::to_string(v.size()) + " velocities",
                     "equal counts, at least 8");
  }
}

BandFit FromLm(const LmResult& lm) {
  BandFit f;
  f.converged = lm.converged;
  f.iterations = lm.iterations;
  f.rms_residual = lm.rms;
  f.v0 = lm.p(0);
  f.dv = lm.p(1);
  f.se_v0 = lm.se(0);
  f.se_dv = lm.se(1);
  return f;
}

}  // namespace

BandFit FitWallBand(const std::vector<double>& y, const std::vector<double>& v, double y_wall, int wall) {
  CheckInput(y, v);
  double v0, dv, yc, s;
  Guess(y, v, v0, dv, yc, s);
  // One-sided: v = V0 + dV [1 - erf(|y - y_w| / (sqrt2 s))]; dV is the excess at the wall.
  const Model model = [y_wall](double yy, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double u = std::abs(yy - y_wall) / (kSqrt2 * p(2));
    const double e = std::erf(u);
    g(0) = 1.0;
    g(1) = 1.0 - e;
    g(2) = p(1) * 2.0 * kInvSqrtPi * std::exp(-u * u) * u / p(2);
    return p(0) + p(1) * (1.0 - e);
  };
  Eigen::VectorXd p0(3);
  // Wall velocity excess: the side next to the wall minus the far side.
  p0 << (wall < 0 ? v0 : v0 + dv), (wall < 0 ? dv : -dv), s;
  const double span = *std::max_element(y.begin(), y.end()) - *std::min_element(y.begin(), y.end());
  const LmResult lm = LevenbergMarquardt(y, v, model, p0, [span](Eigen::VectorXd& q) {
    q(2) = std::clamp(q(2), 1e-6 * span, 10.0 * span);
  });
  BandFit f = FromLm(lm);
  f.wall_attached = true;
  f.wall = wall;
  f.y_c = y_wall;
  f.s = lm.p(2);
  f.se_s = lm.se(2);
  f.t_b = 0.5 * kFwhmOverSigma * f.s;  // half-width 1.177 s (docs/theory/homogenization.md#shear-band-thickness)
  f.se_t_b = 0.5 * kFwhmOverSigma * f.se_s;
  return f;
}

BandFit FitErfBand(const std::vector<double>& y, const std::vector<double>& v, double y_bottom, double y_top) {
  CheckInput(y, v);
  double v0, dv, yc, s;
  Guess(y, v, v0, dv, yc, s);
  const Model model = [](double yy, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double u = (yy - p(2)) / (kSqrt2 * p(3));
    const double e = std::erf(u);
    const double de = 2.0 * kInvSqrtPi * std::exp(-u * u);  // d erf / du
    g(0) = 1.0;
    g(1) = 0.5 * (1.0 - e);
    g(2) = 0.5 * p(1) * de / (kSqrt2 * p(3));
    g(3) = 0.5 * p(1) * de * u / p(3);
    return p(0) + 0.5 * p(1) * (1.0 - e);
  };
  Eigen::VectorXd p0(4);
  p0 << v0, dv, yc, s;
  const double span = y_top - y_bottom;
  const LmResult lm = LevenbergMarquardt(y, v, model, p0, [&](Eigen::VectorXd& q) {
    q(3) = std::clamp(q(3), 1e-6 * span, 10.0 * span);
    q(2) = std::clamp(q(2), y_bottom - span, y_top + span);
  });
  BandFit f = FromLm(lm);
  f.y_c = lm.p(2);
  f.s = lm.p(3);
  f.se_y_c = lm.se(2);
  f.se_s = lm.se(3);
  f.t_b = kFwhmOverSigma * f.s;
  f.se_t_b = kFwhmOverSigma * f.se_s;
  // docs/theory/homogenization.md#shear-band-thickness: a centre within 2 s of a plate means the band is attached to it.
  if (f.y_c - y_bottom < 2.0 * f.s) return FitWallBand(y, v, y_bottom, -1);
  if (y_top - f.y_c < 2.0 * f.s) return FitWallBand(y, v, y_top, +1);
  return f;
}

BandFit FitTanhBand(const std::vector<double>& y, const std::vector<double>& v) {
  CheckInput(y, v);
  double v0, dv, yc, s;
  Guess(y, v, v0, dv, yc, s);
  const Model model = [](double yy, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double u = (yy - p(2)) / p(3);
    const double t = std::tanh(u), sech2 = 1.0 - t * t;
    g(0) = 1.0;
    g(1) = 0.5 * (1.0 - t);
    g(2) = 0.5 * p(1) * sech2 / p(3);
    g(3) = 0.5 * p(1) * sech2 * u / p(3);
    return p(0) + 0.5 * p(1) * (1.0 - t);
  };
  Eigen::VectorXd p0(4);
  p0 << v0, dv, yc, 1.2 * s;  // delta ~ 1.2 s for the same 25-75 % width
  const double span = *std::max_element(y.begin(), y.end()) - *std::min_element(y.begin(), y.end());
  const LmResult lm = LevenbergMarquardt(y, v, model, p0, [span](Eigen::VectorXd& q) {
    q(3) = std::clamp(q(3), 1e-6 * span, 10.0 * span);
  });
  BandFit f = FromLm(lm);
  f.y_c = lm.p(2);
  f.s = lm.p(3);
  f.se_y_c = lm.se(2);
  f.se_s = lm.se(3);
  f.t_b = kTanhFwhmOverDelta * f.s;
  f.se_t_b = kTanhFwhmOverDelta * f.se_s;
  return f;
}

FwhmBand FwhmThickness(const Eigen::ArrayXd& y, const Eigen::ArrayXd& rate, double kernel_variance) {
  FwhmBand b;
  const Eigen::Index n = y.size();
  if (n < 3) return b;
  Eigen::Index imax = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (std::isfinite(rate(i)) && (!std::isfinite(rate(imax)) || rate(i) > rate(imax))) imax = i;
  }
  const double half = 0.5 * rate(imax);
  if (!(half > 0.0)) return b;
  b.peak_y = y(imax);
  double lo = NAN, hi = NAN;
  for (Eigen::Index i = imax; i > 0; --i) {
    if (rate(i - 1) < half) {
      lo = y(i - 1) + (half - rate(i - 1)) / (rate(i) - rate(i - 1)) * (y(i) - y(i - 1));
      break;
    }
  }
  for (Eigen::Index i = imax; i + 1 < n; ++i) {
    if (rate(i + 1) < half) {
      hi = y(i) + (rate(i) - half) / (rate(i) - rate(i + 1)) * (y(i + 1) - y(i));
      break;
    }
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) return b;
  b.found = true;
  b.fwhm = hi - lo;
  b.s_w = b.fwhm / kFwhmOverSigma;
  // docs/theory/homogenization.md#coarse-graining: smoothing adds the kernel variance, s_w^2 = s^2 + w^2.
  b.s = std::sqrt(std::max(b.s_w * b.s_w - kernel_variance, 0.0));
  b.t_b = kFwhmOverSigma * b.s;
  b.width_5_95 = kWidth5To95OverSigma * b.s;
  return b;
}

BandAverage AverageBands(const std::vector<BandFit>& fits) {
  BandAverage a;
  std::vector<double> t, yc;
  double se_t = 0.0, se_y = 0.0;
  for (const BandFit& f : fits) {
    if (!f.converged) continue;
    t.push_back(f.t_b);
    yc.push_back(f.y_c);
    se_t = f.se_t_b;
    se_y = f.se_y_c;
    a.wall_attached += f.wall_attached;
  }
  a.windows = static_cast<int>(t.size());
  if (t.empty()) return a;
  auto mean_se = [](const std::vector<double>& x, double& m, double& se) {
    m = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
    double ss = 0.0;
    for (double v : x) ss += (v - m) * (v - m);
    if (x.size() > 1) se = std::sqrt(ss / static_cast<double>(x.size() - 1) / static_cast<double>(x.size()));
  };
  a.se_t_b = se_t;
  a.se_y_c = se_y;
  mean_se(t, a.t_b, a.se_t_b);
  mean_se(yc, a.y_c, a.se_y_c);
  return a;
}

}  // namespace gouge::homogenize
