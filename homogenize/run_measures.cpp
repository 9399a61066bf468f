#include "homogenize/run_measures.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "common/steady_value.h"
#include "homogenize/steady_state.h"

namespace gouge::homogenize {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// SE of the slope of a least-squares line (NaN with two points).
double SlopeError(const std::vector<double>& x, const std::vector<double>& y, double slope, double icpt) {
  if (x.size() < 3) return kNaN;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double ss = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - (icpt + slope * x[i]);
    ss += r * r;
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return std::sqrt(ss / (static_cast<double>(x.size()) - 2.0) / sxx);
}

std::string Format(const char* fmt, double a, double b) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}
}  // namespace

ModulusEstimate ShearModulusFromSeries(const std::vector<double>& stage_strain, const std::vector<double>& tau,
                                       double gamma_max) {
  ModulusEstimate e;
  const std::size_t n = std::min(stage_strain.size(), tau.size());
  std::vector<double> x, y;
  for (std::size_t i = 0; i < n; ++i) {
    const double mid = 0.5 * ((i == 0 ? 0.0 : stage_strain[i - 1]) + stage_strain[i]);
    if (mid < gamma_max) {
      x.push_back(mid);
      y.push_back(tau[i]);
    }
  }
  bool secant = false;
  if (x.size() < 2) {
    if (n < 2) return e;
    secant = true;
    x.clear();
    y.clear();
    for (std::size_t i = 0; i < std::min<std::size_t>(3, n); ++i) {
      x.push_back(0.5 * ((i == 0 ? 0.0 : stage_strain[i - 1]) + stage_strain[i]));
      y.push_back(tau[i]);
    }
  }
  const auto [slope, icpt] = LinearFit(x, y);
  if (secant && !(slope > 0.0) && tau[0] > 0.0 && x[0] > 0.0) {
    // The loading peaked inside the first interval and the stress falls after it: the secant from zero
    // stress at the stage start (a layer at rest after compaction) to the first interval's mean.
    e.found = true;
    e.value = tau[0] / x[0];
    e.standard_error = kNaN;
    e.strain_begin = 0.0;
    e.strain_end = stage_strain[0];
    e.points = 1;
    e.method = Format("secant of the first output interval's mean tau from zero stress (to strain %.3g; the "
                      "stress peaks inside it): a lower bound of the elastic G; an output.timeseries_strain "
                      "below %.0e measures the elastic slope",
                      stage_strain[0], gamma_max);
    return e;
  }
  if (!(slope > 0.0) || !std::isfinite(slope)) return e;
  e.found = true;
  e.value = slope;
  e.standard_error = SlopeError(x, y, slope, icpt);
  e.strain_begin = 0.0;
  e.strain_end = secant ? stage_strain[x.size() - 1] : 2.0 * x.back();
  e.points = static_cast<int>(x.size());
  e.method = Format("least-squares slope of interval-mean tau vs strain for strain < %.3g (%.0f intervals)",
                    gamma_max, static_cast<double>(x.size()));
  if (secant) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.0e", gamma_max);
    e.method = "least-squares slope of interval-mean tau vs strain over the first " + std::to_string(x.size()) +
               " output intervals (to strain " +
               Format("%.3g", e.strain_end, 0.0) + "; the series spacing exceeds the elastic range " + buf +
               "): the initial loading tangent, a lower bound of the elastic G; an output.timeseries_strain below " + buf +
               " measures the elastic slope";
  }
  return e;
}

ModulusEstimate ConfinementModulus(const std::vector<double>& sigma_n, const std::vector<double>& height,
                                   double target_pressure, double k0_mean) {
  ModulusEstimate e;
  const std::size_t n = std::min(sigma_n.size(), height.size());
  if (n < 3 || !(target_pressure > 0.0)) return e;
  // The loading branch: up to the first sample at or above P, walking back while sigma_n > 0.5 P.
  std::size_t end = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (sigma_n[i] >= target_pressure) {
      end = i + 1;
      break;
    }
  }
  std::size_t begin = end;
  while (begin > 0 && sigma_n[begin - 1] > 0.5 * target_pressure) --begin;
  if (end - begin < 3) return e;
  const double h_ref = height[begin];
  std::vector<double> x, y;
  for (std::size_t i = begin; i < end; ++i) {
    x.push_back(std::log(h_ref / height[i]));
    y.push_back(sigma_n[i]);
  }
  const auto [slope, icpt] = LinearFit(x, y);
  if (!(slope > 0.0) || !std::isfinite(slope)) return e;
  const double factor = (1.0 + 2.0 * k0_mean) / 3.0;
  e.found = true;
  e.value = slope * factor;
  e.standard_error = SlopeError(x, y, slope, icpt) * factor;
  e.points = static_cast<int>(x.size());
  e.method = Format("constrained modulus d sigma_n / d ln(1/H) where sigma_n rises from %.3g to %.3g Pa in "
                    "compaction, times (1 + 2 K0)/3: includes rearrangement, a lower bound of the elastic K",
                    0.5 * target_pressure, target_pressure);
  return e;
}

void PlateSeries(const std::vector<double>& top_fx, const std::vector<double>& bottom_fx,
                 const std::vector<double>& top_fy, const std::vector<double>& bottom_fy, double area,
                 std::vector<double>* tau, std::vector<double>* sigma_n, std::vector<double>* mu) {
  const std::size_t n = std::min({top_fx.size(), bottom_fx.size(), top_fy.size(), bottom_fy.size()});
  tau->resize(n);
  sigma_n->resize(n);
  mu->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    (*tau)[i] = 0.5 * (std::abs(top_fx[i]) + std::abs(bottom_fx[i])) / area;
    (*sigma_n)[i] = 0.5 * (std::abs(top_fy[i]) + std::abs(bottom_fy[i])) / area;
    (*mu)[i] = PlateFrictionRatio(top_fx[i], bottom_fx[i], top_fy[i], bottom_fy[i]);
  }
}

std::vector<BandFit> BandFitsByWindow(const std::vector<const dem::Snapshot*>& snapshots, double strain_begin,
                                      double window, double y_bottom, double y_top, int min_snapshots) {
  std::vector<std::vector<const dem::Snapshot*>> groups;
  double group_start = 0.0;
  for (const dem::Snapshot* s : snapshots) {
    if (s->strain < strain_begin - 1e-12) continue;
    if (groups.empty() || s->strain >= group_start + window - 1e-9) {
      groups.emplace_back();
      group_start = s->strain;
    }
    groups.back().push_back(s);
  }
  if (groups.size() > 1 && static_cast<int>(groups.back().size()) < min_snapshots) {
    auto last = groups.back();
    groups.pop_back();
    groups.back().insert(groups.back().end(), last.begin(), last.end());
  }
  std::vector<BandFit> fits;
  for (const auto& g : groups) {
    std::vector<double> y, v;
    for (const dem::Snapshot* s : g) {
      for (std::size_t p = 0; p < s->particles.size(); ++p) {
        y.push_back(s->particles.x(1, static_cast<Eigen::Index>(p)));
        v.push_back(s->particles.v(0, static_cast<Eigen::Index>(p)));
      }
    }
    if (y.size() < 8) continue;
    const BandFit f = FitErfBand(y, v, y_bottom, y_top);
    if (f.converged) fits.push_back(f);
  }
  return fits;
}

}  // namespace gouge::homogenize
