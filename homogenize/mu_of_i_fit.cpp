#include "homogenize/mu_of_i_fit.h"

#include <Eigen/Dense>

#include <cmath>
#include <cstdio>
#include <limits>

namespace gouge::homogenize {

namespace {

struct Jop {
  double mu_s = 0, mu_2 = 0, i0 = 0, chi2 = std::numeric_limits<double>::infinity();
  double se_mu_s = 0, se_mu_2 = 0, se_i0 = 0;
};

// Weighted least squares of mu = mu_s + d I/(I0 + I) for I0 on a log grid (linear in mu_s, d given I0),
// then the covariance of (mu_s, mu_2, I0) from the Jacobian at the best I0.
Jop FitJop(const std::vector<RatePoint>& p) {
  Jop best;
  double lo = p.front().inertial, hi = lo;
  for (const auto& q : p) {
    lo = std::min(lo, q.inertial);
    hi = std::max(hi, q.inertial);
  }
  for (int k = 0; k <= 400; ++k) {
    const double i0 = lo * 1e-2 * std::pow(1e4 * hi / lo, k / 400.0);
    Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (const auto& q : p) {
      const double w = 1.0 / (q.se * q.se), f = q.inertial / (i0 + q.inertial);
      const Eigen::Vector2d row(1.0, f);
      a += w * row * row.transpose();
      b += w * row * q.mu;
    }
    const Eigen::Vector2d c = a.ldlt().solve(b);
    double chi2 = 0;
    for (const auto& q : p) {
      const double r = (q.mu - c(0) - c(1) * q.inertial / (i0 + q.inertial)) / q.se;
      chi2 += r * r;
    }
    if (chi2 < best.chi2) best = Jop{c(0), c(0) + c(1), i0, chi2};
  }
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  for (const auto& q : p) {
    const double w = 1.0 / (q.se * q.se), den = best.i0 + q.inertial;
    const double d = best.mu_2 - best.mu_s;
    // d mu / d (mu_s, mu_2, I0)
    const Eigen::Vector3d j(1.0 - q.inertial / den, q.inertial / den, -d * q.inertial / (den * den));
    jtj += w * j * j.transpose();
  }
  const Eigen::Matrix3d cov = jtj.completeOrthogonalDecomposition().pseudoInverse();
  best.se_mu_s = std::sqrt(std::max(cov(0, 0), 0.0));
  best.se_mu_2 = std::sqrt(std::max(cov(1, 1), 0.0));
  best.se_i0 = std::sqrt(std::max(cov(2, 2), 0.0));
  return best;
}

}  // namespace

MuOfIFit FitMuOfI(const std::vector<RatePoint>& points) {
  MuOfIFit out;
  std::vector<RatePoint> p;
  for (const auto& q : points) {
    if (q.steady && q.inertial > 0 && std::isfinite(q.mu) && q.se > 0 && std::isfinite(q.se)) {
      p.push_back(q);
      out.stages.push_back(q.stage);
    } else {
      out.left_out.push_back(q.stage);
    }
  }
  if (p.size() < 2) {
    out.why = "fewer than two steady stages: no rate law";
    return out;
  }
  // Logarithmic law about the weighted mean of ln I, where mu_ref and slope are uncorrelated.
  double sw = 0, sx = 0;
  for (const auto& q : p) {
    const double w = 1.0 / (q.se * q.se);
    sw += w;
    sx += w * std::log(q.inertial);
  }
  const double i_ref = std::exp(sx / sw);
  double sy = 0, sxx = 0, sxy = 0;
  double i_min = p.front().inertial, i_max = i_min;
  for (const auto& q : p) {
    const double w = 1.0 / (q.se * q.se), x = std::log(q.inertial / i_ref);
    sy += w * q.mu;
    sxx += w * x * x;
    sxy += w * x * q.mu;
    i_min = std::min(i_min, q.inertial);
    i_max = std::max(i_max, q.inertial);
  }
  MuOfI log_law;
  log_law.form = MuOfI::Form::kLogarithmic;
  log_law.i_ref = i_ref;
  log_law.i_min = i_min;
  log_law.i_max = i_max;
  log_law.mu_ref = sy / sw;
  log_law.slope = sxx > 0 ? sxy / sxx : 0.0;
  double chi2 = 0;
  for (const auto& q : p) {
    const double r = (q.mu - log_law.mu_ref - log_law.slope * std::log(q.inertial / i_ref)) / q.se;
    chi2 += r * r;
  }
  out.law = log_law;
  out.chi2 = chi2;
  out.dof = static_cast<int>(p.size()) - 2;
  // errors from the given 1-sigma errors; widened by the scatter when the points scatter more than them
  const double scale = out.dof > 0 ? std::max(1.0, std::sqrt(chi2 / out.dof)) : 1.0;
  out.se_mu_ref = scale / std::sqrt(sw);
  out.se_slope = sxx > 0 ? scale / std::sqrt(sxx) : std::numeric_limits<double>::infinity();
  char buf[400];
  const double t = std::abs(log_law.slope) / out.se_slope;
  if (!(t > 2.0)) {
    std::snprintf(buf, sizeof buf,
                  "rate-independent within the errors: the logarithmic slope %.4f +- %.4f is %.1f standard errors "
                  "from zero (chi2 %.2f on %d dof)",
                  log_law.slope, out.se_slope, t, chi2, out.dof);
    out.why = buf;
    return out;
  }
  out.chosen = true;
  std::snprintf(buf, sizeof buf, "logarithmic: slope %.4f +- %.4f (%.1f standard errors), chi2 %.2f on %d dof",
                log_law.slope, out.se_slope, t, chi2, out.dof);
  out.why = buf;
  if (p.size() >= 4) {
    const Jop j = FitJop(p);
    const double aic_log = chi2 + 2 * 2, aic_jop = j.chi2 + 2 * 3;
    if (aic_jop < aic_log) {
      out.law = MuOfI{};
      out.law.form = MuOfI::Form::kJop;
      out.law.mu_s = j.mu_s;
      out.law.mu_2 = j.mu_2;
      out.law.i0 = j.i0;
      out.law.i_min = i_min;
      out.law.i_max = i_max;
      out.se_mu_s = j.se_mu_s;
      out.se_mu_2 = j.se_mu_2;
      out.se_i0 = j.se_i0;
      out.chi2 = j.chi2;
      out.dof = static_cast<int>(p.size()) - 3;
      std::snprintf(buf, sizeof buf, "Jop form: AIC %.2f below the logarithmic law's %.2f, chi2 %.2f on %d dof",
                    aic_jop, aic_log, j.chi2, out.dof);
      out.why = buf;
    }
  }
  return out;
}

}  // namespace gouge::homogenize
