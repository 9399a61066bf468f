#include "homogenize/steady_state.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "common/input_error.h"

namespace gouge::homogenize {

namespace {
double Mean(const std::vector<double>& x, std::size_t from = 0) {
  if (x.size() <= from) return std::numeric_limits<double>::quiet_NaN();
  return std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(from), x.end(), 0.0) /
         static_cast<double>(x.size() - from);
}
}  // namespace

BlockAverageResult BlockAverage(const std::vector<double>& x, double dgamma) {
  BlockAverageResult r;
  r.mean = Mean(x);
  std::vector<double> b = x;
  int length = 1;
  while (b.size() >= 2) {
    const double m = Mean(b);
    double c0 = 0.0;
    for (double v : b) c0 += (v - m) * (v - m);
    c0 /= static_cast<double>(b.size());
    BlockingLevel lv;
    lv.block_length = length;
    lv.blocks = static_cast<int>(b.size());
    lv.standard_error = std::sqrt(c0 / static_cast<double>(b.size() - 1));
    lv.error_of_error = lv.standard_error / std::sqrt(2.0 * static_cast<double>(b.size() - 1));
    r.levels.push_back(lv);
    std::vector<double> next(b.size() / 2);
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
    b.swap(next);
    length *= 2;
  }
  // Reliable levels only.
  std::vector<BlockingLevel> ok;
  for (const auto& lv : r.levels) {
    if (lv.blocks >= kMinBlocks) ok.push_back(lv);
  }
  if (ok.empty()) {
    r.standard_error = r.levels.empty() ? std::numeric_limits<double>::quiet_NaN() : r.levels.back().standard_error;
    return r;
  }
  for (std::size_t k = 0; k + 2 < ok.size(); ++k) {
    // Plateau: the next two levels lie within the combined one-sigma bars of this one.
    bool flat = true;
    for (std::size_t j = k + 1; j <= k + 2; ++j) {
      if (ok[j].standard_error > ok[k].standard_error + ok[k].error_of_error + ok[j].error_of_error) flat = false;
    }
    if (flat) {
      r.plateau_found = true;
      r.standard_error = ok[k].standard_error;
      r.plateau_block_length = ok[k].block_length;
      break;
    }
  }
  if (!r.plateau_found) {
    // Still rising: report the largest reliable SE (a lower bound) and say so.
    const auto it = std::max_element(ok.begin(), ok.end(), [](const auto& a, const auto& c) {
      return a.standard_error < c.standard_error;
    });
    r.standard_error = it->standard_error;
    r.plateau_block_length = it->block_length;
  }
  r.decorrelation_strain = r.plateau_block_length * dgamma;
  return r;
}

int MserTruncation(const std::vector<double>& x, int batch) {
  const std::size_t m = x.size() / static_cast<std::size_t>(batch);
  if (m < 4) return 0;
  std::vector<double> b(m);
  for (std::size_t j = 0; j < m; ++j) {
    b[j] = std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(j * batch),
                           x.begin() + static_cast<std::ptrdiff_t>((j + 1) * batch), 0.0) / batch;
  }
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_d = 0;
  for (std::size_t d = 0; d <= m / 2; ++d) {
    const double mean = Mean(b, d);
    double ss = 0.0;
    for (std::size_t j = d; j < m; ++j) ss += (b[j] - mean) * (b[j] - mean);
    const double n = static_cast<double>(m - d);
    const double stat = ss / (n * n);
    if (stat < best) {
      best = stat;
      best_d = d;
    }
  }
  return static_cast<int>(best_d) * batch;
}

std::pair<double, double> LinearFit(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = Mean(x), my = Mean(y);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  const double slope = sxx > 0.0 ? sxy / sxx : 0.0;
  return {slope, my - slope * mx};
}

namespace {
// Trend test of docs/theory/homogenization.md#steady-state-and-uncertainty on the window starting at `from`: fills trend, trend_limit, steady.
void TrendTest(const std::vector<double>& strain, const std::vector<std::vector<double>>& series,
               std::size_t from, SteadyStateResult& r) {
  const std::vector<double> g(strain.begin() + static_cast<std::ptrdiff_t>(from), strain.end());
  const double span = g.back() - g.front();
  const double dgamma = span / static_cast<double>(g.size() - 1);
  r.steady = true;
  r.reason.clear();
  double worst = -1.0;
  for (const auto& x : series) {
    const std::vector<double> y(x.begin() + static_cast<std::ptrdiff_t>(from), x.end());
    const double slope = LinearFit(g, y).first;
    const BlockAverageResult ba = BlockAverage(y, dgamma);
    // 2 standard errors of the trend itself: for a stationary series the least-squares slope times
    // the span has SE sqrt(12) SE(mean) (Var = 12 s^2 / n_eff), with n_eff from block averaging.
    const double trend = std::abs(slope) * span, limit = 2.0 * std::sqrt(12.0) * ba.standard_error;
    if (trend / limit > worst) {
      worst = trend / limit;
      r.trend = trend;
      r.trend_limit = limit;
    }
    if (!(trend < limit)) {
      r.steady = false;
      r.reason = "trend over the retained window exceeds 2 standard errors";
    }
  }
}
}  // namespace

SteadyStateResult DetectSteadyState(const std::vector<double>& strain,
                                    const std::vector<std::vector<double>>& series) {
  SteadyStateResult r;
  if (strain.size() < 40) {
    r.reason = "fewer than 40 samples";
    return r;
  }
  for (const auto& x : series) {
    if (x.size() != strain.size()) {
      throw InputError("time series", "length", std::to_string(x.size()),
                       "every series must have one sample per strain (" + std::to_string(strain.size()) + ")");
    }
  }
  // MSER-5 on each series, the larger start wins. MSER leaves a bias of the order of the noise,
  // which the (stricter) trend test can still see: then the start moves on by a tenth of the stage
  // until the trend test passes, as long as a quarter of the stage and 40 samples remain
  // (docs/theory/homogenization.md, "Steady state and uncertainty").
  std::size_t from = 0;
  for (const auto& x : series) from = std::max(from, static_cast<std::size_t>(MserTruncation(x)));
  const std::size_t min_keep = std::max<std::size_t>(40, strain.size() / 4);
  const std::size_t step = std::max<std::size_t>(5, strain.size() / 10);
  while (true) {
    if (strain.size() - from < min_keep) {
      r.steady = false;
      r.reason = "no steady window: the trend test fails on every window of at least a quarter of the stage";
      break;
    }
    TrendTest(strain, series, from, r);
    if (r.steady) break;
    from += step;
  }
  from = std::min(from, strain.size() - 1);
  r.start_index = static_cast<int>(from);
  r.start_strain = strain[from];
  r.end_strain = strain.back();
  return r;
}

std::vector<double> ResampleAtStrain(const std::vector<double>& strain, const std::vector<double>& x,
                                     double dgamma, std::vector<double>* new_strain) {
  std::vector<double> out, gs;
  if (strain.size() < 2 || !(dgamma > 0.0)) return out;
  std::size_t i = 1;
  for (double g = strain.front(); g <= strain.back() + 1e-12 * dgamma; g += dgamma) {
    while (i + 1 < strain.size() && strain[i] < g) ++i;
    const double t = (g - strain[i - 1]) / (strain[i] - strain[i - 1]);
    out.push_back((1.0 - t) * x[i - 1] + t * x[i]);
    gs.push_back(g);
  }
  if (new_strain) *new_strain = gs;
  return out;
}

double GammaQ(double a, double x) {
  // Numerical Recipes gser / gcf, to 1e-14.
  if (x <= 0.0) return 1.0;
  const double gln = std::lgamma(a);
  if (x < a + 1.0) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int n = 0; n < 1000; ++n) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::abs(del) < std::abs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-x + a * std::log(x) - gln);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - gln) * h;
}

EnsembleResult CombineSeeds(const std::vector<double>& values, const std::vector<double>& se) {
  EnsembleResult r;
  r.seeds = static_cast<int>(values.size());
  if (values.size() != se.size()) {
    throw InputError("ensemble", "standard_errors", std::to_string(se.size()),
                     "one standard error per seed (" + std::to_string(values.size()) + ")");
  }
  if (values.empty()) return r;
  r.mean = Mean(values);
  double ss = 0.0;
  for (std::size_t k = 0; k < values.size(); ++k) {
    ss += (values[k] - r.mean) * (values[k] - r.mean);
    r.chi2 += (values[k] - r.mean) * (values[k] - r.mean) / (se[k] * se[k]);
  }
  r.dof = r.seeds - 1;
  if (r.dof > 0) {
    r.standard_error = std::sqrt(ss / r.dof) / std::sqrt(static_cast<double>(r.seeds));
    r.p_value = GammaQ(0.5 * r.dof, 0.5 * r.chi2);
    r.consistent = r.p_value >= 0.01;
  } else {
    r.standard_error = se.front();
  }
  return r;
}

}  // namespace gouge::homogenize
